// Tests model/lidar_ad_arc.cpp: cosine InfoNCE and the K-step ARC-CL loss on a toy linear RSSM.
#include "model/lidar_ad_arc.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

// a toy "RSSM" whose state is one tensor [M, F] and whose prior step is s' = s W^T + d
struct ToyRssm {
  torch::Tensor weight;  // [F, F]

  ArcRssm<torch::Tensor> interface() const {
    ArcRssm<torch::Tensor> r;
    const auto w = weight;
    r.prior_step = [w](const torch::Tensor& s, const torch::Tensor& d) { return s.matmul(w.t()) + d; };
    r.feature = [](const torch::Tensor& s) { return s; };
    r.time_slice = [](const torch::Tensor& s, int64_t t0, int64_t len) {
      return s.slice(1, t0, t0 + len).reshape({-1, s.size(2)});
    };
    r.select_rows = [](const torch::Tensor& s, const torch::Tensor& index) { return s.index_select(0, index); };
    return r;
  }
};

// InfoNCE written out with loops over cos similarities
double reference_info_nce(const torch::Tensor& q, const torch::Tensor& k, double tau) {
  const int64_t m = q.size(0);
  double total = 0.0;
  for (int64_t b = 0; b < m; ++b) {
    std::vector<double> logits;
    double max_logit = -1e300;
    for (int64_t c = 0; c < m; ++c) {
      const double cos = (q[b] * k[c]).sum().item<double>() / (q[b].norm().item<double>() * k[c].norm().item<double>());
      logits.push_back(cos / tau);
      max_logit = std::max(max_logit, cos / tau);
    }
    double denom = 0.0;
    for (double l : logits) denom += std::exp(l - max_logit);
    total += -(logits[b] - max_logit - std::log(denom));
  }
  return total / static_cast<double>(m);
}

TEST(LidarAdArc, InfoNceMatchesItsDefinition) {
  torch::manual_seed(0);
  const auto q = torch::randn({6, 5}, torch::kDouble);
  const auto k = torch::randn({6, 5}, torch::kDouble);
  EXPECT_NEAR(info_nce_cosine(q, k, 0.1).loss.item<double>(), reference_info_nce(q, k, 0.1), 1e-9);
  EXPECT_NEAR(info_nce_cosine(q, k, 0.7).loss.item<double>(), reference_info_nce(q, k, 0.7), 1e-9);
}

TEST(LidarAdArc, InfoNceIsLowerForAlignedThanForShuffledPairs) {
  torch::manual_seed(1);
  const auto q = torch::randn({32, 16});
  const auto aligned = q + 0.1 * torch::randn({32, 16});
  const auto shuffled = aligned.index({torch::randperm(32)});
  const auto good = info_nce_cosine(q, aligned, 0.1);
  const auto bad = info_nce_cosine(q, shuffled, 0.1);
  EXPECT_LT(good.loss.item<float>(), bad.loss.item<float>());
  EXPECT_LT(good.loss.item<float>(), 0.1f);
  EXPECT_GT(bad.loss.item<float>(), std::log(32.0f) * 0.5f);
  EXPECT_FLOAT_EQ(good.accuracy.item<float>(), 1.0f);
}

TEST(LidarAdArc, IdentityPriorWithExactInputsGivesPerfectPredictionsAndTheExpectedLoss) {
  torch::manual_seed(2);
  const int64_t b = 3, t = 6, f = 4;
  ArcOptions options;
  options.horizon = 2;
  const auto posterior = torch::randn({b, t, f}, torch::kDouble);
  // d_t = s_{t+1} - s_t, so the identity prior reproduces the posterior chain exactly
  auto d = torch::zeros({b, t, f}, torch::kDouble);
  d.slice(1, 0, t - 1).copy_(posterior.slice(1, 1, t) - posterior.slice(1, 0, t - 1));
  const ToyRssm toy{torch::eye(f, torch::kDouble)};
  const auto out = arc_cl_loss(posterior, d, torch::Tensor(), toy.interface(), options);
  EXPECT_EQ(out.num_starts, b * (t - 2));
  const auto target = posterior.slice(1, 2, t).reshape({-1, f});
  EXPECT_NEAR(out.loss.item<double>(), reference_info_nce(target, target, 0.1), 1e-9);
  EXPECT_DOUBLE_EQ(out.accuracy.item<double>(), 1.0);
}

TEST(LidarAdArc, LinearPriorGivesTheHandRolledLoss) {
  torch::manual_seed(3);
  const int64_t b = 2, t = 7, f = 3, k = 3;
  ArcOptions options;
  options.horizon = static_cast<int>(k);
  options.temperature = 0.5;
  const auto posterior = torch::randn({b, t, f}, torch::kDouble);
  const auto d = torch::randn({b, t, f}, torch::kDouble);
  const ToyRssm toy{torch::randn({f, f}, torch::kDouble) * 0.5};
  const auto out = arc_cl_loss(posterior, d, torch::Tensor(), toy.interface(), options);
  // roll every start point by hand, b-major
  std::vector<torch::Tensor> pred, targ;
  for (int64_t bi = 0; bi < b; ++bi) {
    for (int64_t ti = 0; ti + k < t; ++ti) {
      auto s = posterior[bi][ti];
      for (int64_t i = 0; i < k; ++i) s = toy.weight.matmul(s) + d[bi][ti + i];
      pred.push_back(s);
      targ.push_back(posterior[bi][ti + k]);
    }
  }
  EXPECT_NEAR(out.loss.item<double>(), reference_info_nce(torch::stack(targ), torch::stack(pred), 0.5), 1e-9);
}

TEST(LidarAdArc, GradientReachesThePriorAndStartsButNotTheDetachedTarget) {
  torch::manual_seed(4);
  const int64_t b = 4, k = 3, t = k + 2, f = 5;
  for (bool detach : {true, false}) {
    ArcOptions options;
    options.horizon = static_cast<int>(k);
    options.detach_target = detach;
    const auto posterior = torch::randn({b, t, f}, torch::requires_grad());
    const auto d = torch::randn({b, t, f});
    const ToyRssm toy{(torch::eye(f) + 0.1 * torch::randn({f, f})).requires_grad_()};
    arc_cl_loss(posterior, d, torch::Tensor(), toy.interface(), options).loss.backward();
    ASSERT_TRUE(toy.weight.grad().defined());
    EXPECT_GT(toy.weight.grad().abs().sum().item<float>(), 0.0f);
    // starts are t = 0, 1; targets are t = K, K + 1 (disjoint from the starts)
    const auto g = posterior.grad();
    EXPECT_GT(g.slice(1, 0, 2).abs().sum().item<float>(), 0.0f);
    const float target_grad = g.slice(1, k, t).abs().sum().item<float>();
    if (detach) {
      EXPECT_EQ(target_grad, 0.0f);
    } else {
      EXPECT_GT(target_grad, 0.0f);
    }
  }
}

TEST(LidarAdArc, StartsWhoseChainCrossesAnEpisodeStartAreDropped) {
  auto is_first = torch::zeros({2, 4}, torch::kBool);
  is_first[0][2] = true;
  const auto valid = arc_valid_starts(is_first, 2);
  EXPECT_TRUE(torch::equal(valid, torch::tensor({false, false, true, true})));
  // is_first at a start itself is fine (the chain begins there)
  auto first_at_start = torch::zeros({1, 4}, torch::kBool);
  first_at_start[0][0] = true;
  EXPECT_TRUE(arc_valid_starts(first_at_start, 2).all().item<bool>());

  ArcOptions options;
  options.horizon = 2;
  const auto posterior = torch::randn({2, 4, 3});
  const ToyRssm toy{torch::eye(3)};
  const auto out = arc_cl_loss(posterior, torch::randn({2, 4, 3}), is_first, toy.interface(), options);
  EXPECT_EQ(out.num_starts, 2);
  EXPECT_TRUE(torch::isfinite(out.loss).item<bool>());
}

TEST(LidarAdArc, DroppingStartsBeforeOrAfterTheRolloutGivesTheSameLoss) {
  torch::manual_seed(5);
  ArcOptions options;
  options.horizon = 2;
  auto is_first = torch::zeros({3, 6});
  is_first[1][3] = 1.0f;
  const auto posterior = torch::randn({3, 6, 4}, torch::kDouble);
  const auto d = torch::randn({3, 6, 4}, torch::kDouble);
  const ToyRssm toy{torch::randn({4, 4}, torch::kDouble) * 0.5};
  const auto before = arc_cl_loss(posterior, d, is_first, toy.interface(), options);
  auto late = toy.interface();
  late.select_rows = nullptr;  // mask after the rollout instead
  const auto after = arc_cl_loss(posterior, d, is_first, late, options);
  EXPECT_EQ(before.num_starts, 3 * 4 - 2);
  EXPECT_EQ(after.num_starts, before.num_starts);
  EXPECT_NEAR(before.loss.item<double>(), after.loss.item<double>(), 1e-12);
}

TEST(LidarAdArc, MaxStartsDrawsASubset) {
  torch::manual_seed(6);
  ArcOptions options;
  options.horizon = 2;
  options.max_starts = 5;
  const auto posterior = torch::randn({3, 6, 4}, torch::kDouble);
  auto d = torch::zeros({3, 6, 4}, torch::kDouble);
  d.slice(1, 0, 5).copy_(posterior.slice(1, 1, 6) - posterior.slice(1, 0, 5));
  const ToyRssm toy{torch::eye(4, torch::kDouble)};
  const auto out = arc_cl_loss(posterior, d, torch::Tensor(), toy.interface(), options);
  EXPECT_EQ(out.num_starts, 5);
  EXPECT_DOUBLE_EQ(out.accuracy.item<double>(), 1.0);  // exact chains: each prediction matches its own target
  auto no_select = toy.interface();
  no_select.select_rows = nullptr;
  EXPECT_THROW(arc_cl_loss(posterior, d, torch::Tensor(), no_select, options), std::invalid_argument);
}

TEST(LidarAdArc, RejectsTooShortSequencesAndBadOptions) {
  ArcOptions options;  // K = 10
  const ToyRssm toy{torch::eye(3)};
  const auto seq = torch::randn({2, 10, 3});
  EXPECT_THROW(arc_cl_loss(seq, seq, torch::Tensor(), toy.interface(), options), std::invalid_argument);
  options.temperature = 0.0;
  EXPECT_THROW(options.validate(), std::invalid_argument);
  EXPECT_THROW(info_nce_cosine(torch::randn({3, 2}), torch::randn({4, 2}), 0.1), std::invalid_argument);
}

TEST(LidarAdArc, DefaultsFollowTheSpec) {
  const ArcOptions o;
  EXPECT_EQ(o.horizon, 10);
  EXPECT_DOUBLE_EQ(o.temperature, 0.1);
  EXPECT_DOUBLE_EQ(o.loss_scale, 0.1);
  EXPECT_TRUE(o.detach_target);
  EXPECT_TRUE(o.sample_prior);
  EXPECT_EQ(o.max_starts, 0);
}

}  // namespace
}  // namespace lidarad::model
