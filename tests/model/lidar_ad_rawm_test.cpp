// Tests model/lidar_ad_rawm.cpp: Proposition 1, the naive residual's drift, the residual actor and E_act.
#include "model/lidar_ad_rawm.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model {
namespace {

torch::Tensor interior_actions() { return torch::linspace(-0.995, 0.995, 41, torch::kDouble); }

TEST(LidarAdRawm, ZeroResidualKeepsTheAction) {
  const auto a = interior_actions();
  const auto next = rawm_latent_tanh_step(a, torch::zeros_like(a));
  EXPECT_LT((next - a).abs().max().item<double>(), 1e-12);
}

TEST(LidarAdRawm, TargetResidualReachesAnyInteriorAction) {
  const auto a_prev = interior_actions().unsqueeze(1).expand({41, 41});
  const auto a_star = interior_actions().unsqueeze(0).expand({41, 41});
  const auto du = rawm_derived_residual(a_star, a_prev);  // atanh(a*) - atanh(a_prev)
  const auto reached = rawm_latent_tanh_step(a_prev, du);
  EXPECT_LT((reached - a_star).abs().max().item<double>(), 1e-12);
}

TEST(LidarAdRawm, SmallResidualMovesTheActionByTheTanhJacobian) {
  const auto a = interior_actions();
  for (double step : {1e-2, 1e-3}) {
    const auto du = torch::full_like(a, step);
    const auto change = rawm_latent_tanh_step(a, du) - a;
    const auto first_order = (1.0 - a * a) * du;
    // the remainder is O(du^2): |d^2 tanh / du^2| <= 0.77, so it is below du^2 / 2
    EXPECT_LT((change - first_order).abs().max().item<double>(), 0.5 * step * step) << "du=" << step;
  }
}

TEST(LidarAdRawm, NaiveResidualDriftsToZeroUnderZeroResiduals) {
  auto naive = torch::tensor({0.8, -0.6}, torch::kDouble);
  auto latent = naive.clone();
  const auto zero = torch::zeros_like(naive);
  for (int step = 0; step < 50; ++step) {
    const auto next = rawm_naive_step(naive, zero);
    EXPECT_TRUE((next.abs() < naive.abs()).all().item<bool>()) << "step " << step;
    naive = next;
    latent = rawm_latent_tanh_step(latent, zero);
  }
  EXPECT_LT(naive.abs().max().item<double>(), 0.3);  // tanh iterated 50 times from 0.8
  EXPECT_TRUE(torch::allclose(latent, torch::tensor({0.8, -0.6}, torch::kDouble), 0.0, 1e-12));
}

TEST(LidarAdRawm, InverseActionClipsAtTheBoundary) {
  const auto u = rawm_inverse_action(torch::tensor({-1.0, 1.0, 0.0}, torch::kDouble), 1e-4);
  EXPECT_NEAR(u[0].item<double>(), -std::atanh(1.0 - 1e-4), 1e-12);
  EXPECT_NEAR(u[1].item<double>(), std::atanh(1.0 - 1e-4), 1e-12);
  EXPECT_NEAR(u[1].item<double>(), 4.9517, 1e-3);
  EXPECT_EQ(u[2].item<double>(), 0.0);
}

TEST(LidarAdRawm, AdvanceCarriesUAsTheExecutedActionWould) {
  const auto u_prev = torch::tensor({4.9, 0.2, -1.0}, torch::kDouble);
  const auto du = torch::tensor({1.0, 0.3, -0.5}, torch::kDouble);
  const auto step = rawm_advance(u_prev, du);
  EXPECT_TRUE(torch::allclose(step.a, torch::tanh(step.u)));
  // u equals atanh(clip(a)) re-derived from the executed action, also where it saturates
  EXPECT_TRUE(torch::allclose(step.u, rawm_inverse_action(torch::tanh(u_prev + du)), 0.0, 1e-9));
  EXPECT_NEAR(step.u[1].item<double>(), 0.5, 1e-12);
}

// u is clamped to the latent domain, but the clamp passes its gradient through: at the bound a
// residual pointing outward still learns (a plain clamp's zero gradient made the bound absorbing)
TEST(LidarAdRawm, AdvanceClampsUButKeepsItsGradientAtTheBound) {
  const double eps = 0.02, bound = std::atanh(1.0 - eps);
  const auto u_prev = torch::tensor({-bound, 0.0, bound}, torch::kDouble);
  auto du = torch::tensor({-0.25, 0.1, 0.25}, torch::kDouble).requires_grad_(true);
  const auto step = rawm_advance(u_prev, du, eps);
  EXPECT_NEAR(step.u[0].item<double>(), -bound, 1e-12);
  EXPECT_NEAR(step.u[1].item<double>(), 0.1, 1e-12);
  EXPECT_NEAR(step.u[2].item<double>(), bound, 1e-12);
  step.u.sum().backward();
  EXPECT_TRUE(torch::allclose(du.grad(), torch::ones_like(du)));
}

// anti-windup: the inward clamp passes the gradient inside the bound and, at or past it, only where a
// descent step (x -= lr * g) moves x back inside; the straight clamp passes it everywhere
TEST(LidarAdRawm, InwardClampPassesOnlyTheGradientThatPointsBackInside) {
  const auto x0 = torch::tensor({-2.0, -1.0, 0.3, 1.0, 2.0, 2.0, -2.0}, torch::kDouble);
  // dL/dy: at the upper bound g > 0 (descent lowers x, inward), g < 0 (outward); the lower bound mirrored
  const auto g = torch::tensor({1.0, 1.0, -1.0, -1.0, -1.0, 1.0, -1.0}, torch::kDouble);
  auto x = x0.clone().requires_grad_(true);
  const auto y = rawm_clamp(x, -1.0, 1.0, ClampGradient::kInward);
  EXPECT_TRUE(torch::equal(y, x0.clamp(-1.0, 1.0)));
  y.backward(g);
  // -2 with g = 1: descent lowers it further (out): blocked; -1 on the bound, g = 1: out, blocked;
  // 0.3 inside: passed; 1 on the bound, g = -1: out, blocked; 2, g = -1: out; 2, g = 1: in; -2, g = -1: in
  EXPECT_TRUE(torch::equal(x.grad(), torch::tensor({0.0, 0.0, -1.0, 0.0, 0.0, 1.0, -1.0}, torch::kDouble)));
  auto xs = x0.clone().requires_grad_(true);
  rawm_clamp(xs, -1.0, 1.0, ClampGradient::kStraight).backward(g);
  EXPECT_TRUE(torch::equal(xs.grad(), g));
}

// with u at the throttle's bound, a return that asks for more throttle no longer reaches du
// (the wind-up of session 15), one that asks for less still does
TEST(LidarAdRawm, AdvanceWithInwardClampStopsWindUpAtTheBound) {
  const double eps = 0.02, bound = std::atanh(1.0 - eps);
  const auto u_prev = torch::tensor({bound, bound, 0.0}, torch::kDouble);
  auto du = torch::tensor({0.25, 0.25, 0.25}, torch::kDouble).requires_grad_(true);
  const auto step = rawm_advance(u_prev, du, eps, ClampGradient::kInward);
  EXPECT_NEAR(step.u[0].item<double>(), bound, 1e-12);
  // loss -a0 (more throttle wanted) + a1 (less wanted) - a2 (inside: passed)
  (-step.a[0] + step.a[1] - step.a[2]).backward();
  const double slope_at_bound = 1.0 - std::pow(1.0 - eps, 2), slope_inside = 1.0 - std::pow(std::tanh(0.25), 2);
  EXPECT_EQ(du.grad()[0].item<double>(), 0.0);
  EXPECT_NEAR(du.grad()[1].item<double>(), slope_at_bound, 1e-9);
  EXPECT_NEAR(du.grad()[2].item<double>(), -slope_inside, 1e-9);
}

TEST(LidarAdRawm, ClampGradientNamesRoundTrip) {
  for (const auto g : {ClampGradient::kStraight, ClampGradient::kInward}) {
    EXPECT_EQ(clamp_gradient_from_string(to_string(g)), g);
  }
  EXPECT_THROW(clamp_gradient_from_string("clip"), std::invalid_argument);
}

TEST(LidarAdRawm, ResidualActorHeadIsBoundedNormal) {
  torch::manual_seed(0);
  RawmOptions o;
  o.max_residual = 2.0;
  ResidualActorOptions a;
  a.units = 16;
  a.layers = 2;
  ResidualActor actor(10, 2, o, a);
  const auto feat = torch::randn({4, 3, 10});
  const auto u_prev = torch::randn({4, 3, 2});
  const auto pi = actor->forward(feat, u_prev);
  EXPECT_EQ(pi.mean.sizes(), (std::vector<int64_t>{4, 3, 2}));
  EXPECT_LE(pi.mean.abs().max().item<float>(), 1.0f);
  EXPECT_GE(pi.std.min().item<float>(), 0.1f);
  EXPECT_LE(pi.std.max().item<float>(), 1.0f);
  EXPECT_TRUE(torch::allclose(pi.mode(), 2.0 * pi.mean));
  const auto du = pi.sample();
  EXPECT_EQ(du.sizes(), pi.mean.sizes());
  // log density and entropy of du = 2 x, x ~ N(mean, std)
  const auto x = du / 2.0;
  const auto expected_logp =
      (-0.5 * ((x - pi.mean) / pi.std).pow(2) - torch::log(pi.std) - 0.5 * std::log(2 * M_PI) - std::log(2.0)).sum(-1);
  EXPECT_TRUE(torch::allclose(pi.log_prob(du), expected_logp, 1e-5, 1e-5));
  const auto expected_entropy = (0.5 * std::log(2 * M_PI * M_E) + torch::log(2.0 * pi.std)).sum(-1);
  EXPECT_TRUE(torch::allclose(pi.entropy(), expected_entropy, 1e-5, 1e-5));
  // the actor depends on u_prev
  const auto other = actor->forward(feat, u_prev + 1.0);
  EXPECT_FALSE(torch::allclose(other.mean, pi.mean));
}

TEST(LidarAdRawm, ActorGradientFlowsThroughLogProb) {
  torch::manual_seed(1);
  ResidualActorOptions a;
  a.units = 8;
  a.layers = 1;
  ResidualActor actor(6, 2, RawmOptions{}, a);
  const auto pi = actor->forward(torch::randn({5, 6}), torch::zeros({5, 2}));
  const auto du = pi.sample().detach();
  (-(pi.log_prob(du).mean() + 1e-3 * pi.entropy().mean())).backward();
  for (const auto& p : actor->parameters()) {
    ASSERT_TRUE(p.grad().defined());
    EXPECT_TRUE(torch::isfinite(p.grad()).all().item<bool>());
  }
}

TEST(LidarAdRawm, ActionEmbeddingShapeAndGradient) {
  RawmOptions o;
  o.act_embed_units = 12;
  ActionEmbedding embed(2, o);
  const auto a = torch::rand({3, 4, 2}) * 2 - 1;
  const auto du = torch::randn({3, 4, 2}, torch::requires_grad());
  const auto d = embed->forward(a, du);
  EXPECT_EQ(d.sizes(), (std::vector<int64_t>{3, 4, 12}));
  EXPECT_EQ(embed->out_dim(), 12);
  d.sum().backward();
  EXPECT_GT(du.grad().abs().sum().item<float>(), 0.0f);
  EXPECT_THROW(embed->forward(a, torch::zeros({3, 4, 3})), std::invalid_argument);
}

TEST(LidarAdRawm, RejectsBadOptions) {
  RawmOptions o;
  o.eps = 0.0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  ResidualActorOptions a;
  a.min_std = 2.0;
  EXPECT_THROW(a.validate(), std::invalid_argument);
  EXPECT_THROW(rawm_inverse_action(torch::zeros({2}), 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model
