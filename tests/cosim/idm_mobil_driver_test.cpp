// Tests cosim/idm_mobil_driver.cpp: the rule-based driver completes routes (procedural nets and a
// real OSM import), follows a leader without crashing, changes lanes for its route, and rejects
// bad options.
#include "cosim/idm_mobil_driver.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "networks/importers.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

EpisodeMetrics drive(DrivingEnv& env, uint64_t seed, IdmMobilDriver& driver) {
  env.reset(seed);
  driver.begin_episode(env);
  EpisodeMetricsAccumulator acc;
  acc.reset(seed);
  while (true) {
    auto r = env.step(driver.act(env));
    acc.add_step(env.state().last_action, r.reward, env.state().ego_speed);
    if (r.terminated || r.truncated) return acc.finish(r.info.reason, r.info.route_completion);
  }
}

TEST(IdmMobilDriver, CompletesTheStraightRoadWithoutTraffic) {
  auto spec = load_scenario_spec(testing::scenario_path("straight_net"));
  spec.density = 0.0;
  DrivingEnv env(fixed_net_provider(spec), EnvOptions{});
  IdmMobilDriver driver;
  const auto m = drive(env, 1, driver);
  EXPECT_EQ(m.reason, TerminationReason::kSuccess);
  EXPECT_GT(m.route_completion, 0.95);
  // cruising at the desired 50 km/h most of the way
  EXPECT_GT(m.average_speed_kmh, 35.0);
  EXPECT_LT(m.average_speed_kmh, 52.0);
}

TEST(IdmMobilDriver, TurnsAtTheTIntersectionAndLeavesTheRoundabout) {
  for (const char* name : {"t_intersection_net", "roundabout_net"}) {
    auto spec = load_scenario_spec(testing::scenario_path(name));
    spec.density = 0.0;
    DrivingEnv env(fixed_net_provider(spec), EnvOptions{});
    IdmMobilDriver driver;
    for (uint64_t seed : {1, 2, 3}) {
      const auto m = drive(env, seed, driver);
      EXPECT_EQ(m.reason, TerminationReason::kSuccess) << name << " seed " << seed << ": " << to_string(m.reason);
    }
  }
}

TEST(IdmMobilDriver, FollowsTrafficWithoutCrashingOnTheStraightRoad) {
  auto spec = load_scenario_spec(testing::scenario_path("straight_net"));
  spec.density = 0.3;
  DrivingEnv env(fixed_net_provider(spec), EnvOptions{});
  IdmMobilDriver driver;
  int crashes = 0;
  for (uint64_t seed : {11, 12, 13, 14}) crashes += drive(env, seed, driver).reason == TerminationReason::kCrashVehicle;
  EXPECT_EQ(crashes, 0);
}

TEST(IdmMobilDriver, FinishesTheRouteOfTheImportedMonacoOsmNet) {
  LIDARAD_REQUIRE_SHARED_DATA();
  // Real OSM geometry: kinked ways (smoothed into arcs by the importer), a 2-lane road whose
  // right lane does not lead on along the route (the driver must change lanes for its left
  // turn), 8 m junction corners. Without traffic, every seed tried reaches the route's end.
  networks::ImportOptions o;
  o.out_dir = testing::temp_dir("idm_monaco");
  const auto r = networks::import_osm(testing::shared_data_dir() + "/osm/monaco_place_darmes_roundabout.osm", o);
  auto spec = load_scenario_spec(r.scenario_file);
  spec.density = 0.0;
  DrivingEnv env(fixed_net_provider(spec), EnvOptions{});
  IdmMobilDriver driver;
  for (uint64_t seed : {1, 2}) {
    const auto m = drive(env, seed, driver);
    EXPECT_EQ(m.reason, TerminationReason::kSuccess) << "seed " << seed << ": " << to_string(m.reason) << " at RC "
                                                     << m.route_completion << ", route " << r.route_length_m << " m";
  }
}

TEST(IdmMobilDriver, RejectsBadOptions) {
  IdmMobilOptions o;
  o.politeness = 2.0;
  EXPECT_THROW(IdmMobilDriver{o}, std::invalid_argument);
  o = IdmMobilOptions{};
  o.time_headway = -1.0;
  EXPECT_THROW(IdmMobilDriver{o}, std::invalid_argument);
  o = IdmMobilOptions{};
  o.curvature_window = 0.0;
  EXPECT_THROW(IdmMobilDriver{o}, std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::cosim
