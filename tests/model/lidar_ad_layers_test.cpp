// Tests model/lidar_ad_layers.cpp: symlog, RMSNorm and the MLP block.
#include "model/lidar_ad_layers.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

TEST(LidarAdLayers, SymlogIsOddAndLogarithmic) {
  const auto y = lidar_ad_symlog(torch::tensor({-3.0, 0.0, 0.5, 100.0}, torch::kDouble));
  EXPECT_NEAR(y[0].item<double>(), -std::log(4.0), 1e-12);
  EXPECT_EQ(y[1].item<double>(), 0.0);
  EXPECT_NEAR(y[2].item<double>(), std::log(1.5), 1e-12);
  EXPECT_NEAR(y[3].item<double>(), std::log(101.0), 1e-12);
}

TEST(LidarAdLayers, RmsNormGivesUnitRootMeanSquare) {
  LidarAdRmsNorm norm(8);
  const auto y = norm->forward(5.0 * torch::randn({4, 8}));
  EXPECT_TRUE(torch::allclose(y.pow(2).mean(-1), torch::ones({4}), 1e-3, 1e-3));
}

TEST(LidarAdLayers, MlpShapesAndIdentity) {
  torch::manual_seed(0);
  LidarAdMlp mlp(5, 7, 2);
  EXPECT_EQ(mlp->out_dim(), 7);
  EXPECT_EQ(mlp->forward(torch::randn({3, 2, 5})).sizes(), (std::vector<int64_t>{3, 2, 7}));
  LidarAdMlp identity(5, 7, 0);
  const auto x = torch::randn({3, 5});
  EXPECT_TRUE(torch::equal(identity->forward(x), x));
  EXPECT_THROW(LidarAdMlp(0, 4, 1), std::invalid_argument);
}

TEST(LidarAdLayers, InitIsTruncatedAndScaled) {
  torch::manual_seed(1);
  auto linear = torch::nn::Linear(torch::nn::LinearOptions(400, 300));
  lidar_ad_init_linear(linear, 0.5);
  const double std = 1.1368 * std::sqrt(1.0 / 400.0) * 0.5;
  EXPECT_LE(linear->weight.abs().max().item<double>(), 2.0 * std + 1e-9);
  EXPECT_NEAR(linear->weight.std().item<double>(), std * 0.88, std * 0.05);  // std of N(0,1) cut at +-2 is 0.88
  EXPECT_EQ(linear->bias.abs().sum().item<double>(), 0.0);
}

}  // namespace
}  // namespace lidarad::model
