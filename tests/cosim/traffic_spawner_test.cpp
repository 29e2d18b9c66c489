// Tests cosim/traffic_spawner.cpp on generated maps (real netconvert, real SUMO): MetaDrive's count
// per block, cars only on the blocks' spawn lanes (no inverse traffic by default), trigger mode's
// frozen cars, respawn entries on respawn lanes, the same traffic for the same seed.
#include "cosim/traffic_spawner.h"

#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "cosim/driving_env.h"
#include "networks/block_generator.h"
#include "networks/net_cache.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

struct Case {
  networks::GeneratedMap map;
  std::shared_ptr<const Scenario> scenario;
};

// The generated map `blocks` (seed `seed`) compiled with MetaDrive placement at `density`.
Case compile(const std::string& blocks, uint64_t seed, double density, TrafficMode mode = TrafficMode::kTrigger,
             bool inverse = false) {
  static const std::string cache = testing::temp_dir("traffic_spawner_nets");
  Case c;
  c.map = networks::generate_map(blocks, seed);
  ScenarioSpec spec = load_scenario_spec(testing::scenario_path("mixed"));
  spec.route_edges = c.map.route_edges;
  spec.density = density;
  spec.traffic_mode = mode;
  spec.need_inverse_traffic = inverse;
  c.scenario = Scenario::compile(spec, networks::build_net(c.map, cache).net_path, networks::block_traffic(c.map));
  return c;
}

DrivingEnv make_env(const Case& c) {
  auto sc = c.scenario;
  return DrivingEnv([sc](uint64_t) { return sc; }, EnvOptions{});
}

// MetaDrive's count, computed here from the net's lane lengths: floor(floor(sum L / 10) * density).
int formula(const Scenario& sc, const BlockTraffic& b, double density, bool inverse) {
  std::vector<std::string> edges = b.spawn_edges;
  if (inverse) edges.insert(edges.end(), b.inverse_edges.begin(), b.inverse_edges.end());
  double total = 0.0;
  for (const auto& id : edges)
    for (int l : sc.map->edge(sc.map->find_edge(id)).lanes) total += sc.map->lane(l).length;
  return static_cast<int>(std::floor(std::floor(total / 10.0) * density));
}

// The edges under a car's front (SUMO's position of a car; a car centred at the start of a lane
// has its centre in the junction before it). All of them at a lane boundary.
std::set<std::string> edges_under(const Scenario& sc, const TrafficVehicle& v) {
  std::vector<int> lanes;
  const Eigen::Vector2d dir(std::cos(v.box.heading), std::sin(v.box.heading));
  sc.map->lanes_at(v.box.center + (0.5 * v.box.length - 0.2) * dir, &lanes);
  std::set<std::string> out;
  for (int l : lanes) out.insert(sc.map->edge(sc.map->lane(l).edge).id);
  return out;
}

bool any_in(const std::set<std::string>& a, const std::vector<std::string>& b) {
  for (const auto& x : b)
    if (a.count(x)) return true;
  return false;
}

TEST(TrafficSpawner, CountPerMapFollowsMetaDrivesFormula) {
  // straight, curve, X, T, roundabout and both ramps, at three densities
  for (const auto& [blocks, seed] : std::vector<std::pair<std::string, uint64_t>>{{"SCX", 1}, {"TOr", 2}, {"RSC", 3}}) {
    for (double density : {0.1, 0.2, 0.3}) {
      const Case c = compile(blocks, seed, density);
      int expected = 0;
      for (size_t b = 1; b < c.map.blocks.size(); ++b) expected += formula(*c.scenario, c.map.blocks[b].traffic, density, false);
      auto env = make_env(c);
      env.reset(seed);
      EXPECT_EQ(env.spawner().metadrive_count(), expected) << blocks << " d " << density;
      EXPECT_EQ(env.spawner().initial_count(), expected) << blocks << " d " << density;
      EXPECT_EQ(env.traffic().background_count(), expected) << blocks << " d " << density;
    }
  }
}

TEST(TrafficSpawner, BlockLanesAreMetaDrives) {
  const Case c = compile("SXO", 4, 0.2);
  const auto& blocks = c.map.blocks;
  // S: its forward road only (no opposite lanes); X: only the inbound edges of its two free arms
  EXPECT_EQ(blocks[1].traffic.spawn_edges, std::vector<std::string>{blocks[1].exits[0].edge});
  EXPECT_EQ(blocks[1].traffic.inverse_edges, std::vector<std::string>{"-" + blocks[1].exits[0].edge});
  const int used = blocks[3].parent_exit;
  std::vector<std::string> free_inbound;
  for (int k = 0; k < 3; ++k)
    if (k != used) free_inbound.push_back("-" + blocks[2].exits[static_cast<size_t>(k)].edge);
  EXPECT_EQ(blocks[2].traffic.spawn_edges, free_inbound);
  EXPECT_EQ(blocks[2].traffic.respawn_edges, free_inbound);
  // each block wakes when the ego enters the road that ends at its entry socket
  EXPECT_EQ(blocks[2].traffic.trigger_edge, blocks[1].exits[0].edge);
  EXPECT_EQ(blocks[3].traffic.trigger_edge, blocks[2].exits[static_cast<size_t>(used)].edge);
  // the roundabout (last block): every exit is free
  EXPECT_EQ(blocks[3].traffic.respawn_edges.size(), 3u);
}

TEST(TrafficSpawner, CarsOnlyOnSpawnLanesAndNoInverseTrafficByDefault) {
  for (bool inverse : {false, true}) {
    const Case c = compile("SCS", 5, 0.3, TrafficMode::kTrigger, inverse);
    auto env = make_env(c);
    env.reset(5);
    int on_inverse = 0;
    const auto cars = env.traffic().all_vehicles();
    ASSERT_FALSE(cars.empty());
    for (const auto& v : cars) {
      const auto under = edges_under(*c.scenario, v);
      bool on_spawn = false;
      for (size_t b = 1; b < c.map.blocks.size(); ++b) {
        const auto& t = c.map.blocks[b].traffic;
        on_spawn = on_spawn || any_in(under, t.spawn_edges) || (inverse && any_in(under, t.inverse_edges));
        if (any_in(under, t.inverse_edges)) ++on_inverse;
      }
      EXPECT_TRUE(on_spawn) << "car " << v.handle.index << " at " << v.box.center.transpose();
    }
    if (inverse) {
      EXPECT_GT(on_inverse, 0);
    } else {
      EXPECT_EQ(on_inverse, 0);
    }
  }
}

// Cars by handle.
std::map<VehicleHandle, Eigen::Vector2d> positions(TrafficBackend& backend) {
  std::map<VehicleHandle, Eigen::Vector2d> out;
  for (const auto& v : backend.all_vehicles()) out[v.handle] = v.box.center;
  return out;
}

TEST(TrafficSpawner, TriggerModeKeepsCarsFrozenUntilTheEgoEntersTheirBlock) {
  const Case c = compile("SS", 6, 0.3);
  const RoadMap& map = *c.scenario->map;
  auto env = make_env(c);
  env.reset(6);
  const auto& blocks = env.spawner().blocks();
  ASSERT_EQ(blocks.size(), 2u);
  ASSERT_FALSE(blocks[0].handles.empty());
  ASSERT_FALSE(blocks[1].handles.empty());
  auto moved = [&](const std::map<VehicleHandle, Eigen::Vector2d>& before, const std::vector<VehicleHandle>& handles) {
    const auto now = positions(env.traffic());
    int n = 0;
    for (const VehicleHandle h : handles)
      if ((now.at(h) - before.at(h)).norm() > 0.5) ++n;
    return n;
  };
  auto step = [&](int n) {
    for (int k = 0; k < n; ++k) ASSERT_FALSE(env.step(Action{0.0, 0.0}).terminated);
  };
  auto teleport_onto = [&](const std::string& edge_id, double s) {
    const int lane = map.edge(map.find_edge(edge_id)).lanes.front();
    const Eigen::Vector2d p = map.point_at(lane, s);
    env.teleport_ego(Pose2{p.x(), p.y(), map.heading_at(lane, s)}, 0.0);
  };
  // the ego stands on its spawn road: nothing moves
  const auto at_reset = positions(env.traffic());
  step(30);
  EXPECT_EQ(moved(at_reset, blocks[0].handles), 0);
  EXPECT_EQ(moved(at_reset, blocks[1].handles), 0);
  EXPECT_EQ(env.spawner().frozen_count(), static_cast<int>(blocks[0].handles.size() + blocks[1].handles.size()));
  // on the first block's 40 m road: the first S block's cars drive off, the second's wait
  teleport_onto(c.map.blocks[1].traffic.trigger_edge, 20.0);
  step(40);
  EXPECT_GT(moved(at_reset, blocks[0].handles), 0);
  EXPECT_EQ(moved(at_reset, blocks[1].handles), 0);
  EXPECT_TRUE(blocks[0].awake);
  EXPECT_FALSE(blocks[1].awake);
  // on the first S block's road: the second block's cars drive off too
  teleport_onto(c.map.blocks[2].traffic.trigger_edge, 1.0);
  step(40);
  EXPECT_GT(moved(at_reset, blocks[1].handles), 0);
  EXPECT_EQ(env.spawner().frozen_count(), 0);
}

TEST(TrafficSpawner, RespawnEntriesOnlyOnRespawnLanes) {
  const Case c = compile("XT", 7, 0.3, TrafficMode::kRespawn);
  std::vector<std::string> respawn;
  for (size_t b = 1; b < c.map.blocks.size(); ++b)
    respawn.insert(respawn.end(), c.map.blocks[b].traffic.respawn_edges.begin(), c.map.blocks[b].traffic.respawn_edges.end());
  auto env = make_env(c);
  env.reset(7);
  std::set<VehicleHandle> seen;
  int checked = 0;
  for (const auto& v : env.traffic().all_vehicles()) {
    seen.insert(v.handle);
    EXPECT_TRUE(any_in(edges_under(*c.scenario, v), respawn)) << "initial car " << v.handle.index;
    ++checked;
  }
  int respawned = 0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_FALSE(env.step(Action{0.0, 0.0}).terminated);
    for (const auto& v : env.traffic().all_vehicles()) {
      if (!seen.insert(v.handle).second) continue;
      EXPECT_TRUE(any_in(edges_under(*c.scenario, v), respawn)) << "respawned car " << v.handle.index << " step " << k;
      ++respawned;
    }
  }
  EXPECT_GT(checked, 0);
  EXPECT_GT(respawned, 0);
}

TEST(TrafficSpawner, SameSeedSameTraffic) {
  const Case c = compile("CX", 8, 0.2);
  auto env = make_env(c);
  env.reset(8);
  const auto a = positions(env.traffic());
  env.reset(9);
  const auto other = positions(env.traffic());
  env.reset(8);
  const auto b = positions(env.traffic());
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [h, p] : a) EXPECT_NEAR((b.at(h) - p).norm(), 0.0, 1e-9) << h.index;
  bool differs = other.size() != a.size();
  for (const auto& [h, p] : a)
    if (!differs && other.count(h) && (other.at(h) - p).norm() > 1e-6) differs = true;
  EXPECT_TRUE(differs) << "seed 9 placed the same traffic as seed 8";
}

}  // namespace
}  // namespace lidarad::cosim
