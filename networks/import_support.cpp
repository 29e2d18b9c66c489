// The importers' shared pieces: 2-D geometry, names and files, the process runner (networks/import_support.h).
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "core/error.h"
#include "networks/import_support.h"

extern char** environ;

namespace lidarad::networks::detail {

Projection project(const Polyline& line, Vec2 p) {
  Projection best;
  double s0 = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec2 a = line[i];
    const Vec2 ab = line[i + 1] - a;
    const double len2 = dot(ab, ab);
    const double len = std::sqrt(len2);
    const double t = len2 > 1e-12 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    const double d = norm(p - (a + t * ab));
    if (d < best.distance) {
      best.distance = d;
      best.s = s0 + t * len;
      best.heading = std::atan2(ab.y, ab.x);
    }
    s0 += len;
  }
  if (line.size() == 1) best = {norm(p - line[0]), 0.0, 0.0};
  return best;
}

double polyline_length(const Polyline& line) {
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) s += norm(line[i + 1] - line[i]);
  return s;
}

double heading_difference(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 2.0 * kPi);
  return d > kPi ? 2.0 * kPi - d : d;
}

Polyline simplify(const Polyline& in, double tol) {
  if (in.size() <= 2) return in;
  std::vector<bool> keep(in.size(), false);
  keep.front() = keep.back() = true;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, in.size() - 1}};
  while (!stack.empty()) {
    const auto [i0, i1] = stack.back();
    stack.pop_back();
    double worst = -1.0;
    std::size_t worst_i = i0;
    for (std::size_t i = i0 + 1; i < i1; ++i) {
      const double d = project(Polyline{in[i0], in[i1]}, in[i]).distance;
      if (d > worst) {
        worst = d;
        worst_i = i;
      }
    }
    if (worst > tol) {
      keep[worst_i] = true;
      stack.push_back({i0, worst_i});
      stack.push_back({worst_i, i1});
    }
  }
  Polyline out;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (keep[i]) out.push_back(in[i]);
  }
  return out;
}

Polyline fillet_corners(const Polyline& in, double min_turn, int* replaced) {
  const std::size_t n = in.size();
  if (n < 3) return in;
  std::vector<double> len(n - 1), heading(n - 1), turn(n, 0.0);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec2 d = in[i + 1] - in[i];
    len[i] = norm(d);
    heading[i] = std::atan2(d.y, d.x);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    turn[i] = std::remainder(heading[i] - heading[i - 1], 2.0 * kPi);
  }
  auto is_arc = [&](std::size_t i) {
    return i > 0 && i + 1 < n && std::fabs(turn[i]) > min_turn && len[i - 1] > 1e-6 &&
           len[i] > 1e-6;
  };
  constexpr double kMaxStep = 5.0 * kPi / 180.0;  // rad of arc between samples
  Polyline out{in.front()};
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!is_arc(i)) {
      out.push_back(in[i]);
      continue;
    }
    const double before = len[i - 1] * (is_arc(i - 1) ? 0.5 : 1.0);
    const double after = len[i] * (is_arc(i + 1) ? 0.5 : 1.0);
    const double tangent = std::min(before, after);
    const double angle = std::fabs(turn[i]);
    const double radius = tangent / std::tan(0.5 * angle);
    const double side = turn[i] > 0.0 ? 1.0 : -1.0;  // left turn: centre on the left
    const Vec2 dir{std::cos(heading[i - 1]), std::sin(heading[i - 1])};
    const Vec2 start = in[i] - tangent * dir;
    const Vec2 centre = start + (side * radius) * Vec2{-dir.y, dir.x};
    const double a0 = std::atan2(start.y - centre.y, start.x - centre.x);
    const int steps = std::max(2, static_cast<int>(std::ceil(angle / kMaxStep)));
    for (int k = 0; k <= steps; ++k) {
      const double a = a0 + side * angle * k / steps;
      const Vec2 p = centre + radius * Vec2{std::cos(a), std::sin(a)};
      if (norm(p - out.back()) > 0.02) out.push_back(p);
    }
    ++*replaced;
  }
  if (norm(in.back() - out.back()) > 0.02) {
    out.push_back(in.back());
  } else {
    out.back() = in.back();
  }
  return out;
}

double max_curvature(const std::vector<const Polyline*>& pieces, double s_from, double s_to) {
  std::vector<double> seg_end, seg_heading;  // cumulative arc length at each segment's end
  double total = 0.0;
  for (const Polyline* line : pieces) {
    for (std::size_t i = 0; i + 1 < line->size(); ++i) {
      const Vec2 d = (*line)[i + 1] - (*line)[i];
      if (norm(d) < 1e-6) continue;
      total += norm(d);
      seg_end.push_back(total);
      seg_heading.push_back(std::atan2(d.y, d.x));
    }
  }
  if (seg_end.empty()) return 0.0;
  const auto heading = [&](double s) {
    const auto it = std::lower_bound(seg_end.begin(), seg_end.end(), std::clamp(s, 0.0, total));
    return seg_heading[std::min<std::size_t>(it - seg_end.begin(), seg_end.size() - 1)];
  };
  // m between window centres: 0.25, or more on pieces so long that 10^5 windows do not cover them
  // (a broken file's kilometres-long lane would otherwise take hours)
  const double from = std::max(0.0, s_from), to = std::min(total, s_to);
  const double step = std::max(0.25, (to - from) / 1.0e5);
  double worst = 0.0;
  for (double c = from; c <= to + 1e-9; c += step) {
    const double turn = std::fabs(std::remainder(
        heading(c + 0.5 * kBendWindow) - heading(c - 0.5 * kBendWindow), 2.0 * kPi));
    worst = std::max(worst, turn / kBendWindow);
  }
  return worst;
}

std::string sanitize_name(const std::string& raw) {
  std::string out;
  for (char c : raw) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (std::isalnum(u)) {
      out += static_cast<char>(std::tolower(u));
    } else {
      out += '_';
    }
  }
  return out.empty() ? std::string("scenario") : out;
}

void check_name(const std::string& name) {
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
  if (!ok) {
    throw InputError("ImportOptions.name '" + name + "': expected [a-z0-9_]+");
  }
}

void check_input_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(at_location(path, 0, "no such " + what + " file"));
  }
}

void check_xml_input(const std::string& path, const std::string& what, const char* root) {
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLError e = doc.LoadFile(path.c_str());
  if (e == tinyxml2::XML_ERROR_EMPTY_DOCUMENT) {
    throw InputError(at_location(path, 0, "empty " + what + " file (expected XML with a <" + root + "> root)"));
  }
  if (e != tinyxml2::XML_SUCCESS) {
    const char* detail = doc.ErrorStr();
    throw InputError(at_location(path, doc.ErrorLineNum(),
                                 "not a well-formed " + what + " file (truncated or not XML): " +
                                     (detail != nullptr ? detail : tinyxml2::XMLDocument::ErrorIDToName(e))));
  }
  const tinyxml2::XMLElement* r = doc.RootElement();
  if (r == nullptr || std::strcmp(r->Name(), root) != 0) {
    throw InputError(at_location(path, r != nullptr ? r->GetLineNum() : 0,
                                 "expected an " + what + " file with a <" + std::string(root) +
                                     "> root element, got <" + (r != nullptr ? r->Name() : "") + ">"));
  }
}

void check_common_options(const ImportOptions& o) {
  if (o.out_dir.empty()) throw InputError("ImportOptions.out_dir: expected an output folder");
  if (o.from_edge.empty() != o.to_edge.empty()) {
    throw InputError("ImportOptions.from_edge/to_edge: expected both or neither (got from '" +
                     o.from_edge + "', to '" + o.to_edge + "')");
  }
  if (o.route_sample_sources < 1) {
    throw InputError("ImportOptions.route_sample_sources: expected >= 1");
  }
  if (!(o.spawn_position_m >= 0.0)) {
    throw InputError("ImportOptions.spawn_position_m: expected >= 0 m");
  }
  if (!(o.default_lane_width_m >= 1.0 && o.default_lane_width_m <= 10.0)) {
    throw InputError("ImportOptions.default_lane_width_m: expected a width in [1, 10] m");
  }
  if (!(o.junction_half_size_m <= 10.0)) {
    throw InputError("ImportOptions.junction_half_size_m: expected <= 10 m (<= 0: netconvert's "
                     "own junction shapes)");
  }
  if (!(o.max_lateral_dist_m > 0.0)) {
    throw InputError("ImportOptions.max_lateral_dist_m: expected > 0 m");
  }
  if (!(o.junction_corner_radius_m > 0.0 && o.junction_corner_radius_m <= 50.0)) {
    throw InputError("ImportOptions.junction_corner_radius_m: expected a radius in (0, 50] m");
  }
  if (!(o.min_route_edge_length_m >= 0.0)) {
    throw InputError("ImportOptions.min_route_edge_length_m: expected >= 0 m");
  }
  if (!(o.min_end_edge_length_m >= 0.0)) {
    throw InputError("ImportOptions.min_end_edge_length_m: expected >= 0 m");
  }
  if (!(o.yield_turn_penalty_m >= 0.0) || !std::isfinite(o.yield_turn_penalty_m)) {
    throw InputError("ImportOptions.yield_turn_penalty_m: expected a finite value >= 0 m");
  }
  if (!(o.min_turn_radius_m >= 0.0)) {
    throw InputError("ImportOptions.min_turn_radius_m: expected >= 0 m (0: no limit)");
  }
  if (o.horizon_steps < 10) throw InputError("ImportOptions.horizon_steps: expected >= 10 steps");
  if (!(o.planning_speed_mps > 0.0 && std::isfinite(o.planning_speed_mps))) {
    throw InputError("ImportOptions.planning_speed_mps: expected a speed > 0 m/s");
  }
  if (!(o.smooth_min_turn_deg < 180.0)) {
    throw InputError("ImportOptions.smooth_min_turn_deg: expected < 180 deg (<= 0: no smoothing)");
  }
  if (!(o.min_sdc_moving_dist_m >= 0.0)) {
    throw InputError("ImportOptions.min_sdc_moving_dist_m: expected >= 0 m");
  }
  if (!(o.success_route_completion > 0.0 && o.success_route_completion <= 1.0)) {
    throw InputError("ImportOptions.success_route_completion: expected a value in (0, 1]");
  }
}

void make_out_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(at_location(dir, 0, "ImportOptions.out_dir: cannot create the output folder" +
                                             (ec ? " (" + ec.message() + ")" : std::string())));
  }
}

OutputFolder::OutputFolder(const ImportOptions& options)
    : dir_(options.out_dir), keep_intermediate_(options.keep_intermediate) {
  std::error_code ec;
  created_ = !fs::exists(dir_, ec);
  make_out_dir(options.out_dir);
  for (const auto& entry : fs::directory_iterator(dir_, ec)) before_.push_back(entry.path());
  std::sort(before_.begin(), before_.end());
}

OutputFolder::~OutputFolder() {
  if (committed_) return;
  std::error_code ec;
  std::vector<fs::path> added;
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    const fs::path& p = entry.path();
    if (std::binary_search(before_.begin(), before_.end(), p)) continue;
    if (keep_intermediate_ && p.extension() == ".import") continue;
    added.push_back(p);
  }
  for (const auto& p : added) fs::remove_all(p, ec);
  if (created_ && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw InputError(at_location(path.string(), 0, "cannot write file"));
}

std::string sumo_home() {
  if (const char* env = std::getenv("SUMO_HOME"); env != nullptr && *env != '\0') return env;
  const fs::path guess = fs::path(LIDARAD_NETCONVERT_BINARY).parent_path().parent_path() /
                         "share" / "sumo";
  std::error_code ec;
  return fs::is_directory(guess, ec) ? guess.string() : std::string();
}

ProcessResult run_process(const std::vector<std::string>& argv, const fs::path& log_file) {
  std::vector<std::string> env_strings;
  bool has_sumo_home = false;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    env_strings.emplace_back(*e);
    if (std::strncmp(*e, "SUMO_HOME=", 10) == 0) has_sumo_home = true;
  }
  if (!has_sumo_home) {
    const std::string home = sumo_home();
    if (!home.empty()) env_strings.push_back("SUMO_HOME=" + home);
  }
  std::vector<char*> env_ptrs;
  for (auto& s : env_strings) env_ptrs.push_back(s.data());
  env_ptrs.push_back(nullptr);
  std::vector<std::string> args = argv;
  std::vector<char*> arg_ptrs;
  for (auto& s : args) arg_ptrs.push_back(s.data());
  arg_ptrs.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const std::string log = log_file.string();
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, arg_ptrs[0], &actions, nullptr, arg_ptrs.data(),
                              env_ptrs.data());
  posix_spawn_file_actions_destroy(&actions);
  ProcessResult result;
  if (rc != 0) {
    result.start_error = std::string("cannot start '") + argv[0] + "': " + std::strerror(rc);
    return result;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) break;
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.output = read_text(log_file);
  return result;
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int run_netconvert(std::vector<std::string> args, const std::string& input,
                   const fs::path& log_file) {
  args.insert(args.begin(), LIDARAD_NETCONVERT_BINARY);
  const ProcessResult r = run_process(args, log_file);
  if (!r.start_error.empty()) throw BackendError("netconvert: " + r.start_error);
  const auto lines = split_lines(r.output);
  int warnings = 0;
  std::string errors;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("Warning:", 0) == 0) ++warnings;
    if (lines[i].rfind("Error:", 0) == 0) {
      errors += (errors.empty() ? "" : " | ") + lines[i];
      // netconvert prints the file and position on the following indented lines.
      for (std::size_t j = i + 1; j < lines.size() && j < i + 4; ++j) {
        if (lines[j].empty() || lines[j][0] != ' ') break;
        errors += lines[j];
      }
    }
  }
  if (r.exit_code != 0) {
    if (errors.empty()) {
      for (std::size_t i = lines.size() > 8 ? lines.size() - 8 : 0; i < lines.size(); ++i) {
        errors += (errors.empty() ? "" : " | ") + lines[i];
      }
    }
    throw BackendError("netconvert failed (exit status " + std::to_string(r.exit_code) + ") on " +
                       input + ": " + errors);
  }
  return warnings;
}

std::string yaml_quote(const std::string& s) { return Json(s).dump(); }

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fmt(double v, int digits) {
  std::ostringstream ss;
  ss.setf(std::ios::fixed);
  ss.precision(digits);
  ss << v;
  return ss.str();
}

}  // namespace lidarad::networks::detail
