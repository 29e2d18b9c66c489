#include "cosim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <set>

#include "core/error.h"

namespace lidarad::cosim {
namespace {

namespace fs = std::filesystem;

int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

void check_keys(const YAML::Node& node, const std::string& section, const std::set<std::string>& allowed,
                const std::string& file) {
  if (!node.IsMap()) throw InputError(at_location(file, line_of(node), "'" + section + "' must be a mapping"));
  for (const auto& kv : node) {
    if (!kv.first.IsScalar())  // a YAML complex key ("? ...")
      throw InputError(at_location(file, line_of(kv.first), "a key of " + section + " must be a plain name"));
    const auto key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(at_location(file, line_of(kv.first), "unknown key '" + key + "' in " + section +
                                                                 " (expected one of: " + list + ")"));
    }
  }
}

template <typename T>
T get(const YAML::Node& node, const std::string& key, const std::string& file, const std::string& what) {
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(at_location(file, line_of(node[key]), "'" + key + "' must be " + what));
  }
}

std::string resolve(const std::string& path, const std::string& yaml_file) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  // error_code overloads: a path the OS refuses (too long, a loop) is reported as "not found"
  // by the caller, not thrown as std::filesystem::filesystem_error
  std::error_code ec;
  const fs::path joined = fs::absolute(fs::path(yaml_file).parent_path() / path, ec);
  const fs::path canonical = fs::weakly_canonical(joined, ec);
  return (ec ? joined : canonical).string();
}

bool file_exists(const std::string& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

}  // namespace

const char* to_string(TrafficMode mode) {
  switch (mode) {
    case TrafficMode::kAuto: return "auto";
    case TrafficMode::kTrigger: return "trigger";
    case TrafficMode::kRespawn: return "respawn";
    case TrafficMode::kBasic: return "basic";
    case TrafficMode::kHybrid: return "hybrid";
  }
  return "?";
}

void ScenarioSpec::validate() const {
  const std::string where = file.empty() ? "scenario '" + name + "'" : file;
  if (name.empty()) throw InputError(where + ": the scenario needs a 'name'");
  const int map_sources = (!map.net_file.empty()) + (!map.blocks.empty()) + (map.num_blocks > 0) + (!map.scenarionet.empty());
  if (map_sources != 1)
    throw InputError(where + ": 'map' needs exactly one of 'net', 'blocks', 'num_blocks' or 'scenarionet'");
  if (!(density >= 0.0 && density <= 1.0))
    throw InputError(where + ": traffic density " + std::to_string(density) + " is out of range (expected 0 to 1)");
  if (horizon < 1) throw InputError(where + ": task.horizon must be at least 1");
  if (spawn_position < 0.0) throw InputError(where + ": ego.spawn_position must be >= 0 m");
  if (initial_speed < 0.0) throw InputError(where + ": ego.initial_speed must be >= 0 m/s");
  if (desired_speed_kmh <= 0.0) throw InputError(where + ": traffic.desired_speed_kmh must be > 0");
  if (!(success_route_completion > 0.0 && success_route_completion <= 1.5))
    throw InputError(where + ": task.success_route_completion must be in (0, 1.5]");
  if (max_lateral_dist <= 0.0) throw InputError(where + ": task.max_lateral_dist must be > 0");
  if (map.procedural() && map.lanes != 0 && (map.lanes < 1 || map.lanes > 3))
    throw InputError(where + ": map.lanes must be 1, 2, 3 or 'random'");
  if (eval_seeds.empty()) throw InputError(where + ": seeds.eval must list at least one seed");
  if (train_seed_count < 1) throw InputError(where + ": seeds.train.count must be >= 1");
}

ScenarioSpec load_scenario_spec(const std::string& path) {
  if (!file_exists(path)) throw InputError(path + ": scenario file not found");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw InputError(at_location(path, e.mark.line + 1, "malformed YAML: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": cannot read YAML: " + e.what());
  }
  ScenarioSpec s;
  s.file = fs::absolute(path).string();
  check_keys(root, "the scenario", {"name", "description", "map", "route", "ego", "traffic", "task", "seeds"}, path);
  if (!root["name"]) throw InputError(path + ": the scenario needs a 'name'");
  s.name = get<std::string>(root, "name", path, "a string");
  if (!std::regex_match(s.name, std::regex("[A-Za-z0-9_\\-]+")))
    throw InputError(at_location(path, line_of(root["name"]), "name '" + s.name + "' may only use letters, digits, _ and -"));
  if (root["description"]) s.description = get<std::string>(root, "description", path, "a string");

  if (!root["map"]) throw InputError(path + ": the scenario needs a 'map' section");
  const auto map = root["map"];
  check_keys(map, "map", {"net", "blocks", "num_blocks", "lanes", "lane_width", "traffic_lights", "scenarionet"}, path);
  if (map["scenarionet"]) {
    s.map.scenarionet = resolve(get<std::string>(map, "scenarionet", path, "a path"), path);
    if (!file_exists(s.map.scenarionet))
      throw InputError(at_location(path, line_of(map["scenarionet"]), "ScenarioNet scenario not found: " + s.map.scenarionet));
  }
  if (map["net"]) s.map.net_file = resolve(get<std::string>(map, "net", path, "a path"), path);
  if (map["blocks"]) s.map.blocks = get<std::string>(map, "blocks", path, "a string of block letters");
  if (map["num_blocks"]) s.map.num_blocks = get<int>(map, "num_blocks", path, "an integer");
  if (map["lanes"]) {
    if (map["lanes"].IsScalar() && map["lanes"].as<std::string>() == "random") s.map.lanes = 0;
    else s.map.lanes = get<int>(map, "lanes", path, "an integer or 'random'");
  }
  if (map["lane_width"]) {
    if (map["lane_width"].IsScalar() && map["lane_width"].as<std::string>() == "random") s.map.lane_width = 0.0;
    else s.map.lane_width = get<double>(map, "lane_width", path, "a number (m) or 'random'");
  }
  if (map["traffic_lights"]) s.map.traffic_lights = get<bool>(map, "traffic_lights", path, "true or false");
  if (!s.map.net_file.empty() && !file_exists(s.map.net_file))
    throw InputError(at_location(path, line_of(map["net"]), "net file not found: " + s.map.net_file));

  if (const auto route = root["route"]) {
    check_keys(route, "route", {"edges", "from", "to"}, path);
    if (route["edges"]) s.route_edges = get<std::vector<std::string>>(route, "edges", path, "a list of edge ids");
    if (route["from"]) s.route_from = get<std::string>(route, "from", path, "an edge id");
    if (route["to"]) s.route_to = get<std::string>(route, "to", path, "an edge id");
  }
  if (const auto ego = root["ego"]) {
    check_keys(ego, "ego", {"spawn_lane", "spawn_position", "initial_speed"}, path);
    if (ego["spawn_lane"]) {
      if (ego["spawn_lane"].IsScalar() && ego["spawn_lane"].as<std::string>() == "random") s.spawn_lane = -1;
      else s.spawn_lane = get<int>(ego, "spawn_lane", path, "a lane index or 'random'");
    }
    if (ego["spawn_position"]) s.spawn_position = get<double>(ego, "spawn_position", path, "a number (m)");
    if (ego["initial_speed"]) s.initial_speed = get<double>(ego, "initial_speed", path, "a number (m/s)");
  }
  if (const auto traffic = root["traffic"]) {
    check_keys(traffic, "traffic", {"density", "mode", "placement", "need_inverse_traffic", "desired_speed_kmh", "replay", "reactive"}, path);
    if (traffic["density"]) {
      // the paper's density presets by name, or any number in [0, 1]
      const auto text = traffic["density"].IsScalar() ? traffic["density"].as<std::string>() : std::string();
      if (text == "low") s.density = 0.10;
      else if (text == "medium") s.density = 0.20;
      else if (text == "high") s.density = 0.30;
      else s.density = get<double>(traffic, "density", path, "a number in [0, 1] or low (0.10) / medium (0.20) / high (0.30)");
    }
    if (traffic["mode"]) {
      const auto mode = get<std::string>(traffic, "mode", path, "auto, trigger, respawn, basic or hybrid");
      if (mode == "auto") s.traffic_mode = TrafficMode::kAuto;
      else if (mode == "trigger") s.traffic_mode = TrafficMode::kTrigger;
      else if (mode == "respawn") s.traffic_mode = TrafficMode::kRespawn;
      else if (mode == "basic") s.traffic_mode = TrafficMode::kBasic;
      else if (mode == "hybrid") s.traffic_mode = TrafficMode::kHybrid;
      else throw InputError(at_location(path, line_of(traffic["mode"]), "traffic.mode '" + mode + "' is unknown (expected auto, trigger, respawn, basic or hybrid)"));
    }
    if (traffic["placement"]) {
      const auto v = get<std::string>(traffic, "placement", path, "auto, blocks or sumo_edges");
      if (v == "auto") s.traffic_placement = TrafficPlacement::kAuto;
      else if (v == "blocks") s.traffic_placement = TrafficPlacement::kBlocks;
      else if (v == "sumo_edges") s.traffic_placement = TrafficPlacement::kSumoEdges;
      else throw InputError(at_location(path, line_of(traffic["placement"]), "traffic.placement '" + v + "' is unknown (expected auto, blocks or sumo_edges)"));
      if (s.traffic_placement == TrafficPlacement::kBlocks && !s.map.procedural())
        throw InputError(at_location(path, line_of(traffic["placement"]), "traffic.placement 'blocks' needs a procedural map (map.blocks or map.num_blocks); a net file has no blocks (use auto or sumo_edges)"));
    }
    if (traffic["need_inverse_traffic"]) s.need_inverse_traffic = get<bool>(traffic, "need_inverse_traffic", path, "true or false");
    if (traffic["desired_speed_kmh"]) s.desired_speed_kmh = get<double>(traffic, "desired_speed_kmh", path, "a number (km/h)");
    if (traffic["replay"]) s.replay_file = resolve(get<std::string>(traffic, "replay", path, "a path"), path);
    if (traffic["reactive"]) s.reactive = get<bool>(traffic, "reactive", path, "true or false");
  }
  if (const auto task = root["task"]) {
    check_keys(task, "task", {"horizon", "reward", "success", "success_route_completion", "out_of_road", "max_lateral_dist"}, path);
    if (task["horizon"]) s.horizon = get<int>(task, "horizon", path, "an integer (steps)");
    if (const auto r = task["reward"]) {
      check_keys(r, "task.reward", {"driving", "speed", "success", "out_of_road", "crash_vehicle"}, path);
      if (r["driving"]) s.reward.driving = get<double>(r, "driving", path, "a number");
      if (r["speed"]) s.reward.speed = get<double>(r, "speed", path, "a number");
      if (r["success"]) s.reward.success = get<double>(r, "success", path, "a number");
      if (r["out_of_road"]) s.reward.out_of_road = get<double>(r, "out_of_road", path, "a number");
      if (r["crash_vehicle"]) s.reward.crash_vehicle = get<double>(r, "crash_vehicle", path, "a number");
    }
    if (task["success"]) {
      const auto v = get<std::string>(task, "success", path, "route_end or route_completion");
      if (v == "route_end") s.success = SuccessRule::kRouteEnd;
      else if (v == "route_completion") s.success = SuccessRule::kRouteCompletion;
      else throw InputError(at_location(path, line_of(task["success"]), "task.success '" + v + "' is unknown (expected route_end or route_completion)"));
    }
    if (task["success_route_completion"]) s.success_route_completion = get<double>(task, "success_route_completion", path, "a number");
    if (task["out_of_road"]) {
      const auto v = get<std::string>(task, "out_of_road", path, "road_surface or lateral_from_path");
      if (v == "road_surface") s.out_of_road = OutOfRoadRule::kRoadSurface;
      else if (v == "lateral_from_path") s.out_of_road = OutOfRoadRule::kLateralFromPath;
      else throw InputError(at_location(path, line_of(task["out_of_road"]), "task.out_of_road '" + v + "' is unknown (expected road_surface or lateral_from_path)"));
    }
    if (task["max_lateral_dist"]) s.max_lateral_dist = get<double>(task, "max_lateral_dist", path, "a number (m)");
  }
  if (const auto seeds = root["seeds"]) {
    check_keys(seeds, "seeds", {"train", "eval"}, path);
    if (const auto t = seeds["train"]) {
      check_keys(t, "seeds.train", {"start", "count"}, path);
      if (t["start"]) s.train_seed_start = get<uint64_t>(t, "start", path, "a non-negative integer");
      if (t["count"]) s.train_seed_count = get<uint64_t>(t, "count", path, "a positive integer");
    }
    if (seeds["eval"]) s.eval_seeds = get<std::vector<uint64_t>>(seeds, "eval", path, "a list of non-negative integers");
  }
  s.validate();
  return s;
}

std::shared_ptr<const Scenario> Scenario::compile(const ScenarioSpec& spec, const std::string& net_file,
                                                  const std::vector<BlockTraffic>& blocks) {
  spec.validate();
  auto sc = std::make_shared<Scenario>();
  sc->spec = spec;
  sc->net_file = fs::absolute(net_file).string();
  sc->map = RoadMap::load(sc->net_file);
  const RoadMap& map = *sc->map;
  const std::string where = spec.file.empty() ? spec.name : spec.file;
  auto edge_index = [&](const std::string& id) {
    const int e = map.find_edge(id);
    if (e < 0 || map.edge(e).internal)
      throw InputError(where + ": route edge '" + id + "' is not an edge of " + net_file);
    return e;
  };
  if (!spec.route_edges.empty()) {
    std::vector<int> route;
    for (const auto& id : spec.route_edges) route.push_back(edge_index(id));
    for (size_t i = 0; i + 1 < route.size(); ++i) {
      const auto& succ = map.edge(route[i]).successors;
      if (std::find(succ.begin(), succ.end(), route[i + 1]) == succ.end())
        throw InputError(where + ": route does not connect: " + spec.route_edges[i] + " -> " + spec.route_edges[i + 1]);
    }
    sc->routes.push_back(route);
  } else {
    std::vector<int> starts = spec.route_from.empty() ? map.source_edges() : std::vector<int>{edge_index(spec.route_from)};
    std::vector<int> ends = spec.route_to.empty() ? map.sink_edges() : std::vector<int>{edge_index(spec.route_to)};
    for (int a : starts)
      for (int b : ends) {
        auto r = map.shortest_route(a, b);
        if (!r.empty() && (a != b || starts.size() == 1)) sc->routes.push_back(r);
      }
    // a route back out where it came in (a U-turn through a roundabout) only when nothing else
    std::vector<std::vector<int>> forward;
    for (const auto& r : sc->routes) {
      const auto& opp = map.opposite_edges(r.front());
      if (std::find(opp.begin(), opp.end(), r.back()) == opp.end()) forward.push_back(r);
    }
    if (!forward.empty()) sc->routes = forward;
    if (sc->routes.empty())
      throw InputError(where + ": no drivable route" +
                       (spec.route_from.empty() ? std::string() : " from '" + spec.route_from + "'") +
                       (spec.route_to.empty() ? std::string() : " to '" + spec.route_to + "'") + " in " + net_file);
  }
  for (const auto& r : sc->routes) {
    const auto& first = map.edge(r.front());
    if (spec.spawn_lane >= static_cast<int>(first.lanes.size()))
      throw InputError(where + ": ego.spawn_lane " + std::to_string(spec.spawn_lane) + " does not exist on edge '" +
                       first.id + "' (" + std::to_string(first.lanes.size()) + " lanes)");
    if (spec.spawn_position >= map.edge_length(r.front()))
      throw InputError(where + ": ego.spawn_position is beyond the end of edge '" + first.id + "'");
  }
  // background traffic: every normal edge to every exit it reaches
  for (size_t e = 0; e < map.edges().size(); ++e) {
    if (map.edge(static_cast<int>(e)).internal) continue;
    for (int sink : map.sink_edges()) {
      auto r = map.shortest_route(static_cast<int>(e), sink);
      if (!r.empty()) sc->traffic_routes.push_back(r);
    }
  }
  // traffic placement: MetaDrive's blocks where the generator gave them
  sc->traffic_placement = spec.traffic_placement == TrafficPlacement::kAuto
                              ? (blocks.empty() ? TrafficPlacement::kSumoEdges : TrafficPlacement::kBlocks)
                              : spec.traffic_placement;
  const bool on_blocks = sc->traffic_placement == TrafficPlacement::kBlocks;
  sc->traffic_mode = spec.traffic_mode == TrafficMode::kAuto ? (on_blocks ? TrafficMode::kTrigger : TrafficMode::kRespawn)
                                                               : spec.traffic_mode;
  if (!on_blocks && (sc->traffic_mode == TrafficMode::kTrigger || sc->traffic_mode == TrafficMode::kHybrid))
    throw InputError(where + ": traffic.mode '" + to_string(sc->traffic_mode) +
                     "' needs traffic.placement blocks (a procedural map's blocks to trigger); use auto, respawn or basic");
  if (on_blocks) {
    if (blocks.empty())
      throw InputError(where + ": traffic.placement 'blocks' needs the block generator's blocks (a procedural map)");
    auto lanes_of = [&](const std::vector<std::string>& ids, std::vector<int>* out) {
      for (const auto& id : ids) {
        const int e = map.find_edge(id);
        if (e < 0) throw InputError(where + ": block traffic edge '" + id + "' is not an edge of " + net_file);
        out->insert(out->end(), map.edge(e).lanes.begin(), map.edge(e).lanes.end());
      }
    };
    for (const auto& b : blocks) {
      TrafficBlockLanes t;
      t.type = b.type;
      t.index = b.index;
      if (!b.trigger_edge.empty()) {
        t.trigger_edge = map.find_edge(b.trigger_edge);
        if (t.trigger_edge < 0) throw InputError(where + ": block trigger edge '" + b.trigger_edge + "' is not an edge of " + net_file);
      }
      lanes_of(b.spawn_edges, &t.spawn_lanes);
      lanes_of(b.respawn_edges, &t.respawn_lanes);
      lanes_of(b.inverse_edges, &t.inverse_lanes);
      sc->traffic_blocks.push_back(std::move(t));
    }
  }
  // MetaDrive's traffic mix (S 0.2, M 0.3, L 0.3, XL 0.2) with its car sizes
  const double v0 = spec.desired_speed_kmh / 3.6;
  const struct {
    const char* id;
    double length, width, p;
  } classes[] = {{"S", 4.3, 1.7, 0.2}, {"M", 4.6, 1.85, 0.3}, {"L", 4.87, 2.046, 0.3}, {"XL", 5.74, 2.3, 0.2}};
  for (const auto& c : classes) {
    TrafficVehicleClass vc;
    vc.type.id = c.id;
    vc.type.length = c.length;
    vc.type.width = c.width;
    vc.type.max_speed = v0;
    vc.probability = c.p;
    sc->vehicle_classes.push_back(vc);
  }
  if (!spec.replay_file.empty()) {
    sc->log = std::make_shared<TrackLog>(load_track_log(spec.replay_file));
    const Track& sdc = sc->log->sdc();
    for (size_t k = 0; k < sdc.valid.size(); ++k) {
      if (!sdc.valid[k]) continue;
      const Eigen::Vector2d p(sdc.x[k], sdc.y[k]);
      // drop repeated points (a standing SDC) so every segment has a direction
      if (!sc->reference_path.empty() && (p - sc->reference_path.back()).norm() < 0.05) continue;
      sc->reference_cum_s.push_back(sc->reference_path.empty() ? 0.0 : sc->reference_cum_s.back() + (p - sc->reference_path.back()).norm());
      sc->reference_path.push_back(p);
    }
    if (sc->reference_path.size() < 2) {
      // ScenarioEnv: a reference shorter than 2 m counts as success at once; keep a tiny path
      const Eigen::Vector2d p0 = sc->reference_path.empty() ? Eigen::Vector2d(sdc.x[0], sdc.y[0]) : sc->reference_path[0];
      sc->reference_path = {p0, p0 + Eigen::Vector2d(std::cos(sdc.heading[0]), std::sin(sdc.heading[0])) * 0.1};
      sc->reference_cum_s = {0.0, 0.1};
    }
  }
  sc->ego_type.id = "ego_type";
  sc->ego_type.max_speed = 80.0 / 3.6;
  return sc;
}

ScenarioProvider fixed_net_provider(const ScenarioSpec& spec) {
  if (spec.map.net_file.empty())
    throw InputError((spec.file.empty() ? spec.name : spec.file) +
                     ": a procedural map needs the network generator (networks/), not a fixed net");
  auto scenario = Scenario::compile(spec, spec.map.net_file);
  return [scenario](uint64_t) { return scenario; };
}

}  // namespace lidarad::cosim
