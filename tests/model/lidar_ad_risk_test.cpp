// Tests model/lidar_ad_risk.cpp: the risk descriptor g_t on constructed observations.
#include "model/lidar_ad_risk.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

constexpr int kLidar = 19;  // first LiDAR entry in the default layout

// a car centred in its lane, aligned with it, at 30 km/h, zero commands, straight road ahead, no hits
torch::Tensor neutral_observation() {
  auto obs = torch::zeros({259}, torch::kFloat);
  auto a = obs.accessor<float, 1>();
  a[0] = 0.3f;
  a[1] = 0.3f;
  a[2] = 0.5f;                  // heading aligned
  a[3] = (30.0f + 1.0f) / 81.0f;  // 30 km/h
  a[4] = 0.5f;
  a[5] = 0.5f;                  // steering command 0
  a[6] = 0.5f;                  // throttle command 0
  a[7] = 0.0f;
  a[8] = 0.5f;                  // centred
  // checkpoint 1: 30 m ahead, straight; checkpoint 2: 50 m ahead, straight
  const float nav[10] = {(30.0f / 50 + 1) / 2, 0.5f, 0.0f, 0.5f, 0.5f, 1.0f, 0.5f, 0.0f, 0.5f, 0.5f};
  for (int i = 0; i < 10; ++i) a[9 + i] = nav[i];
  for (int i = 0; i < 240; ++i) a[kLidar + i] = 1.0f;
  return obs;
}

RiskDescriptor make_descriptor(const RiskOptions& options = {}) {
  return RiskDescriptor(ObservationSpec::metadrive(), options);
}

TEST(LidarAdRisk, LidarHitAtFiveMetresGivesExpMinusHalf) {
  auto obs = neutral_observation();
  obs[kLidar + 10] = 5.0f / 50.0f;
  const auto out = make_descriptor().compute(obs);
  ASSERT_EQ(out.lidar_raw.size(0), 240);
  EXPECT_NEAR(out.lidar_raw[10].item<float>(), std::exp(-0.5), 1e-6);
  EXPECT_NEAR(out.lidar_raw[11].item<float>(), std::exp(-5.0), 1e-6);  // no hit = 50 m
  // after min-max normalisation the hit beam is 1 and every other beam 0, times w_l = 1/3
  EXPECT_NEAR(out.g[10].item<float>(), 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(out.g[11].item<float>(), 0.0, 1e-6);
}

TEST(LidarAdRisk, CentredAlignedCarOnStraightRoadHasZeroNavRisk) {
  const auto out = make_descriptor().compute(neutral_observation());
  ASSERT_EQ(out.nav_raw.size(0), 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.nav_raw[i].item<float>(), 0.0, 1e-6) << "entry " << i;
  // all-equal block: the skip rule leaves it as is, so g's nav block stays 0
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out.g[240 + i].item<float>(), 0.0, 1e-6);
  // no hit on any beam: equal LiDAR block is left as exp(-5), times 1/3
  EXPECT_NEAR(out.g[0].item<float>(), std::exp(-5.0) / 3.0, 1e-7);
}

TEST(LidarAdRisk, RecoversPhysicalQuantitiesAndRawTerms) {
  auto obs = neutral_observation();
  const double e_lat = 1.0, head = 0.3, radius = 30.0, speed = 65.0, steer = -0.4, acc = 0.8;
  obs[8] = static_cast<float>((e_lat * 2.0 / 4.5 + 1.0) / 2.0);
  obs[2] = static_cast<float>(-std::sin(head) / 2.0 + 0.5);
  obs[11] = static_cast<float>(radius / 70.5);
  obs[3] = static_cast<float>((speed + 1.0) / 81.0);
  obs[5] = static_cast<float>((steer + 1.0) / 2.0);
  obs[6] = static_cast<float>((acc + 1.0) / 2.0);
  const auto risk = make_descriptor();
  const auto q = risk.quantities(obs);
  EXPECT_NEAR(q.e_lat_m.item<float>(), e_lat, 1e-5);
  EXPECT_NEAR(q.cos_e_head.item<float>(), std::cos(head), 1e-5);
  EXPECT_NEAR(q.kappa_per_m.item<float>(), 1.0 / radius, 1e-6);
  EXPECT_NEAR(q.speed_kmh.item<float>(), speed, 1e-4);
  EXPECT_NEAR(q.steer.item<float>(), steer, 1e-6);
  EXPECT_NEAR(q.acc.item<float>(), acc, 1e-6);

  const auto out = risk.compute(obs);
  const double nav[3] = {e_lat / 3.5, (1.0 - std::cos(head)) / 2.0, (1.0 / radius) / (1.0 / 15.0)};
  const double ego[3] = {(speed - 50.0) / (80.0 - 50.0), 0.4, 0.8};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out.nav_raw[i].item<float>(), nav[i], 1e-5) << "nav " << i;
    EXPECT_NEAR(out.ego_raw[i].item<float>(), ego[i], 1e-5) << "ego " << i;
  }
  // per-sample min-max of each block, then the 1/3 weights
  const double nmin = std::min({nav[0], nav[1], nav[2]}), nmax = std::max({nav[0], nav[1], nav[2]});
  const double emin = std::min({ego[0], ego[1], ego[2]}), emax = std::max({ego[0], ego[1], ego[2]});
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(out.g[240 + i].item<float>(), (nav[i] - nmin) / (nmax - nmin) / 3.0, 1e-5);
    EXPECT_NEAR(out.g[243 + i].item<float>(), (ego[i] - emin) / (emax - emin) / 3.0, 1e-5);
  }
}

TEST(LidarAdRisk, SpeedBelowReferenceAndSaturation) {
  auto obs = neutral_observation();
  auto risk = make_descriptor();
  EXPECT_NEAR(risk.compute(obs).ego_raw[0].item<float>(), 0.0, 1e-6);  // 30 km/h < 50 km/h
  obs[3] = 1.0f;                                                        // 80 km/h (clipped entry)
  EXPECT_NEAR(risk.compute(obs).ego_raw[0].item<float>(), 1.0, 1e-5);
}

TEST(LidarAdRisk, MinMaxNormalisationAndSkipRule) {
  const auto block = torch::tensor({{0.2f, 0.2f, 0.2f}, {0.0f, 0.25f, 0.5f}, {0.3f, 0.3f + 1e-7f, 0.3f}});
  const auto n = risk_minmax_normalise(block, 1e-8, 1e-6);
  EXPECT_TRUE(torch::allclose(n[0], block[0]));  // range 0: left as is
  EXPECT_TRUE(torch::allclose(n[1], torch::tensor({0.0f, 0.5f, 1.0f}), 1e-5, 1e-6));
  EXPECT_TRUE(torch::allclose(n[2], block[2]));  // range below 1e-6: left as is
}

TEST(LidarAdRisk, NoNormalisationKeepsRawBlocks) {
  RiskOptions options;
  options.block_normalisation = RiskBlockNormalisation::kNone;
  auto obs = neutral_observation();
  obs[kLidar + 3] = 0.1f;
  const auto out = make_descriptor(options).compute(obs);
  EXPECT_TRUE(torch::allclose(out.g.narrow(0, 0, 240), out.lidar_raw / 3.0));
}

TEST(LidarAdRisk, CheckpointHeadingCurvature) {
  RiskOptions options;
  options.curvature_source = CurvatureSource::kCheckpointHeading;
  auto obs = neutral_observation();
  // cp1 at (20, 0) m, cp2 at (30, 10) m in the ego frame (forward, left): a 45 deg turn over 14.14 m
  obs[9] = (20.0f / 50 + 1) / 2;
  obs[10] = 0.5f;
  obs[14] = (30.0f / 50 + 1) / 2;
  obs[15] = (10.0f / 50 + 1) / 2;
  const auto q = make_descriptor(options).quantities(obs);
  EXPECT_NEAR(q.kappa_per_m.item<float>(), (M_PI / 4.0) / std::sqrt(200.0), 1e-5);
  // straight ahead: no heading change
  const auto straight = make_descriptor(options).quantities(neutral_observation());
  EXPECT_NEAR(straight.kappa_per_m.item<float>(), 0.0, 1e-6);
}

TEST(LidarAdRisk, BatchedObservationsKeepLeadingShape) {
  const auto obs = neutral_observation().expand({2, 3, 259}).contiguous();
  const auto risk = make_descriptor();
  const auto out = risk.compute(obs);
  EXPECT_EQ(out.g.sizes(), (std::vector<int64_t>{2, 3, 246}));
  EXPECT_EQ(risk.dim(), 246);
  EXPECT_FALSE(out.g.requires_grad());
}

TEST(LidarAdRisk, RejectsBadInput) {
  const auto risk = make_descriptor();
  EXPECT_THROW(risk.compute(torch::zeros({4, 100})), std::invalid_argument);
  RiskOptions bad;
  bad.w_nav = 0.5;
  EXPECT_THROW(make_descriptor(bad), std::invalid_argument);
  RiskOptions bad_speed;
  bad_speed.v_ref_kmh = 90.0;
  EXPECT_THROW(make_descriptor(bad_speed), std::invalid_argument);
  ObservationSpec no_nav;
  no_nav.groups = {{"ego", 0, 9}, {"lidar", 9, 240}};
  EXPECT_THROW(RiskDescriptor(no_nav, RiskOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model
