// Tests the log replay of cosim/driving_env.cpp on the real ScenarioNet file of ../shared/data:
// the ego starts at the SDC's pose, log vehicles follow their logged poses, ScenarioEnv's success
// and out-of-road rules apply. (Mirrors the replay part of driving_env.cpp.)
#include <cmath>

#include <gtest/gtest.h>

#include "cosim/driving_env.h"
#include "networks/importers.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

class LogReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    LIDARAD_REQUIRE_SHARED_DATA();
    networks::ImportOptions o;
    o.out_dir = testing::temp_dir("replay");
    const auto r = networks::import_scenarionet(testing::shared_data_dir() + "/scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl", o);
    spec_ = load_scenario_spec(r.at(0).scenario_file);
  }
  ScenarioSpec spec_;
};

TEST_F(LogReplay, EgoStartsAtTheLoggedSdcAndVehiclesFollowTheLog) {
  DrivingEnv env(fixed_net_provider(spec_), EnvOptions{});
  env.reset(1);
  const TrackLog& log = *env.scenario().log;
  const Track& sdc = log.sdc();
  EXPECT_NEAR(env.state().ego_pose.x, sdc.x[0], 0.05);
  EXPECT_NEAR(env.state().ego_pose.y, sdc.y[0], 0.05);
  EXPECT_NEAR(env.state().ego_speed, std::hypot(sdc.vx[0], sdc.vy[0]), 0.2);
  double worst = 0.0;
  int checked = 0;
  for (int k = 1; k <= 60; ++k) {
    auto r = env.step(Action{0.1, 0.0});
    if (r.terminated || r.truncated) break;
    // every log vehicle the env reports sits exactly at its logged pose of this frame
    for (const auto& v : env.state().vehicles) {
      double best = 1e9;
      for (const auto& t : log.tracks) {
        if (t.id == log.sdc_id || !t.valid[static_cast<size_t>(k)]) continue;
        best = std::min(best, std::hypot(v.box.center.x() - t.x[static_cast<size_t>(k)], v.box.center.y() - t.y[static_cast<size_t>(k)]));
      }
      worst = std::max(worst, best);
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 1e-6) << "a reported vehicle is not at a logged pose";
  // SUMO's own copies (what its traffic reacts to) follow the log within 0.5 m where they are on a lane
  int mirrored = 0;
  for (const auto& v : env.traffic().all_vehicles()) {
    double best = 1e9;
    const int k = env.replay_frame();
    for (const auto& t : log.tracks)
      if (t.id != log.sdc_id && t.valid[static_cast<size_t>(k)])
        best = std::min(best, std::hypot(v.box.center.x() - t.x[static_cast<size_t>(k)], v.box.center.y() - t.y[static_cast<size_t>(k)]));
    mirrored += best < 0.5;
  }
  EXPECT_GT(mirrored, 0);
}

TEST_F(LogReplay, OutOfRoadFarFromTheLoggedPath) {
  DrivingEnv env(fixed_net_provider(spec_), EnvOptions{});
  env.reset(1);
  const Pose2 p = env.state().ego_pose;
  env.teleport_ego(Pose2{p.x + 6.0 * std::cos(p.heading + M_PI / 2), p.y + 6.0 * std::sin(p.heading + M_PI / 2), p.heading}, 2.0);
  const auto r = env.step(Action{0.0, 0.0});
  EXPECT_EQ(r.info.reason, TerminationReason::kOutOfRoad);
}

TEST_F(LogReplay, SuccessNearTheEndOfTheLoggedPath) {
  DrivingEnv env(fixed_net_provider(spec_), EnvOptions{});
  env.reset(1);
  const auto& path = env.scenario().reference_path;
  const Eigen::Vector2d end = path.back(), before = path[path.size() - 2];
  const double h = std::atan2(end.y() - before.y(), end.x() - before.x());
  env.teleport_ego(Pose2{end.x() - 2.0 * std::cos(h), end.y() - 2.0 * std::sin(h), h}, 2.0);
  const auto r = env.step(Action{0.0, 0.0});
  EXPECT_EQ(r.info.reason, TerminationReason::kSuccess);
  EXPECT_GT(r.info.route_completion, 0.95);
}

}  // namespace
}  // namespace lidarad::cosim
