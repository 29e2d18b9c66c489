// Tests model/wm_heads.cpp: Barlow loss on hand cases, encoder/decoder shapes, return normaliser.
#include "model/wm_heads.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model::wm {
namespace {

TEST(WmHeads, BarlowLossHandCase) {
  // N = 2: with the unbiased std every standardised column is [-1/sqrt2, 1/sqrt2] up to sign
  const auto x1 = torch::tensor({{1.0, 2.0}, {3.0, 2.5}}, torch::kFloat64);
  const auto x2 = torch::tensor({{0.0, 5.0}, {4.0, 1.0}}, torch::kFloat64);
  // z1 = [[-a, -a], [a, a]], z2 = [[-a, a], [a, -a]], a = 1/sqrt(2) (up to the 1e-8 of the std)
  // C = z1^T z2 / 2 = [[a^2, -a^2], [a^2, -a^2]] = [[0.5, -0.5], [0.5, -0.5]]
  // on = (0.5 - 1)^2 + (-0.5 - 1)^2 = 0.25 + 2.25; off = 0.25 + 0.25
  const double lambda = 5e-4;
  EXPECT_NEAR(barlow_loss(x1, x2, lambda).item<double>(), 2.5 + lambda * 0.5, 1e-6);
  // identical, decorrelated views: C = (N-1)/N * I because of the unbiased std, so C_ii = 0.75
  const auto y = torch::tensor({{1.0, 1.0}, {-1.0, 1.0}, {1.0, -1.0}, {-1.0, -1.0}}, torch::kFloat64);
  EXPECT_NEAR(barlow_loss(y, y, lambda).item<double>(), 2.0 * std::pow(1.0 - 0.75, 2), 1e-6);
  EXPECT_THROW(barlow_loss(x1, torch::zeros({2, 3}), lambda), std::invalid_argument);
}

TEST(WmHeads, BarlowLossDetachesTheEmbedding) {
  torch::manual_seed(0);
  BarlowLoss loss(6, 4, 5e-4, 0.05);
  auto feat = torch::randn({10, 6}, torch::requires_grad());
  auto embed = torch::randn({10, 4}, torch::requires_grad());
  EncoderOutput enc{embed, {}};
  const auto terms = loss.compute({feat, &enc, torch::zeros({10, 3})});
  ASSERT_EQ(terms.size(), 1u);
  EXPECT_EQ(terms[0].name, "wm/barlow");
  EXPECT_DOUBLE_EQ(terms[0].scale, 0.05);
  terms[0].value.backward();
  EXPECT_GT(feat.grad().abs().sum().item<float>(), 0.0f);
  EXPECT_FALSE(embed.grad().defined());
  // the projector has no bias
  for (const auto& p : loss.named_parameters()) EXPECT_EQ(p.key().find("bias"), std::string::npos);
}

TEST(WmHeads, EncoderAndDecoderShapes) {
  torch::manual_seed(1);
  MlpEncoder enc(7, 16, 3);
  EXPECT_EQ(enc.embed_dim(), 16);
  const auto out = enc.encode(torch::rand({5, 7}));
  EXPECT_EQ(out.embed.sizes(), torch::IntArrayRef({5, 16}));
  DecoderLoss dec(12, 7, 16, 3, 1.0);
  EXPECT_EQ(dec.predict(torch::randn({5, 12})).sizes(), torch::IntArrayRef({5, 7}));
  const auto terms = dec.compute({torch::randn({5, 12}), &out, torch::rand({5, 7})});
  ASSERT_EQ(terms.size(), 1u);
  EXPECT_EQ(terms[0].name, "wm/rec");
  EXPECT_GT(terms[0].value.item<float>(), 0.0f);
}

TEST(WmHeads, ZeroOutscaleHeadStartsAtZero) {
  MlpHead head(8, 16, 2, 255, 0.0);
  EXPECT_EQ(head(torch::randn({3, 8})).abs().max().item<float>(), 0.0f);
  EXPECT_EQ(TwoHot().mean(head(torch::randn({3, 8}))).abs().max().item<float>(), 0.0f);
}

TEST(WmHeads, ReturnNormaliserEmaOfPercentiles) {
  ReturnNormaliser rn(0.5);
  EXPECT_DOUBLE_EQ(rn.scale(), 1.0);
  const auto r = torch::arange(101, torch::kFloat32);  // 5th pct 5, 95th pct 95
  rn.update(r);
  EXPECT_NEAR(rn.lo(), 2.5, 1e-5);
  EXPECT_NEAR(rn.hi(), 47.5, 1e-5);
  EXPECT_NEAR(rn.scale(), 45.0, 1e-5);
  rn.update(r);
  EXPECT_NEAR(rn.hi(), 71.25, 1e-4);
  ReturnNormaliser small(0.01);
  small.update(torch::zeros({10}));
  EXPECT_DOUBLE_EQ(small.scale(), 1.0);  // S = max(1, hi - lo)
}

}  // namespace
}  // namespace lidarad::model::wm
