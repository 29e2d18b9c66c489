#include "cosim/traffic_spawner.h"

#include <algorithm>
#include <cmath>

namespace lidarad::cosim {
namespace {

constexpr double kMinDensity = 0.01;  // MetaDrive: a density below 0.01 means no traffic

bool is_trigger_style(TrafficMode m) { return m == TrafficMode::kTrigger || m == TrafficMode::kHybrid; }
bool replaces(TrafficMode m) { return m == TrafficMode::kRespawn || m == TrafficMode::kHybrid; }

}  // namespace

TrafficSpawner::TrafficSpawner(const TrafficSpawnerOptions& options) : options_(options) {}

void TrafficSpawner::set_scenario(std::shared_ptr<const Scenario> scenario) {
  scenario_ = std::move(scenario);
  const Scenario& sc = *scenario_;
  const RoadMap& map = *sc.map;
  routes_from_edge_.assign(map.edges().size(), {});
  entry_routes_.clear();
  const auto sources = map.source_edges();
  for (size_t r = 0; r < sc.traffic_routes.size(); ++r) {
    const int first = sc.traffic_routes[r].front();
    routes_from_edge_[static_cast<size_t>(first)].push_back(static_cast<int>(r));
    if (std::find(sources.begin(), sources.end(), first) != sources.end()) entry_routes_.push_back(static_cast<int>(r));
  }
  respawn_lanes_.clear();
  for (size_t b = 1; b < sc.traffic_blocks.size(); ++b) {
    const auto& lanes = sc.traffic_blocks[b].respawn_lanes;
    respawn_lanes_.insert(respawn_lanes_.end(), lanes.begin(), lanes.end());
  }
}

const VehicleTypeSpec& TrafficSpawner::draw_type(std::mt19937_64& rng) const {
  const auto& classes = scenario_->vehicle_classes;
  double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  size_t c = 0;
  while (c + 1 < classes.size() && u > classes[c].probability) u -= classes[c++].probability;
  return classes[c].type;
}

RouteHandle TrafficSpawner::route(TrafficBackend& backend, int route_index) {
  RouteHandle& route = routes_[static_cast<size_t>(route_index)];
  if (!route.valid()) {
    std::vector<std::string> edges;
    for (int e : scenario_->traffic_routes[static_cast<size_t>(route_index)]) edges.push_back(scenario_->map->edge(e).id);
    route = backend.add_route(edges);
  }
  return route;
}

VehicleHandle TrafficSpawner::add_car(TrafficBackend& backend, std::mt19937_64& rng, int lane, double centre) {
  const RoadMap& map = *scenario_->map;
  const Lane& l = map.lane(lane);
  const auto& routes = routes_from_edge_[static_cast<size_t>(l.edge)];
  if (routes.empty()) return {};
  const VehicleTypeSpec& type = draw_type(rng);
  const int r = routes[std::uniform_int_distribution<size_t>(0, routes.size() - 1)(rng)];
  // SUMO places a vehicle by its front bumper; MetaDrive's spawn longitude is the car's centre
  const double front = std::min(l.length, centre + 0.5 * type.length);
  return backend.add_vehicle(route(backend, r), type.id, l.index, front, 0.0);
}

std::vector<TrafficSpawner::Slot> TrafficSpawner::slots_of(const std::vector<int>& lanes) const {
  std::vector<Slot> slots;
  for (int lane : lanes) {
    const int n = static_cast<int>(std::floor(scenario_->map->lane(lane).length / options_.slot_spacing));
    for (int k = 0; k < n; ++k) slots.push_back({lane, k * options_.slot_spacing});
  }
  return slots;
}

double TrafficSpawner::lanes_length(const std::vector<int>& lanes) const {
  double total = 0.0;
  for (int lane : lanes) total += scenario_->map->lane(lane).length;
  return total;
}

void TrafficSpawner::reset(TrafficBackend& backend, std::mt19937_64& rng, const Pose2& ego, int ego_start_edge) {
  routes_.assign(scenario_->traffic_routes.size(), RouteHandle{});
  blocks_.clear();
  next_block_ = 0;
  ego_start_edge_ = ego_start_edge;
  initial_count_ = 0;
  metadrive_count_ = scenario_->traffic_placement == TrafficPlacement::kBlocks ? 0 : -1;
  if (scenario_->spec.density < kMinDensity) return;
  if (scenario_->traffic_placement == TrafficPlacement::kBlocks) {
    reset_blocks(backend, rng);
  } else {
    reset_sumo_edges(backend, rng, ego);
  }
}

void TrafficSpawner::reset_blocks(TrafficBackend& backend, std::mt19937_64& rng) {
  const Scenario& sc = *scenario_;
  const double density = sc.spec.density;
  if (is_trigger_style(sc.traffic_mode)) {
    // every block but the first: floor(floor(sum L / 10) * density) cars at random slots, frozen
    for (size_t b = 1; b < sc.traffic_blocks.size(); ++b) {
      const TrafficBlockLanes& blk = sc.traffic_blocks[b];
      std::vector<int> lanes = blk.spawn_lanes;
      if (sc.spec.need_inverse_traffic) lanes.insert(lanes.end(), blk.inverse_lanes.begin(), blk.inverse_lanes.end());
      BlockCars cars;
      cars.block = static_cast<int>(b);
      cars.trigger_edge = blk.trigger_edge;
      const int spawn_points = static_cast<int>(std::floor(lanes_length(lanes) / options_.slot_spacing));
      cars.metadrive_count = static_cast<int>(std::floor(spawn_points * density));
      std::vector<Slot> slots = slots_of(lanes);
      std::shuffle(slots.begin(), slots.end(), rng);
      const size_t count = std::min(slots.size(), static_cast<size_t>(cars.metadrive_count));
      for (size_t k = 0; k < count; ++k) {
        const VehicleHandle h = add_car(backend, rng, slots[k].lane, slots[k].centre);
        if (!h.valid()) continue;
        backend.set_frozen(h, true);
        cars.handles.push_back(h);
      }
      metadrive_count_ += cars.metadrive_count;
      initial_count_ += static_cast<int>(cars.handles.size());
      blocks_.push_back(std::move(cars));
    }
    return;
  }
  // respawn / basic: ceil(density * floor(L / 10)) cars on every respawn lane, moving at once
  for (int lane : respawn_lanes_) {
    std::vector<Slot> slots = slots_of({lane});
    const int count = static_cast<int>(std::ceil(density * static_cast<double>(slots.size())));
    metadrive_count_ += count;
    std::shuffle(slots.begin(), slots.end(), rng);
    for (int k = 0; k < count && k < static_cast<int>(slots.size()); ++k)
      if (add_car(backend, rng, slots[static_cast<size_t>(k)].lane, slots[static_cast<size_t>(k)].centre).valid()) ++initial_count_;
  }
}

void TrafficSpawner::reset_sumo_edges(TrafficBackend& backend, std::mt19937_64& rng, const Pose2& ego) {
  const Scenario& sc = *scenario_;
  const RoadMap& map = *sc.map;
  const Eigen::Vector2d spawn_point(ego.x, ego.y);
  const Eigen::Vector2d spawn_dir(std::cos(ego.heading), std::sin(ego.heading));
  const Eigen::Vector2d spawn_left(-spawn_dir.y(), spawn_dir.x());
  for (size_t e = 0; e < map.edges().size(); ++e) {
    const Edge& edge = map.edges()[e];
    if (edge.internal || routes_from_edge_[e].empty()) continue;
    // candidate slots every 10 m on every lane of the edge
    std::vector<Slot> slots;
    int total = 0;
    for (int lane : edge.lanes) {
      const double len = map.lane(lane).length;
      const int n = static_cast<int>(std::floor(len / options_.slot_spacing));
      total += n;
      for (int k = 0; k < n; ++k) {
        const double front = options_.slot_spacing * (k + 0.5) + 3.0;
        if (front > len) continue;
        // no car within the clearance of the ego's spawn (MetaDrive leaves the first block empty)
        const Eigen::Vector2d rel = map.point_at(lane, front - 2.5) - spawn_point;
        const double along = rel.dot(spawn_dir);
        if (along > -options_.spawn_clearance_behind && along < options_.spawn_clearance_ahead &&
            std::abs(rel.dot(spawn_left)) < 12.0)
          continue;
        slots.push_back({lane, front});
      }
    }
    const int count = std::min<int>(static_cast<int>(slots.size()), static_cast<int>(std::floor(total * sc.spec.density)));
    std::shuffle(slots.begin(), slots.end(), rng);
    for (int k = 0; k < count; ++k) {
      const auto& routes = routes_from_edge_[e];
      const int r = routes[std::uniform_int_distribution<size_t>(0, routes.size() - 1)(rng)];
      const Slot& s = slots[static_cast<size_t>(k)];
      backend.add_vehicle(route(backend, r), draw_type(rng).id, map.lane(s.lane).index, s.centre, std::nullopt);
      ++initial_count_;
    }
  }
}

void TrafficSpawner::wake(TrafficBackend& backend, int ego_edge) {
  if (next_block_ >= blocks_.size() || ego_edge < 0) return;
  BlockCars& next = blocks_[next_block_];
  if (ego_edge != next.trigger_edge) return;
  for (const VehicleHandle h : next.handles) backend.set_frozen(h, false);
  next.awake = true;
  ++next_block_;
}

void TrafficSpawner::replace(TrafficBackend& backend, std::mt19937_64& rng, int arrived) {
  const Scenario& sc = *scenario_;
  if (arrived <= 0 || !replaces(sc.traffic_mode) || sc.spec.density < kMinDensity) return;
  if (sc.traffic_placement == TrafficPlacement::kBlocks) {
    // a random respawn lane, a random centre in its first half
    if (respawn_lanes_.empty()) return;
    for (int k = 0; k < arrived; ++k) {
      const int lane = respawn_lanes_[std::uniform_int_distribution<size_t>(0, respawn_lanes_.size() - 1)(rng)];
      const double centre = std::uniform_real_distribution<double>(0.0, 0.5 * sc.map->lane(lane).length)(rng);
      add_car(backend, rng, lane, centre);
    }
    return;
  }
  // kSumoEdges: at a network entry, never behind the ego on its own spawn road
  std::vector<int> entries;
  for (int r : entry_routes_)
    if (sc.traffic_routes[static_cast<size_t>(r)].front() != ego_start_edge_) entries.push_back(r);
  if (entries.empty()) return;
  for (int k = 0; k < arrived; ++k) {
    const int r = entries[std::uniform_int_distribution<size_t>(0, entries.size() - 1)(rng)];
    const std::string& type = draw_type(rng).id;
    const int lanes = static_cast<int>(sc.map->edge(sc.traffic_routes[static_cast<size_t>(r)].front()).lanes.size());
    backend.add_vehicle(route(backend, r), type, std::uniform_int_distribution<int>(0, lanes - 1)(rng), std::nullopt,
                        std::nullopt);
  }
}

int TrafficSpawner::frozen_count() const {
  int n = 0;
  for (const auto& b : blocks_)
    if (!b.awake) n += static_cast<int>(b.handles.size());
  return n;
}

}  // namespace lidarad::cosim
