// Tests model/lidar_ad_dlir.cpp: grouped gated encoder shapes, DLIR loss vs the Barlow loss, omega.
#include "model/lidar_ad_dlir.h"

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

DlirOptions tiny_options() {
  DlirOptions o;
  o.units = 16;
  o.proj_dim = 8;
  return o;
}

// R2-Dreamer's Barlow loss exactly as spec/world-model-agents.md §2 writes it (steps 4-6)
torch::Tensor reference_barlow(const torch::Tensor& x1, const torch::Tensor& x2, double lambda_off) {
  auto norm = [](const torch::Tensor& x) { return (x - x.mean(0)) / (x.std(0) + 1e-8); };
  const auto c = norm(x1).t().matmul(norm(x2)) / static_cast<double>(x1.size(0));
  const auto on = (c.diagonal() - 1.0).pow(2).sum();
  const auto off = c.pow(2).sum() - c.diagonal().pow(2).sum();
  return on + lambda_off * off;
}

TEST(LidarAdDlir, EncoderShapesAndGatesInOpenUnitInterval) {
  torch::manual_seed(0);
  DlirEncoder enc(ObservationSpec::metadrive(), tiny_options(), RiskOptions{});
  const auto obs = torch::rand({2, 5, 259});
  const auto out = enc->forward(obs);
  const std::vector<int64_t> emb{2, 5, 16};
  EXPECT_EQ(out.e_ego.sizes(), emb);
  EXPECT_EQ(out.e_nav.sizes(), emb);
  EXPECT_EQ(out.e_lidar.sizes(), emb);
  EXPECT_EQ(out.e_risk.sizes(), emb);
  EXPECT_EQ(out.e_dlir.sizes(), emb);
  EXPECT_EQ(enc->out_dim(), 16);
  EXPECT_EQ(out.risk.sizes(), (std::vector<int64_t>{2, 5, 246}));
  EXPECT_EQ(out.gates.sizes(), (std::vector<int64_t>{2, 5, 3}));
  EXPECT_GT(out.gates.min().item<float>(), 0.0f);
  EXPECT_LT(out.gates.max().item<float>(), 1.0f);
  ASSERT_EQ(out.interactions.size(), 3u);
  EXPECT_EQ(out.interactions[0].first, "ego");
  EXPECT_EQ(out.interactions[0].second, "navigation");
  EXPECT_EQ(out.interactions[1].second, "lidar");
  EXPECT_EQ(out.interactions[2].first, "navigation");
  for (const auto& i : out.interactions) {
    EXPECT_EQ(i.feature.sizes(), emb);
    EXPECT_EQ(i.gate.sizes(), (std::vector<int64_t>{2, 5, 1}));
  }
  EXPECT_TRUE(torch::isfinite(out.e_dlir).all().item<bool>());
}

TEST(LidarAdDlir, GatesDependOnTheObservation) {
  torch::manual_seed(1);
  DlirEncoder enc(ObservationSpec::metadrive(), tiny_options(), RiskOptions{});
  const auto out = enc->forward(torch::rand({8, 259}));
  // different rows, different contexts: the gates vary across the batch
  EXPECT_GT(out.gates.std(0).min().item<float>(), 0.0f);
}

TEST(LidarAdDlir, RiskComesFromTheRawObservationWhenTheGroupsReadAStandardisedOne) {
  torch::manual_seed(2);
  DlirEncoder enc(ObservationSpec::metadrive(), tiny_options(), RiskOptions{});
  const auto raw = torch::rand({4, 259});
  const auto standardised = (raw - 0.5) * 7.0;
  const auto both = enc->forward(standardised, raw);
  EXPECT_TRUE(torch::equal(both.risk, enc->forward(raw).risk));            // risk: the env's values
  EXPECT_TRUE(torch::equal(both.e_ego, enc->forward(standardised).e_ego));  // groups: what they were given
  EXPECT_FALSE(torch::equal(both.risk, enc->forward(standardised).risk));
}

TEST(LidarAdDlir, NoFusionLayerConcatenatesEverything) {
  auto o = tiny_options();
  o.fuse_layers = 0;
  DlirEncoder enc(ObservationSpec::metadrive(), o, RiskOptions{});
  EXPECT_EQ(enc->out_dim(), 7 * 16);
  EXPECT_EQ(enc->forward(torch::rand({3, 259})).e_dlir.size(-1), 7 * 16);
}

TEST(LidarAdDlir, LossEqualsBarlowWhenEveryWeightIsOne) {
  torch::manual_seed(2);
  const auto y = torch::randn({32, 8}, torch::kDouble);
  const auto v = 0.5 * y + torch::randn({32, 8}, torch::kDouble);
  const auto terms = dlir_loss(y, v, torch::ones({8}, torch::kDouble), 5e-4);
  EXPECT_NEAR(terms.loss.item<double>(), reference_barlow(y, v, 5e-4).item<double>(), 1e-10);
  EXPECT_EQ(terms.cross_correlation.sizes(), (std::vector<int64_t>{8, 8}));
  // with a large lambda the off-diagonal part matters and the two still agree
  EXPECT_NEAR(dlir_loss(y, v, torch::ones({8}, torch::kDouble), 0.3).loss.item<double>(),
              reference_barlow(y, v, 0.3).item<double>(), 1e-10);
}

TEST(LidarAdDlir, LossWeightsDiagonalAndPairsByOmega) {
  torch::manual_seed(3);
  const auto y = torch::randn({16, 3}, torch::kDouble);
  const auto v = torch::randn({16, 3}, torch::kDouble);
  const auto omega = torch::tensor({0.5, 1.0, 1.5}, torch::kDouble);
  const auto terms = dlir_loss(y, v, omega, 0.1);
  const auto c = terms.cross_correlation;
  double expected = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double w = omega[i].item<double>();
    expected += w * std::pow(1.0 - c[i][i].item<double>(), 2);
    for (int j = 0; j < 3; ++j)
      if (j != i) expected += 0.1 * std::sqrt(w * omega[j].item<double>()) * std::pow(c[i][j].item<double>(), 2);
  }
  EXPECT_NEAR(terms.loss.item<double>(), expected, 1e-10);
  EXPECT_GT(std::abs(terms.loss.item<double>() - reference_barlow(y, v, 0.1).item<double>()), 1e-6);
}

TEST(LidarAdDlir, IdenticalViewsLeaveOnlyTheUnbiasedStdResidual) {
  // unbiased std with C = y^T v / N gives C_ii = (N - 1) / N, as in R2-Dreamer: each diagonal term is 1/N^2
  const auto y = torch::randn({64, 4}, torch::kDouble);
  const auto terms = dlir_loss(y, y, torch::ones({4}, torch::kDouble), 5e-4);
  EXPECT_NEAR(terms.on_diagonal.item<double>(), 4.0 / (64.0 * 64.0), 1e-7);  // std_eps 1e-8 shifts it slightly
  EXPECT_TRUE(torch::allclose(terms.cross_correlation.diagonal(), torch::full({4}, 63.0 / 64.0, torch::kDouble)));
}

TEST(LidarAdDlir, RiskWeightsArePositiveWithMeanOne) {
  torch::manual_seed(4);
  const auto w = normalise_risk_weights(torch::softplus(torch::randn({10, 6})));
  EXPECT_NEAR(w.mean().item<float>(), 1.0, 1e-6);
  EXPECT_GT(w.min().item<float>(), 0.0f);

  DlirLoss loss(20, 16, 16, tiny_options());
  const auto out = loss->forward(torch::randn({4, 6, 20}), torch::randn({4, 6, 16}), torch::randn({4, 6, 16}));
  EXPECT_EQ(out.omega.sizes(), (std::vector<int64_t>{8}));
  DlirLoss inherit(20, 16, 16, DlirOptions{});  // proj_dim 0: D = size of e_DLIR
  EXPECT_EQ(inherit->forward(torch::randn({5, 20}), torch::randn({5, 16}), torch::randn({5, 16})).omega.size(0), 16);
  EXPECT_NEAR(out.omega.mean().item<float>(), 1.0, 1e-5);
  EXPECT_GT(out.omega.min().item<float>(), 0.0f);
  EXPECT_TRUE(torch::isfinite(out.terms.loss).item<bool>());
}

TEST(LidarAdDlir, DetachEmbeddingStopsGradientToTheEmbedding) {
  for (bool detach : {false, true}) {
    auto o = tiny_options();
    o.detach_embedding = detach;
    DlirLoss loss(20, 16, 16, o);
    const auto feat = torch::randn({24, 20}, torch::requires_grad());
    const auto emb = torch::randn({24, 16}, torch::requires_grad());
    const auto risk = torch::randn({24, 16}, torch::requires_grad());
    loss->forward(feat, emb, risk).terms.loss.backward();
    ASSERT_TRUE(feat.grad().defined());
    EXPECT_GT(feat.grad().abs().sum().item<float>(), 0.0f);
    EXPECT_EQ(emb.grad().defined() && emb.grad().abs().sum().item<float>() > 0.0f, !detach) << "detach=" << detach;
    EXPECT_GT(risk.grad().abs().sum().item<float>(), 0.0f);  // omega is learned (detach_weights = false)
  }
}

TEST(LidarAdDlir, EncoderAndLossTrainEndToEnd) {
  torch::manual_seed(5);
  DlirEncoder enc(ObservationSpec::metadrive(), tiny_options(), RiskOptions{});
  DlirLoss loss(16, 16, 16, tiny_options());
  const auto obs = torch::rand({32, 259});
  const auto out = enc->forward(obs);
  // a stand-in posterior feature that depends on the embedding
  const auto feat = torch::tanh(out.e_dlir) + 0.1 * torch::randn({32, 16});
  loss->forward(feat, out.e_dlir, out.e_risk).terms.loss.backward();
  int with_grad = 0;
  for (const auto& p : enc->parameters()) with_grad += p.grad().defined() && p.grad().abs().sum().item<float>() > 0;
  EXPECT_EQ(with_grad, static_cast<int>(enc->parameters().size()));
}

TEST(LidarAdDlir, RejectsBadShapes) {
  EXPECT_THROW(dlir_loss(torch::randn({4, 3}), torch::randn({4, 2}), torch::ones({3}), 1e-3), std::invalid_argument);
  EXPECT_THROW(dlir_loss(torch::randn({1, 3}), torch::randn({1, 3}), torch::ones({3}), 1e-3), std::invalid_argument);
  EXPECT_THROW(dlir_loss(torch::randn({4, 3}), torch::randn({4, 3}), torch::ones({2}), 1e-3), std::invalid_argument);
  DlirEncoder enc(ObservationSpec::metadrive(), tiny_options(), RiskOptions{});
  EXPECT_THROW(enc->forward(torch::rand({2, 258})), std::invalid_argument);
  EXPECT_THROW(DlirEncoder(ObservationSpec::metadrive(), DlirOptions{}, RiskOptions{}), std::invalid_argument);
  auto bad = tiny_options();
  bad.encoder_layers = 0;
  EXPECT_THROW(DlirEncoder(ObservationSpec::metadrive(), bad, RiskOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model
