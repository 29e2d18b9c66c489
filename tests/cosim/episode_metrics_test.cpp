// Tests cosim/episode_metrics.cpp: the per-episode metrics and their summary.
#include "cosim/episode_metrics.h"

#include <gtest/gtest.h>

namespace lidarad::cosim {
namespace {

TEST(EpisodeMetrics, AccumulatesRewardSpeedAndSmoothness) {
  EpisodeMetricsAccumulator acc;
  acc.reset(7);
  acc.add_step(Action{0.0, 0.0}, 1.0, 10.0);
  acc.add_step(Action{0.5, -0.2}, 2.0, 20.0);
  acc.add_step(Action{0.5, 0.2}, 10.0, 30.0);
  const auto m = acc.finish(TerminationReason::kSuccess, 0.97);
  EXPECT_EQ(m.seed, 7u);
  EXPECT_DOUBLE_EQ(m.reward, 13.0);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.length, 3);
  EXPECT_NEAR(m.average_speed_kmh, 72.0, 1e-9);      // mean of 10, 20, 30 m/s in km/h
  EXPECT_NEAR(m.steering_delta, (0.2 + 0.4) / 2, 1e-12);
  EXPECT_NEAR(m.acc_delta, (0.5 + 0.0) / 2, 1e-12);
  EXPECT_DOUBLE_EQ(m.route_completion, 0.97);
}

TEST(EpisodeMetrics, SummaryIsMeanAndPopulationStd) {
  EpisodeMetrics a, b;
  a.reward = 1.0;
  a.success = true;
  b.reward = 3.0;
  const auto s = summarise({a, b});
  EXPECT_EQ(s.episodes, 2);
  EXPECT_DOUBLE_EQ(s.reward.mean, 2.0);
  EXPECT_DOUBLE_EQ(s.reward.std, 1.0);
  EXPECT_DOUBLE_EQ(s.success.mean, 0.5);
  EXPECT_EQ(to_string(TerminationReason::kOutOfRoad), "out_of_road");
}

}  // namespace
}  // namespace lidarad::cosim
