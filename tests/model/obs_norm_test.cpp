#include "model/obs_norm.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

TEST(ObservationNormaliser, StandardisesWithThePopulationMeanAndStd) {
  ObservationNormaliser n(3, 0, 0.01);
  // entry 0: 1, 2, 3, 4 (mean 2.5, std sqrt(1.25)); entry 1 constant; entry 2: 0, 0.001, 0, 0.001
  const std::vector<std::vector<float>> xs = {{1, 7, 0}, {2, 7, 0.001f}, {3, 7, 0}, {4, 7, 0.001f}};
  for (const auto& x : xs) n.observe(x);
  EXPECT_EQ(n.count(), 4);
  EXPECT_NEAR(n.mean()[0], 2.5, 1e-12);
  EXPECT_NEAR(n.divisor()[0], std::sqrt(1.25), 1e-12);
  EXPECT_DOUBLE_EQ(n.divisor()[1], 0.01);  // never varies: the floor
  EXPECT_DOUBLE_EQ(n.divisor()[2], 0.01);  // std 0.0005 < floor
  const auto y = n.apply(torch::tensor({4.0f, 7.0f, 0.001f}).reshape({1, 3}));
  EXPECT_NEAR(y[0][0].item<float>(), 1.5 / std::sqrt(1.25), 1e-5);
  EXPECT_NEAR(y[0][1].item<float>(), 0.0, 1e-5);
  EXPECT_NEAR(y[0][2].item<float>(), 0.0005 / 0.01, 1e-4);
}

TEST(ObservationNormaliser, IsTheIdentityUntilTwoObservationsAndFreezesAfterItsSteps) {
  ObservationNormaliser n(2, 3, 0.1);
  const auto x = torch::tensor({5.0f, -2.0f}).reshape({1, 2});
  EXPECT_TRUE(torch::equal(n.apply(x), x));
  n.observe({0, 0});
  EXPECT_TRUE(torch::equal(n.apply(x), x));
  n.observe({2, 0});
  n.observe({4, 0});
  EXPECT_TRUE(n.frozen());
  const auto before = n.apply(x).clone();
  n.observe({100, 100});  // ignored: frozen after 3
  EXPECT_EQ(n.count(), 3);
  EXPECT_TRUE(torch::equal(n.apply(x), before));
  EXPECT_THROW(n.observe({1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(ObservationNormaliser(2, 3, 0.0), std::invalid_argument);
  EXPECT_THROW(ObservationNormaliser(0, 3, 0.1), std::invalid_argument);
}

TEST(ObservationNormaliser, SaveAndLoadRestoreTheStatistics) {
  ObservationNormaliser a(2, 0, 0.01);
  a.observe({1, 2});
  a.observe({3, 5});
  a.observe({4, 9});
  const auto path = (std::filesystem::temp_directory_path() / "lidarad_obs_norm_test.pt").string();
  torch::serialize::OutputArchive out;
  a.save(out, "obs_norm/");
  out.save_to(path);
  torch::serialize::InputArchive in;
  in.load_from(path);
  ObservationNormaliser b(2, 0, 0.01);
  b.load(in, "obs_norm/");
  EXPECT_EQ(b.count(), 3);
  EXPECT_EQ(b.mean(), a.mean());
  EXPECT_EQ(b.divisor(), a.divisor());
  b.observe({0, 0});  // Welford continues from the restored state
  a.observe({0, 0});
  EXPECT_EQ(b.mean(), a.mean());
  torch::serialize::InputArchive in2;
  in2.load_from(path);
  ObservationNormaliser wrong(3, 0, 0.01);
  EXPECT_THROW(wrong.load(in2, "obs_norm/"), std::runtime_error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lidarad::model
