#include "networks/importers.h"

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

extern char** environ;

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Small geometry helpers (net frame, metres).

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double norm(Vec2 a) { return std::hypot(a.x, a.y); }

using Polyline = std::vector<Vec2>;

/// Closest point of a polyline to p: distance (m), arc length of the foot point from the
/// polyline's start (m) and the heading of that segment (rad CCW from +x).
struct Projection {
  double distance = std::numeric_limits<double>::infinity();
  double s = 0.0;
  double heading = 0.0;
};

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

/// Absolute difference of two headings, wrapped into [0, pi].
double heading_difference(double a, double b) {
  double d = std::fmod(std::fabs(a - b), 2.0 * kPi);
  return d > kPi ? 2.0 * kPi - d : d;
}

/// Douglas-Peucker simplification with tolerance tol (m); keeps both ends.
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

/// Replaces every interior vertex that turns by more than min_turn (rad) with a circular arc
/// tangent to both of its segments. Each arc uses the whole of an end segment and half of a
/// segment it shares with another arc, so the arcs never overlap and the ends (and their
/// headings) stay where they are. Arcs are sampled every 5 deg at most. *replaced counts the
/// vertices that became arcs.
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

constexpr double kBendWindow = 4.0;  // m of path over which a heading change counts as a bend

/// The sharpest bend of pieces driven one after the other (their headings, not their positions,
/// are joined): the largest heading change across kBendWindow metres of path, over kBendWindow
/// (1/m), for windows centred between s_from and s_to (m along the joined pieces).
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
  constexpr double kStep = 0.25;  // m between window centres
  double worst = 0.0;
  for (double c = std::max(0.0, s_from); c <= std::min(total, s_to) + 1e-9; c += kStep) {
    const double turn = std::fabs(std::remainder(
        heading(c + 0.5 * kBendWindow) - heading(c - 0.5 * kBendWindow), 2.0 * kPi));
    worst = std::max(worst, turn / kBendWindow);
  }
  return worst;
}

// ---------------------------------------------------------------------------------------------
// Files, names, processes.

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

/// The folder for intermediate files: a fresh temporary folder removed on destruction, or
/// <out_dir>/<name>.import when the options keep them.
class WorkDir {
 public:
  WorkDir(const ImportOptions& options, const std::string& name) {
    if (options.keep_intermediate) {
      path_ = fs::path(options.out_dir) / (name + ".import");
      fs::create_directories(path_);
      return;
    }
    std::string templ = (fs::temp_directory_path() / "lidarad_import_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      throw BackendError("cannot create a temporary folder under " +
                         fs::temp_directory_path().string() + ": " + std::strerror(errno));
    }
    path_ = templ;
    remove_ = true;
  }
  ~WorkDir() {
    if (remove_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool remove_ = false;
};

struct ProcessResult {
  int exit_code = -1;      ///< the program's exit status; -1 when it could not be started
  std::string output;      ///< stdout and stderr together
  std::string start_error; ///< why it could not be started
};

/// SUMO_HOME for netconvert (it needs the type maps and XSDs): the environment's, else the
/// share/sumo folder next to the netconvert binary.
std::string sumo_home() {
  if (const char* env = std::getenv("SUMO_HOME"); env != nullptr && *env != '\0') return env;
  const fs::path guess = fs::path(LIDARAD_NETCONVERT_BINARY).parent_path().parent_path() /
                         "share" / "sumo";
  std::error_code ec;
  return fs::is_directory(guess, ec) ? guess.string() : std::string();
}

/// Runs argv[0] (searched on PATH) with stdout and stderr going to log_file.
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

/// Runs netconvert; returns the number of "Warning:" lines. Throws BackendError with netconvert's
/// own error lines when it fails.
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

// The scenario library's 20 held-out evaluation seeds (scenarios/*.yaml).
const char* const kEvalSeedsYaml =
    "seeds:\n  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,\n"
    "         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]\n";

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

// ---------------------------------------------------------------------------------------------
// The produced SUMO net.

struct NetEdge {
  std::string id;
  std::string from, to;        ///< junction ids
  double length = 0.0;         ///< lane 0 length, m
  bool passenger = false;      ///< some lane allows vClass passenger
  std::vector<Polyline> lanes; ///< lane centre lines by index
};

struct NetLink {
  int to = 0;                  ///< index into Net::edges
  double via_length = 0.0;     ///< internal (junction) lane length, m
  /// 1/m, the sharpest bend from the from-lane's last metres through the junction lanes into the
  /// to-lane's first metres (the most drivable of the edge pair's lane connections)
  double curvature = 0.0;
};

struct Net {
  std::vector<NetEdge> edges;                    ///< non-internal, non-pedestrian edges
  std::vector<double> edge_curvature;            ///< 1/m, sharpest bend of each edge's lane 0
  /// 1/m: routes use no edge or link that bends more sharply (infinity: every one)
  double max_route_curvature = std::numeric_limits<double>::infinity();
  double min_route_edge_length = 0.0;  ///< m: routes use no shorter edge
  std::unordered_map<std::string, int> index;    ///< edge id -> index
  std::vector<std::vector<NetLink>> out;         ///< per edge, deduplicated by target
  int num_junctions = 0;
  int num_roundabouts = 0;
  int num_traffic_lights = 0;
  int num_connections = 0;
  Vec2 net_offset;                               ///< added to input coordinates by netconvert
};

Polyline parse_shape(const char* text) {
  Polyline line;
  if (text == nullptr) return line;
  std::istringstream in(text);
  for (std::string pt; in >> pt;) {
    const auto comma = pt.find(',');
    if (comma == std::string::npos) continue;
    line.push_back({std::atof(pt.substr(0, comma).c_str()), std::atof(pt.c_str() + comma + 1)});
  }
  return line;
}

bool lane_allows_passenger(const tinyxml2::XMLElement* lane) {
  auto has = [](const char* list, const std::string& word) {
    std::istringstream in(list);
    for (std::string w; in >> w;) {
      if (w == word) return true;
    }
    return false;
  };
  if (const char* allow = lane->Attribute("allow")) {
    return has(allow, "passenger") || has(allow, "all");
  }
  if (const char* disallow = lane->Attribute("disallow")) {
    return !has(disallow, "passenger") && !has(disallow, "all");
  }
  return true;
}

Net parse_net(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    throw BackendError("cannot read the net netconvert wrote (" + path + "): " + doc.ErrorStr());
  }
  const auto* root = doc.FirstChildElement("net");
  if (root == nullptr) throw BackendError(path + ": no <net> element in netconvert's output");
  Net net;
  if (const auto* loc = root->FirstChildElement("location")) {
    const Polyline off = parse_shape(loc->Attribute("netOffset"));
    if (!off.empty()) net.net_offset = off[0];
  }
  std::unordered_map<std::string, double> internal_lane_length;
  std::unordered_map<std::string, Polyline> internal_lane_shape;
  std::unordered_map<std::string, std::string> internal_next;  // internal lane -> next piece
  for (const auto* e = root->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    const char* id = e->Attribute("id");
    const char* function = e->Attribute("function");
    if (id == nullptr) continue;
    if (function != nullptr && std::strcmp(function, "internal") == 0) {
      for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
        if (const char* lid = l->Attribute("id")) {
          internal_lane_length[lid] = l->DoubleAttribute("length", 0.0);
          internal_lane_shape[lid] = parse_shape(l->Attribute("shape"));
        }
      }
      continue;
    }
    if (function != nullptr && std::strcmp(function, "normal") != 0) continue;
    NetEdge edge;
    edge.id = id;
    edge.from = e->Attribute("from") ? e->Attribute("from") : "";
    edge.to = e->Attribute("to") ? e->Attribute("to") : "";
    for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      if (edge.lanes.empty()) edge.length = l->DoubleAttribute("length", 0.0);
      edge.lanes.push_back(parse_shape(l->Attribute("shape")));
      edge.passenger = edge.passenger || lane_allows_passenger(l);
    }
    net.index[edge.id] = static_cast<int>(net.edges.size());
    net.edges.push_back(std::move(edge));
  }
  net.out.resize(net.edges.size());
  for (const auto* j = root->FirstChildElement("junction"); j;
       j = j->NextSiblingElement("junction")) {
    const char* type = j->Attribute("type");
    if (type == nullptr || std::strcmp(type, "internal") != 0) ++net.num_junctions;
  }
  for (const auto* r = root->FirstChildElement("roundabout"); r;
       r = r->NextSiblingElement("roundabout")) {
    ++net.num_roundabouts;
  }
  for (const auto* t = root->FirstChildElement("tlLogic"); t;
       t = t->NextSiblingElement("tlLogic")) {
    ++net.num_traffic_lights;
  }
  for (const auto* c = root->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    const char* from = c->Attribute("from");
    const char* via = c->Attribute("via");
    if (from != nullptr && from[0] == ':' && via != nullptr) {
      internal_next[std::string(from) + "_" + std::to_string(c->IntAttribute("fromLane", 0))] = via;
    }
  }
  net.edge_curvature.resize(net.edges.size());
  for (std::size_t e = 0; e < net.edges.size(); ++e) {
    const Polyline& lane0 = net.edges[e].lanes.empty() ? Polyline{} : net.edges[e].lanes[0];
    net.edge_curvature[e] = max_curvature({&lane0}, 0.0, polyline_length(lane0));
  }
  for (const auto* c = root->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    const char* from = c->Attribute("from");
    const char* to = c->Attribute("to");
    if (from == nullptr || to == nullptr) continue;
    const auto fi = net.index.find(from);
    const auto ti = net.index.find(to);
    if (fi == net.index.end() || ti == net.index.end()) continue;
    ++net.num_connections;
    const char* dir = c->Attribute("dir");
    if (dir != nullptr && (std::strcmp(dir, "t") == 0 || std::strcmp(dir, "T") == 0)) {
      continue;  // turnarounds are not used by routes
    }
    // the turn as driven: the from-lane, the chain of junction lanes, the to-lane
    const NetEdge& a = net.edges[fi->second];
    const NetEdge& b = net.edges[ti->second];
    const auto lane_of = [](const NetEdge& e, int i) -> const Polyline& {
      static const Polyline kNone;
      return i >= 0 && i < static_cast<int>(e.lanes.size()) ? e.lanes[i] : kNone;
    };
    const Polyline& in = lane_of(a, c->IntAttribute("fromLane", 0));
    const Polyline& out = lane_of(b, c->IntAttribute("toLane", 0));
    std::vector<const Polyline*> pieces{&in};
    double via = 0.0;
    const char* v = c->Attribute("via");
    for (std::string piece = v ? v : ""; !piece.empty() && pieces.size() < 8;) {
      const auto it = internal_lane_shape.find(piece);
      if (it == internal_lane_shape.end()) break;
      pieces.push_back(&it->second);
      via += internal_lane_length[piece];
      const auto next = internal_next.find(piece);
      piece = next == internal_next.end() ? std::string() : next->second;
    }
    pieces.push_back(&out);
    const double in_len = polyline_length(in);
    const double curvature =
        max_curvature(pieces, std::max(0.0, in_len - kBendWindow), in_len + via + kBendWindow);
    auto& links = net.out[fi->second];
    auto existing = std::find_if(links.begin(), links.end(),
                                 [&](const NetLink& l) { return l.to == ti->second; });
    if (existing == links.end()) {
      links.push_back({ti->second, via, curvature});
    } else if (curvature < existing->curvature) {
      existing->via_length = via;
      existing->curvature = curvature;
    }
  }
  return net;
}

// ---------------------------------------------------------------------------------------------
// Routes over the net's connection graph (passenger edges, no turnarounds).

struct ShortestPaths {
  std::vector<double> dist;  ///< route length from the source's start to each edge's end, m
  std::vector<int> prev;     ///< predecessor edge, -1 for the source / unreachable
};

/// An edge routes may use: passenger cars allowed, within the net's bend and length limits.
bool routable(const Net& net, int e) {
  return net.edges[e].passenger && net.edge_curvature[e] <= net.max_route_curvature &&
         net.edges[e].length >= net.min_route_edge_length;
}

ShortestPaths dijkstra(const Net& net, int source) {
  const double inf = std::numeric_limits<double>::infinity();
  ShortestPaths sp{std::vector<double>(net.edges.size(), inf),
                   std::vector<int>(net.edges.size(), -1)};
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  sp.dist[source] = net.edges[source].length;
  queue.push({sp.dist[source], source});
  while (!queue.empty()) {
    const auto [d, e] = queue.top();
    queue.pop();
    if (d > sp.dist[e]) continue;
    for (const NetLink& link : net.out[e]) {
      if (!routable(net, link.to) || link.curvature > net.max_route_curvature) continue;
      const double nd = d + link.via_length + net.edges[link.to].length;
      if (nd < sp.dist[link.to]) {
        sp.dist[link.to] = nd;
        sp.prev[link.to] = e;
        queue.push({nd, link.to});
      }
    }
  }
  return sp;
}

std::vector<int> path_to(const ShortestPaths& sp, int target) {
  std::vector<int> path;
  for (int e = target; e >= 0; e = sp.prev[e]) path.push_back(e);
  std::reverse(path.begin(), path.end());
  return path;
}

struct Route {
  std::vector<int> edges;
  double length = 0.0;
};

int edge_index_or_throw(const Net& net, const std::string& id, const std::string& net_file,
                        const char* which) {
  const auto it = net.index.find(id);
  if (it == net.index.end()) {
    throw InputError(std::string("ImportOptions.") + which + " '" + id +
                     "': not an edge of the imported net " + net_file);
  }
  if (!net.edges[it->second].passenger) {
    throw InputError(std::string("ImportOptions.") + which + " '" + id + "': edge of " + net_file +
                     " does not allow passenger cars");
  }
  return it->second;
}

Route user_route(const Net& net, const ImportOptions& o, const std::string& net_file) {
  const int from = edge_index_or_throw(net, o.from_edge, net_file, "from_edge");
  const int to = edge_index_or_throw(net, o.to_edge, net_file, "to_edge");
  const ShortestPaths sp = dijkstra(net, from);
  if (!std::isfinite(sp.dist[to])) {
    throw InputError("route from edge '" + o.from_edge + "' to edge '" + o.to_edge +
                     "' does not connect in " + net_file +
                     " (no path over the net's connections; turnarounds, edges shorter than "
                     "ImportOptions.min_route_edge_length_m and edges or junction turns tighter "
                     "than ImportOptions.min_turn_radius_m are not used)");
  }
  return {path_to(sp, to), sp.dist[to]};
}

/// True when the path uses an edge and its reverse (from/to swapped): a U-turn through a loop.
bool has_reversal(const Net& net, const std::vector<int>& path) {
  std::set<std::pair<std::string, std::string>> seen;
  for (int e : path) seen.insert({net.edges[e].from, net.edges[e].to});
  for (int e : path) {
    if (seen.count({net.edges[e].to, net.edges[e].from})) return true;
  }
  return false;
}

/// The longest shortest path without reversal and at most max_length long among the sampled
/// sources, starting and ending on edges at least min_end_length long (ties: first source and
/// target by id).
Route longest_route(const Net& net, int max_sources, double max_length, double min_end_length) {
  const auto end_ok = [&](int e) { return net.edges[e].length >= min_end_length; };
  std::vector<int> sources;
  for (int i = 0; i < static_cast<int>(net.edges.size()); ++i) {
    if (routable(net, i) && end_ok(i)) sources.push_back(i);
  }
  std::sort(sources.begin(), sources.end(),
            [&](int a, int b) { return net.edges[a].id < net.edges[b].id; });
  if (static_cast<int>(sources.size()) > max_sources) {
    std::vector<int> sampled;
    for (int k = 0; k < max_sources; ++k) {
      sampled.push_back(sources[static_cast<std::size_t>(k) * sources.size() / max_sources]);
    }
    sources = sampled;
  }
  Route best;
  for (int s : sources) {
    const ShortestPaths sp = dijkstra(net, s);
    std::vector<int> targets;
    for (int e = 0; e < static_cast<int>(net.edges.size()); ++e) {
      if (std::isfinite(sp.dist[e]) && sp.dist[e] > best.length + 1e-9 &&
          sp.dist[e] <= max_length && end_ok(e)) {
        targets.push_back(e);
      }
    }
    std::sort(targets.begin(), targets.end(), [&](int a, int b) {
      if (sp.dist[a] != sp.dist[b]) return sp.dist[a] > sp.dist[b];
      return net.edges[a].id < net.edges[b].id;
    });
    for (int t : targets) {
      std::vector<int> path = path_to(sp, t);
      if (!has_reversal(net, path)) {
        best = {std::move(path), sp.dist[t]};
        break;
      }
    }
  }
  if (best.edges.empty() && !sources.empty()) {
    best = {{sources.front()}, net.edges[sources.front()].length};
  }
  return best;
}

std::vector<std::string> route_ids(const Net& net, const Route& route) {
  std::vector<std::string> ids;
  for (int e : route.edges) ids.push_back(net.edges[e].id);
  return ids;
}

std::string yaml_edge_list(const std::vector<std::string>& ids) {
  std::string s = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + yaml_quote(ids[i]);
  return s + "]";
}

void fill_net_counts(const Net& net, ImportResult& r) {
  r.num_edges = static_cast<int>(net.edges.size());
  r.num_junctions = net.num_junctions;
  r.num_roundabouts = net.num_roundabouts;
  r.num_traffic_lights = net.num_traffic_lights;
  r.num_connections = net.num_connections;
}

// ---------------------------------------------------------------------------------------------
// OSM / OpenDRIVE.

/// Fillets the polyline kinks of netconvert's edge geometries (plain edge file `plain_edges`,
/// written beside `raw_net`): the edges that change are patched into raw_net by a second
/// netconvert run that writes out_net; with nothing to change raw_net is copied. Returns the
/// number of vertices replaced by arcs; adds netconvert's warnings to *warnings.
int smooth_edge_geometry(const fs::path& raw_net, const std::string& plain_edges,
                         const std::string& out_net, double min_turn, const std::string& input,
                         const fs::path& work, int* warnings) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(plain_edges.c_str()) != tinyxml2::XML_SUCCESS) {
    throw BackendError("cannot read the plain edges netconvert wrote (" + plain_edges +
                       "): " + doc.ErrorStr());
  }
  const auto* root = doc.FirstChildElement("edges");
  if (root == nullptr) throw BackendError(plain_edges + ": no <edges> element");
  int replaced = 0;
  std::ostringstream patch;
  patch << "<edges>\n";
  for (const auto* e = root->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    const char* id = e->Attribute("id");
    const char* shape = e->Attribute("shape");
    if (id == nullptr || shape == nullptr) continue;
    int here = 0;
    const Polyline smooth = fillet_corners(parse_shape(shape), min_turn, &here);
    if (here == 0) continue;
    replaced += here;
    patch << "  <edge id=\"" << xml_escape(id) << "\" shape=\"";
    for (std::size_t i = 0; i < smooth.size(); ++i) {
      patch << (i ? " " : "") << fmt(smooth[i].x, 3) << "," << fmt(smooth[i].y, 3);
    }
    patch << "\"/>\n";
  }
  patch << "</edges>\n";
  if (replaced == 0) {
    fs::copy_file(raw_net, out_net, fs::copy_options::overwrite_existing);
    return 0;
  }
  const fs::path patch_file = work / "smoothed.edg.xml";
  write_text(patch_file, patch.str());
  *warnings += run_netconvert({"--sumo-net-file", raw_net.string(), "--edge-files",
                               patch_file.string(), "--offset.disable-normalization",
                               "--output-file", out_net},
                              input, work / "netconvert_smooth.log");
  return replaced;
}

ImportResult import_with_netconvert(const std::string& input, const std::string& kind,
                                    const ImportOptions& o,
                                    const std::function<std::vector<std::string>(
                                        const fs::path& work)>& input_args) {
  const auto t0 = std::chrono::steady_clock::now();
  check_common_options(o);
  check_input_file(input, kind);
  const std::string name = o.name.empty() ? sanitize_name(fs::path(input).stem().string()) : o.name;
  check_name(name);
  make_out_dir(o.out_dir);
  WorkDir work(o, name);
  ImportResult r;
  r.name = name;
  r.net_file = (fs::path(o.out_dir) / (name + ".net.xml")).string();
  r.scenario_file = (fs::path(o.out_dir) / (name + ".yaml")).string();
  std::vector<std::string> args = input_args(work.path());
  args.insert(args.end(), {"--default.junctions.radius", fmt(o.junction_corner_radius_m, 2)});
  if (std::find(args.begin(), args.end(), "--lefthand") != args.end()) {
    r.notes.push_back("left-hand traffic (netconvert --lefthand)");
  }
  const bool smooth = o.smooth_min_turn_deg > 0.0;
  const fs::path raw_net = work.path() / "raw.net.xml";
  const fs::path plain = work.path() / "plain";
  if (smooth) {
    args.insert(args.end(), {"--output-file", raw_net.string(), "--plain-output-prefix",
                             plain.string()});
  } else {
    args.insert(args.end(), {"--output-file", r.net_file});
  }
  r.netconvert_warnings = run_netconvert(args, input, work.path() / "netconvert.log");
  if (smooth) {
    r.smoothed_vertices = smooth_edge_geometry(raw_net, plain.string() + ".edg.xml", r.net_file,
                                               o.smooth_min_turn_deg * kPi / 180.0, input,
                                               work.path(), &r.netconvert_warnings);
    if (r.smoothed_vertices > 0) {
      r.notes.push_back(std::to_string(r.smoothed_vertices) +
                        " polyline vertices turning by more than " +
                        fmt(o.smooth_min_turn_deg, 1) + " deg replaced by circular arcs");
    }
  }
  Net net = parse_net(r.net_file);
  fill_net_counts(net, r);
  if (o.min_turn_radius_m > 0.0) net.max_route_curvature = 1.0 / o.min_turn_radius_m;
  net.min_route_edge_length = o.min_route_edge_length_m;
  const double dt = 0.1;  // s per env step
  const double budget = o.route_fit == RouteFit::kRouteFitsHorizon
                            ? o.horizon_steps * dt * o.planning_speed_mps
                            : std::numeric_limits<double>::infinity();
  const Route route = o.from_edge.empty() ? longest_route(net, o.route_sample_sources, budget, o.min_end_edge_length_m)
                                          : user_route(net, o, r.net_file);
  if (route.edges.empty()) {
    throw InputError(at_location(input, 0, "the imported net has no drivable (passenger) edge"));
  }
  r.route_edges = route_ids(net, route);
  r.route_length_m = route.length;
  const double first_len = net.edges[route.edges.front()].length;
  const double spawn = std::min(o.spawn_position_m, 0.5 * first_len);
  const int needed =
      std::max(1, static_cast<int>(std::ceil((route.length - spawn) / o.planning_speed_mps / dt)));
  r.horizon_steps = o.route_fit == RouteFit::kRouteFitsHorizon ? std::max(o.horizon_steps, needed)
                                                               : needed;
  if (o.route_fit == RouteFit::kRouteFitsHorizon && needed > o.horizon_steps) {
    r.notes.push_back("the route (" + fmt(route.length, 0) + " m) needs " +
                      std::to_string(needed) + " steps at " + fmt(o.planning_speed_mps, 1) +
                      " m/s: horizon raised from " + std::to_string(o.horizon_steps));
  }
  std::ostringstream y;
  y << "name: " << name << "\n"
    << "description: " << yaml_quote(kind + " import of " + fs::path(input).filename().string() +
                                     ": " + std::to_string(r.num_edges) + " edges, route " +
                                     fmt(r.route_length_m, 0) + " m")
    << "\n"
    << "map:\n  net: " << yaml_quote(name + ".net.xml") << "\n"
    << "route:\n  edges: " << yaml_edge_list(r.route_edges) << "\n"
    << "ego:\n  spawn_lane: random\n  spawn_position: " << fmt(spawn, 2)
    << "\n  initial_speed: 0.0\n"
    << "task:\n  horizon: " << r.horizon_steps << "\n"
    << kEvalSeedsYaml;
  write_text(r.scenario_file, y.str());
  r.import_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// ---------------------------------------------------------------------------------------------
// ScenarioNet.

struct LogLane {
  std::string id;        ///< ScenarioNet feature id
  std::string edge_id;   ///< SUMO edge id
  Polyline line;         ///< centre line, log frame
  double width = 3.5;
  double speed = 0.0;    ///< m/s, 0 = unknown
  std::vector<std::string> entry, exit;
};

class UnionFind {
 public:
  explicit UnionFind(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int a) {
    while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
    return a;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<int> parent_;
};

double start_heading(const Polyline& l) {
  const Vec2 d = l[1] - l[0];
  return std::atan2(d.y, d.x);
}
double end_heading(const Polyline& l) {
  const Vec2 d = l[l.size() - 1] - l[l.size() - 2];
  return std::atan2(d.y, d.x);
}

std::string sumo_id(const std::string& raw) {
  std::string s = "lane_";
  for (char c : raw) {
    const unsigned char u = static_cast<unsigned char>(c);
    s += (std::isalnum(u) || c == '_' || c == '.' || c == '-') ? c : '_';
  }
  return s;
}

/// Runs the reader; returns its parsed JSON. Reader input errors (exit 2) become InputError.
Json run_reader(const std::vector<std::string>& reader_args, const ImportOptions& o,
                const fs::path& out_json, const fs::path& log, const std::string& input) {
  const std::string script =
      o.reader_script.empty()
          ? std::string(LIDARAD_SOURCE_DIR) + "/networks/scenarionet_reader.py"
          : o.reader_script;
  std::vector<std::string> argv{o.python, script};
  argv.insert(argv.end(), reader_args.begin(), reader_args.end());
  const ProcessResult r = run_process(argv, log);
  if (!r.start_error.empty()) throw BackendError("scenarionet reader: " + r.start_error);
  if (r.exit_code == 2) {
    std::string msg = r.output;
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    const std::string prefix = "scenarionet_reader: ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    throw InputError(msg);
  }
  if (r.exit_code != 0) {
    const auto lines = split_lines(r.output);
    throw BackendError("scenarionet_reader.py failed (exit status " + std::to_string(r.exit_code) +
                       ") on " + input + ": " + (lines.empty() ? std::string() : lines.back()));
  }
  try {
    return Json::parse(read_text(out_json));
  } catch (const Json::exception& e) {
    throw BackendError("scenarionet_reader.py wrote unreadable JSON for " + input + ": " +
                       e.what());
  }
}

struct SdcPose {
  Vec2 p;
  double heading = 0.0;
};

/// Edges whose lane 0 passes within max_dist of the pose with a heading within 60 deg, nearest
/// first (at most 4).
std::vector<int> candidate_edges(const Net& net, const SdcPose& pose, double max_dist) {
  std::vector<std::pair<double, int>> c;
  for (int e = 0; e < static_cast<int>(net.edges.size()); ++e) {
    const NetEdge& edge = net.edges[e];
    if (!edge.passenger || edge.lanes.empty()) continue;
    const Projection pr = project(edge.lanes[0], pose.p);
    if (pr.distance <= max_dist && heading_difference(pr.heading, pose.heading) <= kPi / 3.0) {
      c.push_back({pr.distance, e});
    }
  }
  std::sort(c.begin(), c.end());
  std::vector<int> out;
  for (std::size_t i = 0; i < c.size() && i < 4; ++i) out.push_back(c[i].second);
  return out;
}

/// The route that best follows the SDC: among routes (shortest paths) from an edge near its first
/// valid pose to an edge near its last, the one covering most logged positions within 3 m.
Route sdc_route(const Net& net, const std::vector<SdcPose>& poses,
                std::vector<std::string>& notes) {
  constexpr double kNear = 5.0;   // m, candidate edge search radius
  constexpr double kCover = 3.0;  // m, a logged position is covered within this distance
  std::vector<int> starts, ends;
  for (std::size_t i = 0; i < poses.size() && starts.empty(); ++i) {
    starts = candidate_edges(net, poses[i], kNear);
  }
  for (std::size_t i = poses.size(); i > 0 && ends.empty(); --i) {
    ends = candidate_edges(net, poses[i - 1], kNear);
  }
  if (starts.empty() || ends.empty()) {
    notes.push_back("no route written: the SDC's path is not within 5 m of any lane");
    return {};
  }
  Route best;
  int best_cover = -1;
  for (int s : starts) {
    const ShortestPaths sp = dijkstra(net, s);
    for (int e : ends) {
      if (!std::isfinite(sp.dist[e])) continue;
      const std::vector<int> path = path_to(sp, e);
      int cover = 0;
      for (const SdcPose& pose : poses) {
        for (int pe : path) {
          if (project(net.edges[pe].lanes[0], pose.p).distance <= kCover) {
            ++cover;
            break;
          }
        }
      }
      if (cover > best_cover || (cover == best_cover && sp.dist[e] < best.length)) {
        best_cover = cover;
        best = {path, sp.dist[e]};
      }
    }
  }
  if (best.edges.empty()) {
    best = {{starts.front()}, net.edges[starts.front()].length};
    notes.push_back("the SDC's end lane is not reachable from its start lane over the net's "
                    "connections (e.g. a lane change): route = its start edge only");
  }
  return best;
}

/// ScenarioNet's moving distance of the SDC: the summed steps between its consecutive valid
/// logged positions, m (the reader's JSON `d`).
double sdc_moving_distance(const Json& d) {
  const std::string sdc_id = d.at("sdc_id").get<std::string>();
  for (const Json& t : d.at("tracks")) {
    if (t.at("id").get<std::string>() != sdc_id) continue;
    const auto& valid = t.at("valid");
    const auto& xs = t.at("x");
    const auto& ys = t.at("y");
    double dist = 0.0;
    bool have_last = false;
    Vec2 last;
    for (std::size_t k = 0; k < valid.size() && k < xs.size() && k < ys.size(); ++k) {
      if (!valid[k].get<bool>()) continue;
      const Vec2 p{xs[k].get<double>(), ys[k].get<double>()};
      if (have_last) dist += norm(p - last);
      last = p;
      have_last = true;
    }
    return dist;
  }
  return 0.0;
}

ImportResult import_one_scenario(const std::string& file, const std::string& name,
                                 const ImportOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_input_file(file, "ScenarioNet scenario");
  check_name(name);
  make_out_dir(o.out_dir);
  WorkDir work(o, name);
  const fs::path dump = work.path() / "scenario.json";
  Json d;
  try {
    d = run_reader({"dump", file, dump.string(), "--default-lane-width",
                    fmt(o.default_lane_width_m, 3)},
                   o, dump, work.path() / "reader.log", file);
  } catch (const InputError& e) {
    const std::string msg = e.what();
    throw InputError(msg.rfind(file, 0) == 0 ? msg : at_location(file, 0, msg));
  }

  ImportResult r;
  r.name = name;
  r.net_file = (fs::path(o.out_dir) / (name + ".net.xml")).string();
  r.scenario_file = (fs::path(o.out_dir) / (name + ".yaml")).string();
  r.tracks_file = (fs::path(o.out_dir) / (name + ".tracks.json")).string();
  r.sdc_moving_dist_m = sdc_moving_distance(d);
  if (r.sdc_moving_dist_m < o.min_sdc_moving_dist_m) {
    throw InputError(at_location(
        file, 0,
        "the SDC (track '" + d.at("sdc_id").get<std::string>() + "') moves only " +
            fmt(r.sdc_moving_dist_m, 2) + " m over its valid frames, less than " +
            fmt(o.min_sdc_moving_dist_m, 1) +
            " m (ScenarioNet's sdc_moving_dist filter): there is no route to drive. "
            "ImportOptions.min_sdc_moving_dist_m = 0 imports it anyway"));
  }

  // Lanes: centre lines with at least two distinct points and 0.5 m length.
  std::vector<LogLane> lanes;
  std::unordered_map<std::string, int> lane_index;
  std::set<std::string> used_edge_ids;
  int dropped = 0;
  for (const Json& jl : d.at("lanes")) {
    LogLane lane;
    lane.id = jl.at("id").get<std::string>();
    const auto& xs = jl.at("x");
    const auto& ys = jl.at("y");
    Polyline raw;
    for (std::size_t i = 0; i < xs.size() && i < ys.size(); ++i) {
      const Vec2 p{xs[i].get<double>(), ys[i].get<double>()};
      if (raw.empty() || norm(p - raw.back()) >= 0.01) raw.push_back(p);
    }
    if (raw.size() < 2 || polyline_length(raw) < 0.5) {
      ++dropped;
      continue;
    }
    lane.line = simplify(raw, 0.05);
    lane.width = jl.at("width").get<double>();
    if (!jl.at("speed_limit").is_null()) lane.speed = jl.at("speed_limit").get<double>();
    lane.entry = jl.at("entry").get<std::vector<std::string>>();
    lane.exit = jl.at("exit").get<std::vector<std::string>>();
    lane.edge_id = sumo_id(lane.id);
    while (used_edge_ids.count(lane.edge_id)) lane.edge_id += "_";
    used_edge_ids.insert(lane.edge_id);
    lane_index[lane.id] = static_cast<int>(lanes.size());
    lanes.push_back(std::move(lane));
  }
  if (dropped > 0) {
    r.notes.push_back(std::to_string(dropped) + " lane(s) dropped: centre line shorter than 0.5 m "
                      "or with fewer than two points");
  }
  if (lanes.empty()) {
    throw InputError(at_location(file, 0, "no drivable lane with a centre line in map_features "
                                          "(expected LANE_* features with a polyline)"));
  }

  // Links a -> b (lane b continues lane a): from the log's topology, else from geometry.
  std::set<std::pair<int, int>> links;
  const bool topology = d.at("has_lane_topology").get<bool>();
  if (topology) {
    for (int a = 0; a < static_cast<int>(lanes.size()); ++a) {
      for (const auto& b : lanes[a].exit) {
        if (auto it = lane_index.find(b); it != lane_index.end() && it->second != a) {
          links.insert({a, it->second});
        }
      }
      for (const auto& b : lanes[a].entry) {
        if (auto it = lane_index.find(b); it != lane_index.end() && it->second != a) {
          links.insert({it->second, a});
        }
      }
    }
  } else {
    constexpr double kJoin = 1.5;                 // m, end-to-start distance
    constexpr double kTurn = 45.0 * kPi / 180.0;  // rad, heading change at the joint
    for (int a = 0; a < static_cast<int>(lanes.size()); ++a) {
      for (int b = 0; b < static_cast<int>(lanes.size()); ++b) {
        if (a == b) continue;
        const Polyline& la = lanes[a].line;
        const Polyline& lb = lanes[b].line;
        if (norm(la.back() - lb.front()) <= kJoin &&
            heading_difference(end_heading(la), start_heading(lb)) <= kTurn) {
          links.insert({a, b});
        }
      }
    }
    r.notes.push_back("the log has no lane topology (entry/exit lanes): lanes connected where an "
                      "end lies within 1.5 m of a start with a heading change <= 45 deg");
  }

  // Nodes: lane ends joined by links are one node (end key 2a+1, start key 2b).
  UnionFind uf(static_cast<int>(2 * lanes.size()));
  for (const auto& [a, b] : links) uf.unite(2 * a + 1, 2 * b);
  std::map<int, std::pair<Vec2, int>> node_sum;  // root -> (sum of positions, count)
  auto endpoint = [&](int key) {
    const Polyline& l = lanes[key / 2].line;
    return key % 2 == 0 ? l.front() : l.back();
  };
  for (int k = 0; k < static_cast<int>(2 * lanes.size()); ++k) {
    auto& [sum, count] = node_sum[uf.find(k)];
    sum = sum + endpoint(k);
    ++count;
  }
  std::map<int, int> node_id;
  std::ostringstream nodes_xml, edges_xml, cons_xml;
  nodes_xml << "<nodes>\n";
  for (const auto& [root, sc] : node_sum) {
    const int id = static_cast<int>(node_id.size());
    node_id[root] = id;
    const Vec2 p = (1.0 / sc.second) * sc.first;
    nodes_xml << "  <node id=\"n" << id << "\" x=\"" << fmt(p.x, 3) << "\" y=\"" << fmt(p.y, 3)
              << "\"";
    if (o.junction_half_size_m > 0.0) {
      const double h = o.junction_half_size_m;
      nodes_xml << " shape=\"";
      const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
      for (int c = 0; c < 4; ++c) {
        nodes_xml << (c ? " " : "") << fmt(p.x + corners[c][0], 3) << ","
                  << fmt(p.y + corners[c][1], 3);
      }
      nodes_xml << "\"";
    }
    nodes_xml << "/>\n";
  }
  nodes_xml << "</nodes>\n";
  std::vector<bool> kept(lanes.size(), true);
  int loops = 0;
  edges_xml << "<edges>\n";
  for (int a = 0; a < static_cast<int>(lanes.size()); ++a) {
    const LogLane& lane = lanes[a];
    const int from = node_id[uf.find(2 * a)];
    const int to = node_id[uf.find(2 * a + 1)];
    if (from == to) {
      kept[a] = false;
      ++loops;
      continue;
    }
    edges_xml << "  <edge id=\"" << lane.edge_id << "\" from=\"n" << from << "\" to=\"n" << to
              << "\" numLanes=\"1\" spreadType=\"center\" width=\"" << fmt(lane.width, 2) << "\"";
    if (lane.speed > 0.0) edges_xml << " speed=\"" << fmt(lane.speed, 2) << "\"";
    edges_xml << " shape=\"";
    for (std::size_t i = 0; i < lane.line.size(); ++i) {
      edges_xml << (i ? " " : "") << fmt(lane.line[i].x, 3) << "," << fmt(lane.line[i].y, 3);
    }
    edges_xml << "\"/>\n";
  }
  edges_xml << "</edges>\n";
  if (loops > 0) {
    r.notes.push_back(std::to_string(loops) + " lane(s) dropped: start and end joined into one "
                      "node by the topology (a loop)");
  }
  cons_xml << "<connections>\n";
  std::vector<bool> has_out(lanes.size(), false);
  for (const auto& [a, b] : links) {
    if (!kept[a] || !kept[b]) continue;
    has_out[a] = true;
    cons_xml << "  <connection from=\"" << lanes[a].edge_id << "\" to=\"" << lanes[b].edge_id
             << "\" fromLane=\"0\" toLane=\"0\"/>\n";
  }
  for (int a = 0; a < static_cast<int>(lanes.size()); ++a) {
    // An edge without successors in the log gets none in the net (no guessed connections).
    if (kept[a] && !has_out[a]) cons_xml << "  <connection from=\"" << lanes[a].edge_id << "\"/>\n";
  }
  cons_xml << "</connections>\n";
  const fs::path nod = work.path() / "net.nod.xml";
  const fs::path edg = work.path() / "net.edg.xml";
  const fs::path con = work.path() / "net.con.xml";
  write_text(nod, nodes_xml.str());
  write_text(edg, edges_xml.str());
  write_text(con, cons_xml.str());

  bool lefthand = o.traffic_side == TrafficSide::kLeft;
  if (o.traffic_side == TrafficSide::kAuto) {
    const std::string side = d.at("traffic_side").get<std::string>();
    lefthand = side == "left";
    const auto& votes = d.at("traffic_side_votes");
    r.notes.push_back("traffic side detected: " + side + " (antiparallel lane pairs: " +
                      std::to_string(votes.at("right").get<int>()) + " right-hand, " +
                      std::to_string(votes.at("left").get<int>()) + " left-hand)" +
                      (side == "unknown" ? "; using right-hand" : ""));
  }
  std::vector<std::string> args{"--node-files", nod.string(),
                                "--edge-files", edg.string(),
                                "--connection-files", con.string(),
                                "--offset.disable-normalization",
                                "--no-turnarounds",
                                "--output-file", r.net_file};
  if (lefthand) args.push_back("--lefthand");
  r.netconvert_warnings = run_netconvert(args, file, work.path() / "netconvert.log");
  const Net net = parse_net(r.net_file);
  fill_net_counts(net, r);

  // Tracks in the net frame (log coordinates + netconvert's offset, zero here).
  const Vec2 off = net.net_offset;
  Json tracks_out;
  tracks_out["dt"] = d.at("dt");
  tracks_out["num_steps"] = d.at("num_steps");
  tracks_out["sdc_id"] = d.at("sdc_id");
  tracks_out["tracks"] = Json::array();
  const std::string sdc_id = d.at("sdc_id").get<std::string>();
  std::vector<SdcPose> sdc_poses;
  double sdc_speed0 = 0.0;
  for (const Json& t : d.at("tracks")) {
    Json out = t;
    auto shift = [](Json& arr, double by) {
      for (auto& v : arr) v = std::round((v.get<double>() + by) * 1000.0) / 1000.0;
    };
    shift(out["x"], off.x);
    shift(out["y"], off.y);
    if (t.at("id").get<std::string>() == sdc_id) {
      const auto& valid = out.at("valid");
      for (std::size_t k = 0; k < valid.size(); ++k) {
        if (!valid[k].get<bool>()) continue;
        if (sdc_poses.empty()) sdc_speed0 = std::hypot(out["vx"][k].get<double>(),
                                                       out["vy"][k].get<double>());
        sdc_poses.push_back({{out["x"][k].get<double>(), out["y"][k].get<double>()},
                             out["heading"][k].get<double>()});
      }
    }
    tracks_out["tracks"].push_back(std::move(out));
  }
  write_text(r.tracks_file, tracks_out.dump());
  r.num_tracks = static_cast<int>(tracks_out["tracks"].size());

  Route route = o.from_edge.empty() ? sdc_route(net, sdc_poses, r.notes)
                                    : user_route(net, o, r.net_file);
  r.route_edges = route_ids(net, route);
  r.route_length_m = route.length;
  double spawn_s = 0.0;
  if (!route.edges.empty()) {
    spawn_s = project(net.edges[route.edges.front()].lanes[0], sdc_poses.front().p).s;
  }

  const int steps = d.at("num_steps").get<int>();
  r.horizon_steps = steps;
  std::ostringstream y;
  y << "name: " << name << "\n"
    << "description: "
    << yaml_quote("ScenarioNet " + d.at("dataset").get<std::string>() + " scenario " +
                  d.at("id").get<std::string>() + " (" + fs::path(file).filename().string() +
                  "): " + std::to_string(r.num_tracks) + " tracks, " + std::to_string(steps) +
                  " steps")
    << "\n"
    << "map:\n  net: " << yaml_quote(name + ".net.xml") << "\n";
  if (!route.edges.empty()) y << "route:\n  edges: " << yaml_edge_list(r.route_edges) << "\n";
  y << "ego:\n  spawn_lane: 0\n  spawn_position: " << fmt(spawn_s, 2)
    << "\n  initial_speed: " << fmt(sdc_speed0, 3) << "\n"
    << "traffic:\n  density: 0.0\n  replay: " << yaml_quote(name + ".tracks.json")
    << "\n  reactive: " << (o.reactive_traffic ? "true" : "false") << "\n"
    << "task:\n  horizon: " << steps << "\n  success: route_completion\n"
    << "  success_route_completion: " << fmt(o.success_route_completion, 3) << "\n"
    << "  out_of_road: lateral_from_path\n  max_lateral_dist: " << fmt(o.max_lateral_dist_m, 2)
    << "\n"
    << kEvalSeedsYaml;
  write_text(r.scenario_file, y.str());
  r.import_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

/// OpenDRIVE's traffic rule: true when some road says rule="LHT" and none says "RHT" (roads
/// without the attribute, OpenDRIVE < 1.5, are right-hand traffic by the standard).
bool opendrive_left_hand(const std::string& xodr_text) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xodr_text.c_str()) != tinyxml2::XML_SUCCESS) return false;
  const auto* root = doc.FirstChildElement("OpenDRIVE");
  if (root == nullptr) return false;
  bool left = false;
  for (const auto* r = root->FirstChildElement("road"); r; r = r->NextSiblingElement("road")) {
    const char* rule = r->Attribute("rule");
    if (rule == nullptr) continue;
    if (std::strcmp(rule, "RHT") == 0) return false;
    left = left || std::strcmp(rule, "LHT") == 0;
  }
  return left;
}

}  // namespace

ImportResult import_osm(const std::string& osm_file, const ImportOptions& options) {
  return import_with_netconvert(osm_file, "OpenStreetMap", options, [&](const fs::path& work) {
    // netconvert reads a comma-separated list of files: a name with a comma goes in as a copy
    std::string input = osm_file;
    if (osm_file.find(',') != std::string::npos) {
      input = (work / "input.osm").string();
      fs::copy_file(osm_file, input, fs::copy_options::overwrite_existing);
    }
    std::vector<std::string> args{
        "--osm-files", input, "--geometry.remove", "--ramps.guess", "--junctions.join",
        "--roundabouts.guess", "--tls.guess-signals", "--tls.discard-simple", "--tls.join",
        "--keep-edges.by-vclass", "passenger", "--remove-edges.isolated"};
    // OSM data does not say which side traffic keeps to: right unless the options say left.
    if (options.traffic_side == TrafficSide::kLeft) args.push_back("--lefthand");
    return args;
  });
}

ImportResult import_opendrive(const std::string& xodr_file, const ImportOptions& options) {
  return import_with_netconvert(xodr_file, "OpenDRIVE", options, [&](const fs::path& work) {
    // Coordinates are local: the file's <geoReference> is dropped (a copy without it is
    // converted), so the net carries no geo-projection.
    std::string text = read_text(xodr_file);
    const auto begin = text.find("<geoReference");
    if (begin != std::string::npos) {
      const auto close = text.find("</geoReference>", begin);
      const auto self_close = text.find("/>", begin);
      const auto tag_end = text.find('>', begin);
      std::size_t end = std::string::npos;
      if (self_close != std::string::npos && self_close + 1 == tag_end) {
        end = tag_end + 1;
      } else if (close != std::string::npos) {
        end = close + std::strlen("</geoReference>");
      }
      if (end != std::string::npos) text.erase(begin, end - begin);
    }
    const fs::path local = work / "local.xodr";
    write_text(local, text);
    std::vector<std::string> args{"--opendrive-files", local.string(), "--keep-edges.by-vclass",
                                  "passenger", "--remove-edges.isolated"};
    const bool left = options.traffic_side == TrafficSide::kLeft ||
                      (options.traffic_side == TrafficSide::kAuto && opendrive_left_hand(text));
    if (left) args.push_back("--lefthand");
    return args;
  });
}

std::vector<ImportResult> import_scenarionet(const std::string& dir_or_file,
                                             const ImportOptions& options) {
  check_common_options(options);
  std::error_code ec;
  if (fs::is_directory(dir_or_file, ec)) {
    if (!options.name.empty()) check_name(options.name);
    make_out_dir(options.out_dir);
    std::vector<std::string> files;
    {
      WorkDir work(options, options.name.empty() ? "dataset" : options.name);
      const fs::path list = work.path() / "list.json";
      const Json j = run_reader({"list", dir_or_file, list.string()}, options, list,
                                work.path() / "reader.log", dir_or_file);
      files = j.at("scenarios").get<std::vector<std::string>>();
    }
    std::vector<ImportResult> results;
    std::set<std::string> names;
    for (const auto& f : files) {
      std::string name = sanitize_name(fs::path(f).stem().string());
      if (!options.name.empty()) name = options.name + "_" + name;
      if (!names.insert(name).second) {
        throw InputError(at_location(dir_or_file, 0, "two scenarios map to the name '" + name +
                                                         "' (rename one of the files)"));
      }
      results.push_back(import_one_scenario(f, name, options));
    }
    return results;
  }
  check_input_file(dir_or_file, "ScenarioNet scenario");
  const std::string name = options.name.empty()
                               ? sanitize_name(fs::path(dir_or_file).stem().string())
                               : options.name;
  return {import_one_scenario(dir_or_file, name, options)};
}

// ---------------------------------------------------------------------------------------------
// Tracks files.

}  // namespace lidarad::networks
