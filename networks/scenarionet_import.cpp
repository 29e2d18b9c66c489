// The ScenarioNet importer: a log scenario becomes a SUMO net, a tracks file and a replay scenario (networks/importers.h).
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

namespace lidarad::networks {

using namespace detail;

namespace {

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
}  // namespace

double detail::sdc_moving_distance(const Json& d) {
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

void detail::check_reader_dump(const Json& d, const std::string& input) {
  // every key and type the importer reads below; numbers finite, arrays of a track of one length
  auto bad = [&input](const std::string& where, const std::string& what) {
    return BackendError("scenarionet_reader.py wrote a dump the importer cannot use for " + input + ": " + where +
                        ": expected " + what);
  };
  auto number = [&](const Json& v, const std::string& where) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw bad(where, "a finite number");
  };
  auto numbers = [&](const Json& obj, const char* key, const std::string& where) -> std::size_t {
    if (!obj.contains(key) || !obj[key].is_array()) throw bad(where + "." + key, "an array of numbers");
    for (std::size_t i = 0; i < obj[key].size(); ++i) number(obj[key][i], where + "." + key + "[" + std::to_string(i) + "]");
    return obj[key].size();
  };
  auto string = [&](const Json& obj, const char* key, const std::string& where) {
    if (!obj.contains(key) || !obj[key].is_string()) throw bad(where + "." + key, "a string");
  };
  auto strings = [&](const Json& obj, const char* key, const std::string& where) {
    if (!obj.contains(key) || !obj[key].is_array()) throw bad(where + "." + key, "an array of strings");
    for (const Json& v : obj[key])
      if (!v.is_string()) throw bad(where + "." + key, "an array of strings");
  };
  if (!d.is_object()) throw bad("the dump", "a JSON object");
  for (const char* key : {"sdc_id", "dataset", "id", "traffic_side"}) string(d, key, "dump");
  if (!d.contains("dt")) throw bad("dump.dt", "a finite number");
  number(d["dt"], "dump.dt");
  if (!d.contains("num_steps") || !d["num_steps"].is_number_integer() || d["num_steps"].get<long long>() < 0 ||
      d["num_steps"].get<long long>() > std::numeric_limits<int>::max())
    throw bad("dump.num_steps", "an integer >= 0");
  if (!d.contains("has_lane_topology") || !d["has_lane_topology"].is_boolean())
    throw bad("dump.has_lane_topology", "true or false");
  if (!d.contains("traffic_side_votes") || !d["traffic_side_votes"].is_object()) throw bad("dump.traffic_side_votes", "an object");
  for (const char* key : {"right", "left"}) {
    const Json& v = d["traffic_side_votes"];
    if (!v.contains(key) || !v[key].is_number_integer() || std::llabs(v[key].get<long long>()) > 1000000000LL)
      throw bad(std::string("dump.traffic_side_votes.") + key, "an integer");
  }
  if (!d.contains("lanes") || !d["lanes"].is_array()) throw bad("dump.lanes", "an array of lanes");
  for (std::size_t i = 0; i < d["lanes"].size(); ++i) {
    const Json& l = d["lanes"][i];
    const std::string where = "dump.lanes[" + std::to_string(i) + "]";
    if (!l.is_object()) throw bad(where, "an object");
    string(l, "id", where);
    if (numbers(l, "x", where) != numbers(l, "y", where)) throw bad(where, "x and y of one length");
    if (!l.contains("width")) throw bad(where + ".width", "a finite number");
    number(l["width"], where + ".width");
    if (!(l["width"].get<double>() > 0.0)) throw bad(where + ".width", "a width > 0 m");
    if (!l.contains("speed_limit")) throw bad(where + ".speed_limit", "a number or null");
    if (!l["speed_limit"].is_null()) number(l["speed_limit"], where + ".speed_limit");
    strings(l, "entry", where);
    strings(l, "exit", where);
  }
  if (!d.contains("tracks") || !d["tracks"].is_array()) throw bad("dump.tracks", "an array of tracks");
  for (std::size_t i = 0; i < d["tracks"].size(); ++i) {
    const Json& t = d["tracks"][i];
    const std::string where = "dump.tracks[" + std::to_string(i) + "]";
    if (!t.is_object()) throw bad(where, "an object");
    string(t, "id", where);
    if (!t.contains("valid") || !t["valid"].is_array()) throw bad(where + ".valid", "an array of true/false");
    for (const Json& v : t["valid"])
      if (!v.is_boolean()) throw bad(where + ".valid", "an array of true/false");
    const std::size_t n = t["valid"].size();
    for (const char* key : {"x", "y", "heading", "vx", "vy"})
      if (numbers(t, key, where) != n) throw bad(where + "." + key, "as many entries as valid");
  }
}

detail::ScenarioNetPlainNet detail::scenarionet_plain_net(const Json& d, const ImportOptions& o, const std::string& file,
                                                          std::vector<std::string>* notes) {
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
    notes->push_back(std::to_string(dropped) + " lane(s) dropped: centre line shorter than 0.5 m "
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
    notes->push_back("the log has no lane topology (entry/exit lanes): lanes connected where an "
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
    notes->push_back(std::to_string(loops) + " lane(s) dropped: start and end joined into one "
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
  return {nodes_xml.str(), edges_xml.str(), cons_xml.str()};
}

namespace {

ImportResult import_one_scenario(const std::string& file, const std::string& name,
                                 const ImportOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  check_input_file(file, "ScenarioNet scenario");
  check_name(name);
  OutputFolder out(o);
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

  check_reader_dump(d, file);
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

  const ScenarioNetPlainNet plain = scenarionet_plain_net(d, o, file, &r.notes);
  const fs::path nod = work.path() / "net.nod.xml";
  const fs::path edg = work.path() / "net.edg.xml";
  const fs::path con = work.path() / "net.con.xml";
  write_text(nod, plain.nodes);
  write_text(edg, plain.edges);
  write_text(con, plain.connections);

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
  out.commit();
  return r;
}

}  // namespace

std::vector<ImportResult> import_scenarionet(const std::string& dir_or_file,
                                             const ImportOptions& options) {
  check_common_options(options);
  std::error_code ec;
  if (fs::is_directory(dir_or_file, ec)) {
    if (!options.name.empty()) check_name(options.name);
    OutputFolder out(options);  // a dataset imports whole or not at all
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
    out.commit();
    return results;
  }
  check_input_file(dir_or_file, "ScenarioNet scenario");
  const std::string name = options.name.empty()
                               ? sanitize_name(fs::path(dir_or_file).stem().string())
                               : options.name;
  return {import_one_scenario(dir_or_file, name, options)};
}

}  // namespace lidarad::networks
