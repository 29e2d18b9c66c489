// Tests cosim/lidar.cpp: beam layout, exact distances on hand-placed boxes, the broad phase
// against brute force, range clipping, noise and dropout statistics, option validation.
#include "cosim/lidar.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace lidarad::cosim {
namespace {

constexpr double kPi = 3.14159265358979323846;

OrientedBox box(double x, double y, double heading, double length, double width) {
  return OrientedBox{Eigen::Vector2d(x, y), heading, length, width};
}

std::vector<float> scan(const Lidar& lidar, const Pose2& pose, const std::vector<OrientedBox>& boxes,
                        std::mt19937_64* rng = nullptr) {
  std::vector<float> out(lidar.options().num_beams, -1.0f);
  lidar.scan(pose, boxes, rng, out.data());
  return out;
}

TEST(LidarTest, NothingInRangeReadsOne) {
  const Lidar lidar(LidarOptions{});
  const auto out = scan(lidar, Pose2{}, {box(80.0, 0.0, 0.0, 4.0, 2.0)});
  ASSERT_EQ(out.size(), 240u);
  for (float v : out) EXPECT_EQ(v, 1.0f);
  for (float v : scan(lidar, Pose2{}, {})) EXPECT_EQ(v, 1.0f);
}

TEST(LidarTest, BeamZeroPointsAhead) {
  const Lidar lidar(LidarOptions{});
  const auto out = scan(lidar, Pose2{}, {box(10.0, 0.0, 0.0, 2.0, 2.0)});
  EXPECT_NEAR(out[0], 9.0 / 50.0, 1e-6);
  EXPECT_EQ(out[60], 1.0f);
  EXPECT_EQ(out[120], 1.0f);
  EXPECT_EQ(out[180], 1.0f);
}

TEST(LidarTest, BeamSixtyPointsLeftAndOneHundredEightyRight) {
  const Lidar lidar(LidarOptions{});
  const auto out =
      scan(lidar, Pose2{}, {box(0.0, 20.0, 0.0, 4.0, 2.0), box(0.0, -30.0, 0.0, 4.0, 2.0)});
  EXPECT_NEAR(out[60], 19.0 / 50.0, 1e-6);   // +90 deg: the box left of the sensor
  EXPECT_NEAR(out[180], 29.0 / 50.0, 1e-6);  // -90 deg: the box right of the sensor
  EXPECT_EQ(out[0], 1.0f);
}

TEST(LidarTest, BeamsFollowTheSensorPoseAndHeading) {
  const Lidar lidar(LidarOptions{});
  const Pose2 pose{5.0, -3.0, kPi / 2};  // facing +y
  const auto out = scan(lidar, pose, {box(5.0, 9.0, 0.0, 2.0, 2.0)});
  EXPECT_NEAR(out[0], 11.0 / 50.0, 1e-6);
  // beam 30 (+45 deg from +y, i.e. world 135 deg) towards a box placed on that diagonal
  const auto diag = scan(lidar, pose, {box(5.0 - 10.0, -3.0 + 10.0, kPi / 4, 2.0, 2.0)});
  EXPECT_NEAR(diag[30], (10.0 * std::sqrt(2.0) - 1.0) / 50.0, 1e-6);
}

TEST(LidarTest, UnwrappedHeadingsGiveTheSameScan) {
  const Lidar lidar(LidarOptions{});
  const std::vector<OrientedBox> boxes = {box(10.0, 3.0, 0.4, 4.5, 1.8),
                                          box(-7.0, -12.0, 2.0, 4.5, 1.8)};
  const auto a = scan(lidar, Pose2{1.0, 2.0, 0.7}, boxes);
  const auto b = scan(lidar, Pose2{1.0, 2.0, 0.7 + 2.0 * kPi * 1000.0}, boxes);
  const auto c = scan(lidar, Pose2{1.0, 2.0, 0.7 - 2.0 * kPi * 3.0}, boxes);
  for (int i = 0; i < 240; ++i) {
    EXPECT_NEAR(a[i], b[i], 1e-5) << i;
    EXPECT_NEAR(a[i], c[i], 1e-5) << i;
  }
}

TEST(LidarTest, RotatedBoxIsHitAtItsCorner) {
  const Lidar lidar(LidarOptions{});
  const auto out = scan(lidar, Pose2{}, {box(10.0, 0.0, kPi / 4, 2.0, 2.0)});
  EXPECT_NEAR(out[0], (10.0 - std::sqrt(2.0)) / 50.0, 1e-6);
}

TEST(LidarTest, NearestOfOverlappingBoxesWins) {
  const Lidar lidar(LidarOptions{});
  const auto out =
      scan(lidar, Pose2{}, {box(20.0, 0.0, 0.0, 2.0, 2.0), box(12.0, 0.0, 0.3, 2.0, 4.0)});
  const auto near_only = scan(lidar, Pose2{}, {box(12.0, 0.0, 0.3, 2.0, 4.0)});
  EXPECT_EQ(out[0], near_only[0]);
  EXPECT_LT(out[0], 19.0f / 50.0f);
}

TEST(LidarTest, RangeClipsDistantFaces) {
  const Lidar lidar(LidarOptions{});
  // front face at 49.5 m is seen, one at 50.5 m is not
  EXPECT_NEAR(scan(lidar, Pose2{}, {box(50.5, 0.0, 0.0, 2.0, 2.0)})[0], 49.5 / 50.0, 1e-6);
  EXPECT_EQ(scan(lidar, Pose2{}, {box(51.5, 0.0, 0.0, 2.0, 2.0)})[0], 1.0f);
  LidarOptions short_range;
  short_range.range = 10.0;
  const Lidar near(short_range);
  EXPECT_NEAR(scan(near, Pose2{}, {box(8.0, 0.0, 0.0, 2.0, 2.0)})[0], 0.7, 1e-6);
  EXPECT_EQ(scan(near, Pose2{}, {box(12.0, 0.0, 0.0, 2.0, 2.0)})[0], 1.0f);
}

TEST(LidarTest, SensorInsideABoxReadsZero) {
  const Lidar lidar(LidarOptions{});
  for (float v : scan(lidar, Pose2{}, {box(0.5, 0.0, 0.1, 4.0, 2.0)})) EXPECT_EQ(v, 0.0f);
}

TEST(LidarTest, BroadPhaseMatchesBruteForceOnRandomScenes) {
  // Wide-span boxes right next to the sensor and boxes straddling the range limit included.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(-60.0, 60.0);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  std::uniform_real_distribution<double> size(0.5, 12.0);
  LidarOptions options;
  options.num_beams = 97;  // not a divisor-friendly count
  const Lidar lidar(options);
  for (int trial = 0; trial < 200; ++trial) {
    const Pose2 pose{pos(rng) * 0.1, pos(rng) * 0.1, ang(rng)};
    std::vector<OrientedBox> boxes;
    for (int k = 0; k < 20; ++k) {
      OrientedBox b = box(pos(rng), pos(rng), ang(rng), size(rng), size(rng));
      if (b.contains(Eigen::Vector2d(pose.x, pose.y))) continue;
      boxes.push_back(b);
    }
    if (trial % 10 == 0) boxes.push_back(box(pose.x + 3.0, pose.y, 0.0, 1.0, 30.0));
    const auto out = scan(lidar, pose, boxes);
    for (int i = 0; i < options.num_beams; ++i) {
      const double a = pose.heading + i * 2.0 * kPi / options.num_beams;
      const Eigen::Vector2d dir(std::cos(a), std::sin(a));
      double best = options.range;
      for (const OrientedBox& b : boxes) {
        const auto d = ray_box_distance(Eigen::Vector2d(pose.x, pose.y), dir, b, options.range);
        if (d && *d < best) best = *d;
      }
      ASSERT_NEAR(out[i], best / options.range, 1e-6) << "trial " << trial << " beam " << i;
    }
  }
}

// A square room of four walls 25-35 m away: every reading lies well inside (0, 1).
std::vector<OrientedBox> room() {
  return {box(25.0, 0.0, 0.0, 1.0, 80.0), box(-30.0, 0.0, 0.0, 1.0, 80.0),
          box(0.0, 28.0, 0.0, 80.0, 1.0), box(0.0, -35.0, 0.0, 80.0, 1.0)};
}

TEST(LidarTest, GaussianNoiseHasTheRequestedSpreadAndIsClipped) {
  const Lidar clean_lidar(LidarOptions{});
  const auto clean = scan(clean_lidar, Pose2{}, room());
  LidarOptions options;
  options.gaussian_noise = 0.05;
  const Lidar lidar(options);
  std::mt19937_64 rng(123);
  double sum = 0.0;
  double sum2 = 0.0;
  int n = 0;
  for (int rep = 0; rep < 100; ++rep) {
    const auto out = scan(lidar, Pose2{}, room(), &rng);
    for (int i = 0; i < 240; ++i) {
      ASSERT_GE(out[i], 0.0f);
      ASSERT_LE(out[i], 1.0f);
      if (clean[i] > 0.25f && clean[i] < 0.75f) {  // far from the clip bounds
        const double d = out[i] - clean[i];
        sum += d;
        sum2 += d * d;
        ++n;
      }
    }
  }
  ASSERT_GT(n, 10000);
  const double mean = sum / n;
  const double stddev = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(stddev, 0.05, 0.002);

  // readings of 1.0 (no hit) are clipped: none exceeds 1 and about half stay at exactly 1
  int at_one = 0;
  for (int rep = 0; rep < 20; ++rep) {
    for (float v : scan(lidar, Pose2{}, {}, &rng)) at_one += v == 1.0f;
  }
  EXPECT_NEAR(at_one / (20.0 * 240.0), 0.5, 0.04);
}

TEST(LidarTest, DropoutZeroesTheRequestedFraction) {
  LidarOptions options;
  options.dropout_prob = 0.3;
  const Lidar lidar(options);
  std::mt19937_64 rng(5);
  int zeros = 0;
  int total = 0;
  for (int rep = 0; rep < 100; ++rep) {
    for (float v : scan(lidar, Pose2{}, {}, &rng)) {
      EXPECT_TRUE(v == 0.0f || v == 1.0f);
      zeros += v == 0.0f;
      ++total;
    }
  }
  EXPECT_NEAR(static_cast<double>(zeros) / total, 0.3, 0.015);
}

TEST(LidarTest, SameSeedGivesTheSameNoisyScan) {
  LidarOptions options;
  options.gaussian_noise = 0.1;
  options.dropout_prob = 0.1;
  const Lidar lidar(options);
  std::mt19937_64 a(99);
  std::mt19937_64 b(99);
  EXPECT_EQ(scan(lidar, Pose2{}, room(), &a), scan(lidar, Pose2{}, room(), &b));
}

TEST(LidarTest, NoiseWithoutAGeneratorThrows) {
  LidarOptions options;
  options.dropout_prob = 0.1;
  const Lidar lidar(options);
  std::vector<float> out(240);
  EXPECT_THROW(lidar.scan(Pose2{}, {}, nullptr, out.data()), std::invalid_argument);
}

TEST(LidarTest, InvalidOptionsThrow) {
  const auto make = [](auto edit) {
    LidarOptions o;
    edit(o);
    return Lidar(o);
  };
  EXPECT_THROW(make([](LidarOptions& o) { o.num_beams = 0; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.range = 0.0; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.range = -5.0; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.gaussian_noise = -0.1; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.dropout_prob = -0.01; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.dropout_prob = 1.01; }), std::invalid_argument);
  EXPECT_THROW(make([](LidarOptions& o) { o.range = std::nan(""); }), std::invalid_argument);
  EXPECT_NO_THROW(make([](LidarOptions& o) {
    o.num_beams = 1;
    o.dropout_prob = 1.0;
  }));
}

TEST(LidarTest, SingleBeamLooksAhead) {
  LidarOptions options;
  options.num_beams = 1;
  const Lidar lidar(options);
  EXPECT_NEAR(scan(lidar, Pose2{0.0, 0.0, kPi}, {box(-6.0, 0.0, 0.0, 2.0, 2.0)})[0], 0.1, 1e-6);
}

}  // namespace
}  // namespace lidarad::cosim
