// Tests model/wm_nn.cpp: symlog/symexp, two-hot, init, RMSNorm, BlockLinear, latent and policy
// distributions, free bits.
#include "model/wm_nn.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace lidarad::model::wm {
namespace {

TEST(WmNn, SymlogSymexpRoundTrip) {
  const auto x = torch::tensor({-1e6, -100.0, -1.5, -1e-3, 0.0, 1e-3, 2.0, 37.0, 1e5}, torch::kFloat64);
  EXPECT_TRUE(torch::allclose(symexp(symlog(x)), x, 1e-9, 1e-12));
  EXPECT_NEAR(symlog(torch::tensor({std::exp(1.0) - 1.0})).item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(symlog(torch::tensor({-(std::exp(2.0) - 1.0)})).item<double>(), -2.0, 1e-6);
}

TEST(WmNn, TwoHotBinsAreSymexpOfUniformGrid) {
  TwoHot th(255);
  const auto bins = th.bins(torch::kCPU);
  ASSERT_EQ(bins.size(0), 255);
  EXPECT_FLOAT_EQ(bins[127].item<float>(), 0.0f);
  EXPECT_NEAR(bins[254].item<double>(), std::expm1(20.0), std::expm1(20.0) * 1e-6);
  EXPECT_NEAR(bins[128].item<double>(), std::expm1(40.0 / 254.0), 1e-6);
}

TEST(WmNn, TwoHotEncodeDecodeRoundTrip) {
  TwoHot th(255);
  const auto y = torch::tensor({-12345.0f, -3.3f, -0.01f, 0.0f, 0.2f, 1.0f, 7.5f, 420.0f});
  const auto w = th.encode(y);
  // weights are a distribution over at most two adjacent bins
  EXPECT_TRUE(torch::allclose(w.sum(-1), torch::ones({8}), 1e-6, 1e-6));
  EXPECT_TRUE(((w > 0).sum(-1) <= 2).all().item<bool>());
  // the expectation of the encoding reproduces y, and log of it decodes through mean()
  const auto expect = (w * th.bins(torch::kCPU)).sum(-1);
  EXPECT_TRUE(torch::allclose(expect, y, 1e-4, 1e-3));
  const auto logits = torch::log(w + 1e-30);
  EXPECT_TRUE(torch::allclose(th.mean(logits), y, 1e-4, 1e-3));
}

TEST(WmNn, TwoHotOutOfRangeAndExactBin) {
  TwoHot th(5, -2.0, 2.0);  // bins symexp(-2, -1, 0, 1, 2)
  const auto w = th.encode(torch::tensor({1e9f, -1e9f, 0.0f}));
  EXPECT_FLOAT_EQ(w[0][4].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(w[1][0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(w[2][2].item<float>(), 1.0f);
  // halfway between bins 2 and 3 (0 and e-1): equal weights
  const float mid = static_cast<float>(std::expm1(1.0) / 2.0);
  const auto h = th.encode(torch::tensor({mid}));
  EXPECT_NEAR(h[0][2].item<float>(), 0.5f, 1e-6);
  EXPECT_NEAR(h[0][3].item<float>(), 0.5f, 1e-6);
}

TEST(WmNn, TwoHotMeanIsExactlyZeroForUniformLogits) {
  TwoHot th(255);
  EXPECT_EQ(th.mean(torch::zeros({3, 255})).abs().max().item<float>(), 0.0f);
  // and a logit shift towards the upper bins gives a positive value
  auto logits = torch::zeros({255});
  logits[200] = 3.0;
  EXPECT_GT(th.mean(logits).item<float>(), 0.0f);
}

TEST(WmNn, TwoHotLossEqualsCrossEntropyWithEncoding) {
  TwoHot th(255);
  torch::manual_seed(2);
  const auto logits = torch::randn({4, 3, 255});
  const auto y = torch::randn({4, 3}) * 50;
  const auto ce = -(th.encode(y) * torch::log_softmax(logits, -1)).sum(-1);
  EXPECT_TRUE(torch::allclose(th.loss(logits, y), ce, 1e-5, 1e-5));
}

TEST(WmNn, TwoHotLossIsMinimisedAtTarget) {
  TwoHot th(255);
  const auto y = torch::tensor({3.0f});
  const auto good = torch::log(th.encode(y) + 1e-8);
  const auto bad = torch::log(th.encode(torch::tensor({-3.0f})) + 1e-8);
  EXPECT_LT(th.loss(good, y).item<float>(), th.loss(bad, y).item<float>());
}

TEST(WmNn, TruncatedNormalInitStatistics) {
  torch::manual_seed(1);
  auto w = torch::empty({400, 256});
  trunc_normal_(w, 256, 1.0);
  const double std = 1.1368 / 16.0;
  EXPECT_LE(w.abs().max().item<double>(), 2.0 * std + 1e-7);
  // a normal truncated at 2 sigma has variance 0.774 sigma^2, so 1.1368 restores sigma
  EXPECT_NEAR(w.std().item<double>(), 1.0 / 16.0, 0.02 / 16.0 * 5);
  auto z = torch::empty({10, 10});
  trunc_normal_(z, 10, 0.0);
  EXPECT_EQ(z.abs().max().item<float>(), 0.0f);
}

TEST(WmNn, RmsNormNormalisesAndScales) {
  RMSNorm norm(4);
  const auto x = torch::tensor({{3.0f, -3.0f, 3.0f, -3.0f}});
  const auto y = norm(x);
  EXPECT_NEAR(y.pow(2).mean().item<float>(), 9.0f / (9.0f + 1e-4f), 1e-5);
  {
    torch::NoGradGuard g;
    norm->scale.fill_(2.0);
  }
  EXPECT_NEAR(norm(x).abs().max().item<float>(), 2.0f * 3.0f / std::sqrt(9.0f + 1e-4f), 1e-5);
}

TEST(WmNn, FusedRmsNormMatchesReferenceValuesAndGradients) {
  torch::manual_seed(3);
  // shapes: a 3-D activation, rows that do not fill the last chunk, and a width of 1
  for (const auto& shape : std::vector<std::vector<int64_t>>{{4, 7, 33}, {300, 256}, {5, 1}}) {
    SCOPED_TRACE(shape.size() == 3 ? "3-D" : std::to_string(shape[0]) + " rows");
    const int64_t d = shape.back();
    const auto x0 = 3.0 * torch::randn(shape);
    const auto s0 = torch::rand({d}) + 0.5;
    const auto g = torch::randn(shape);
    auto x1 = x0.clone().requires_grad_(true), s1 = s0.clone().requires_grad_(true);
    auto x2 = x0.clone().requires_grad_(true), s2 = s0.clone().requires_grad_(true);
    const auto y1 = rms_norm(x1, s1, 1e-4);
    const auto y2 = rms_norm_reference(x2, s2, 1e-4);
    EXPECT_TRUE(torch::allclose(y1, y2, 1e-5, 1e-6));
    (y1 * g).sum().backward();
    (y2 * g).sum().backward();
    EXPECT_TRUE(torch::allclose(x1.grad(), x2.grad(), 1e-4, 1e-5));
    EXPECT_TRUE(torch::allclose(s1.grad(), s2.grad(), 1e-4, 1e-4));
  }
  // a non-contiguous input and a double tensor give the same values as the reference
  const auto t = torch::randn({16, 8}).t();
  const auto sc = torch::rand({16});
  EXPECT_TRUE(torch::allclose(rms_norm(t, sc, 1e-4), rms_norm_reference(t, sc, 1e-4), 1e-5, 1e-6));
  const auto xd = torch::randn({6, 5}, torch::kFloat64);
  const auto sd = torch::rand({5}, torch::kFloat64);
  EXPECT_TRUE(torch::equal(rms_norm(xd, sd, 1e-4), rms_norm_reference(xd, sd, 1e-4)));
}

TEST(WmNn, FusedRmsNormGradientIsTheSameForAnyThreadCount) {
  torch::manual_seed(4);
  const auto x0 = torch::randn({1000, 64});
  const auto s0 = torch::rand({64});
  auto grads = [&](int threads) {
    const int before = torch::get_num_threads();
    torch::set_num_threads(threads);
    auto x = x0.clone().requires_grad_(true), s = s0.clone().requires_grad_(true);
    rms_norm(x, s, 1e-4).pow(2).sum().backward();
    torch::set_num_threads(before);
    return std::make_pair(x.grad(), s.grad());
  };
  const auto one = grads(1), two = grads(2);
  EXPECT_TRUE(torch::equal(one.first, two.first));
  EXPECT_TRUE(torch::equal(one.second, two.second));
}

TEST(WmNn, LinearGivesLibTorchValuesAndGradientsOnEitherPath) {
  torch::manual_seed(5);
  const bool before = dnnl_linear();
  // 3-D input with enough rows for oneDNN, a batch-1 input below its threshold, and no bias
  for (const auto& shape : std::vector<std::vector<int64_t>>{{6, 20, 48}, {1, 48}}) {
    for (const bool bias : {true, false}) {
      SCOPED_TRACE(std::to_string(shape.size()) + "-D, bias " + std::to_string(bias));
      torch::nn::Linear layer(torch::nn::LinearOptions(48, 24).bias(bias));
      const auto x0 = torch::randn(shape);
      const auto g = torch::randn(x0.sizes().vec()).narrow(-1, 0, 24).contiguous();
      auto run = [&](bool use_dnnl, bool input_grad) {
        set_dnnl_linear(use_dnnl);
        layer->zero_grad();
        auto x = x0.clone().requires_grad_(input_grad);
        const auto y = linear(layer, x);
        (y * g).sum().backward();
        return std::vector<torch::Tensor>{y.detach(), input_grad ? x.grad() : torch::Tensor(), layer->weight.grad().clone(),
                                          bias ? layer->bias.grad().clone() : torch::Tensor()};
      };
      for (const bool input_grad : {true, false}) {
        const auto a = run(true, input_grad), b = run(false, input_grad);
        EXPECT_TRUE(torch::allclose(a[0], b[0], 1e-5, 1e-5));
        EXPECT_EQ(a[1].defined(), input_grad);
        if (input_grad) {
          EXPECT_TRUE(torch::allclose(a[1], b[1], 1e-4, 1e-5));
        }
        EXPECT_TRUE(torch::allclose(a[2], b[2], 1e-4, 1e-4));
        if (bias) {
          EXPECT_TRUE(torch::allclose(a[3], b[3], 1e-4, 1e-4));
        }
      }
    }
  }
  set_dnnl_linear(before);
}

TEST(WmNn, BlockLinearIsBlockDiagonal) {
  torch::manual_seed(0);
  BlockLinear bl(8, 12, 4);
  EXPECT_EQ(bl->weight.sizes(), torch::IntArrayRef({4, 2, 3}));
  auto x = torch::zeros({1, 8});
  x[0][2] = 1.0;  // only input block 1
  const auto y = bl(x) - bl->bias;
  for (int j = 0; j < 12; ++j) {
    if (j / 3 == 1) {
      EXPECT_FLOAT_EQ(y[0][j].item<float>(), bl->weight[1][0][j % 3].item<float>());
    } else {
      EXPECT_FLOAT_EQ(y[0][j].item<float>(), 0.0f);
    }
  }
  EXPECT_EQ(bl(torch::randn({2, 5, 8})).sizes(), torch::IntArrayRef({2, 5, 12}));
  EXPECT_THROW(BlockLinear(7, 12, 4), std::invalid_argument);
}

TEST(WmNn, UnimixProbabilities) {
  const auto logits = torch::tensor({{{100.0f, 0.0f, 0.0f, 0.0f}}});  // [1, 1, 4]
  const auto p = unimix_log_probs(logits, 0.01).exp();
  EXPECT_NEAR(p[0][0][0].item<float>(), 0.99f + 0.0025f, 1e-6);
  EXPECT_NEAR(p[0][0][1].item<float>(), 0.0025f, 1e-6);
  EXPECT_NEAR(p.sum().item<float>(), 1.0f, 1e-6);
  // the floor of every class is unimix / C
  const auto q = unimix_log_probs(torch::randn({5, 3, 8}) * 50, 0.01).exp();
  EXPECT_GE(q.min().item<float>(), 0.01f / 8.0f - 1e-7f);
}

TEST(WmNn, StraightThroughSampleIsOneHotWithProbGradient) {
  torch::manual_seed(3);
  auto logits = torch::randn({6, 4, 5}, torch::requires_grad());
  const auto lp = unimix_log_probs(logits, 0.01);
  const auto s = sample_onehot_st(lp);
  EXPECT_TRUE(torch::allclose(s.sum(-1), torch::ones({6, 4})));
  EXPECT_TRUE(torch::allclose(s.detach(), s.detach().round()));
  (s * torch::randn({6, 4, 5})).sum().backward();
  EXPECT_GT(logits.grad().abs().sum().item<float>(), 0.0f);
}

TEST(WmNn, KlFreeBitsClipsPerSampleAfterSumming) {
  // two latents; sample 0 has total KL below 1 nat, sample 1 above
  auto p = torch::tensor({{{0.5f, 0.5f}, {0.5f, 0.5f}}, {{0.99f, 0.01f}, {0.99f, 0.01f}}}).log();
  auto q = torch::tensor({{{0.6f, 0.4f}, {0.6f, 0.4f}}, {{0.01f, 0.99f}, {0.01f, 0.99f}}}).log();
  const auto kl = categorical_kl(p, q);  // [2]
  const double kl0 = 2 * (0.5 * std::log(0.5 / 0.6) + 0.5 * std::log(0.5 / 0.4));
  EXPECT_NEAR(kl[0].item<double>(), kl0, 1e-5);
  EXPECT_GT(kl[1].item<double>(), 1.0);
  const auto fb = free_bits(kl, 1.0);
  EXPECT_FLOAT_EQ(fb[0].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(fb[1].item<float>(), kl[1].item<float>());
  // per-sample clipping differs from clipping the batch mean
  EXPECT_GT(fb.mean().item<float>(), std::max(1.0f, kl.mean().item<float>()));
  // no gradient flows through a clipped sample
  auto qq = q.clone().requires_grad_(true);
  free_bits(categorical_kl(p, qq), 1.0).sum().backward();
  EXPECT_EQ(qq.grad()[0].abs().sum().item<float>(), 0.0f);
  EXPECT_GT(qq.grad()[1].abs().sum().item<float>(), 0.0f);
}

TEST(WmNn, BoundedNormalRangesAndLogProb) {
  const auto out = torch::tensor({{100.0f, -100.0f, 100.0f, -100.0f}});  // [1, 2A]
  const auto d = BoundedNormal::from_head(out);
  EXPECT_NEAR(d.mean[0][0].item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(d.mean[0][1].item<float>(), -1.0f, 1e-6);
  EXPECT_NEAR(d.std[0][0].item<float>(), 1.0f, 1e-6);
  EXPECT_NEAR(d.std[0][1].item<float>(), 0.1f, 1e-6);
  const auto zero = BoundedNormal::from_head(torch::zeros({1, 2}));
  EXPECT_NEAR(zero.std.item<float>(), 0.9f / (1.0f + std::exp(-2.0f)) + 0.1f, 1e-6);
  // log density of a diagonal Normal at its mean
  const double expect = -std::log(zero.std.item<double>()) - 0.5 * std::log(2 * M_PI);
  EXPECT_NEAR(zero.log_prob(zero.mean).item<double>(), expect, 1e-5);
  EXPECT_NEAR(zero.entropy().item<double>(), std::log(zero.std.item<double>()) + 0.5 + 0.5 * std::log(2 * M_PI),
              1e-5);
}

TEST(WmNn, BernoulliLogProbMatchesDefinition) {
  const Bernoulli b{torch::tensor({0.3f})};
  const double p = 1.0 / (1.0 + std::exp(-0.3));
  EXPECT_NEAR(b.log_prob(torch::tensor({1.0f})).item<double>(), std::log(p), 1e-6);
  EXPECT_NEAR(b.log_prob(torch::tensor({0.25f})).item<double>(), 0.25 * std::log(p) + 0.75 * std::log(1 - p), 1e-6);
}

}  // namespace
}  // namespace lidarad::model::wm
