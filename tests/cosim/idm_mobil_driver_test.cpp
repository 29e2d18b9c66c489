// Tests cosim/idm_mobil_driver.cpp: the rule-based driver completes routes (procedural nets and a
// real OSM import), follows a leader without crashing, changes lanes for its route, and rejects
// bad options; it gives way where SUMO's junction model says so.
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

// The ego turns left from the T-intersection's minor arm (s_in) while a car on the main road
// (w_in -> e_out, the right of way) reaches the junction about when the ego would. Returns the
// ego's largest front-bumper y before that car enters the junction (its front at x = -17): the
// ego's stop line is at y = -17. Sets *crashed when the episode ends in a crash.
double front_before_priority_car_arrived(const IdmMobilOptions& options, bool* crashed) {
  auto spec = load_scenario_spec(testing::scenario_path("t_intersection_net"));
  spec.density = 0.0;
  spec.route_from.clear();
  spec.route_edges = {"s_in", "w_out"};
  spec.spawn_lane = 1;
  spec.spawn_position = 95.0;
  spec.initial_speed = 8.0;
  DrivingEnv env(fixed_net_provider(spec), EnvOptions{});
  env.reset(1);
  VehicleTypeSpec car;
  car.id = "priority_car";
  car.max_speed = 13.89;
  env.traffic().add_vehicle_type(car);
  const VehicleHandle handle = env.traffic().add_vehicle(env.traffic().add_route({"w_in", "e_out"}), "priority_car", 1, 75.0, 13.89);
  IdmMobilDriver driver(options);
  driver.begin_episode(env);
  double front = -1e9;
  bool arrived = false;
  StepResult r;
  do {
    r = env.step(driver.act(env));
    for (const auto& v : env.traffic().all_vehicles())
      if (v.handle == handle && v.box.center.x() + 0.5 * v.box.length > -17.0) arrived = true;
    const Pose2& p = env.state().ego_pose;
    if (!arrived) front = std::max(front, p.y + 0.5 * env.ego().params().chassis_length * std::sin(p.heading));
  } while (!r.terminated && !r.truncated);
  *crashed = r.info.crash_vehicle;
  EXPECT_TRUE(arrived) << "the priority car never reached the junction";
  return front;
}

TEST(IdmMobilDriver, GivesWayAtAMinorLinkAsSumosJunctionModelSays) {
  bool crashed = true;
  EXPECT_LT(front_before_priority_car_arrived(IdmMobilOptions{}, &crashed), -17.0)
      << "the ego entered the junction before the car with the right of way";
  EXPECT_FALSE(crashed);
  // the same driver with no patience at closed links (its own crossing predictions only) enters
  IdmMobilOptions impatient;
  impatient.junction_patience = 0.0;
  EXPECT_GT(front_before_priority_car_arrived(impatient, &crashed), -17.0);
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
  o = IdmMobilOptions{};
  o.junction_patience = -1.0;
  EXPECT_THROW(IdmMobilDriver{o}, std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::cosim
