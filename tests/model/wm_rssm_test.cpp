// Tests model/wm_rssm.cpp: shapes of the block-GRU RSSM, is_first resets, input soft-bounding.
#include "model/wm_rssm.h"

#include <gtest/gtest.h>

namespace lidarad::model::wm {
namespace {

RssmOptions tiny() {
  RssmOptions o;
  o.deter = 16;
  o.hidden = 8;
  o.stoch = 4;
  o.classes = 3;
  o.blocks = 8;
  o.embed_dim = 5;
  o.transition_dim = 3;
  return o;
}

TEST(WmRssm, ObserveShapes) {
  torch::manual_seed(0);
  Rssm rssm(tiny());
  const int64_t b = 2, t = 6;
  auto res = rssm->observe(torch::randn({b, t, 5}), torch::randn({b, t, 3}), torch::zeros({b, t}),
                           rssm->initial(b, torch::kCPU));
  EXPECT_EQ(res.post.deter.sizes(), torch::IntArrayRef({b, t, 16}));
  EXPECT_EQ(res.post.stoch.sizes(), torch::IntArrayRef({b, t, 4, 3}));
  EXPECT_EQ(res.prior.logits.sizes(), torch::IntArrayRef({b, t, 4, 3}));
  EXPECT_EQ(rssm->feat(res.post).sizes(), torch::IntArrayRef({b, t, 16 + 12}));
  EXPECT_EQ(tiny().feat_dim(), 28);
  // logits are normalised log-probabilities with the unimix floor
  EXPECT_TRUE(torch::allclose(res.post.logits.exp().sum(-1), torch::ones({b, t, 4}), 1e-5, 1e-5));
  EXPECT_GE(res.prior.logits.exp().min().item<float>(), 0.01f / 3.0f - 1e-6f);
  auto next = rssm->imagine_step(res.post.flatten_time(), torch::randn({b * t, 3}));
  EXPECT_EQ(next.deter.sizes(), torch::IntArrayRef({b * t, 16}));
  EXPECT_EQ(next.stoch.sizes(), torch::IntArrayRef({b * t, 4, 3}));
}

TEST(WmRssm, IsFirstResetsStateAndInput) {
  torch::manual_seed(1);
  Rssm rssm(tiny());
  const auto embed = torch::randn({1, 1, 5});
  const auto input = torch::randn({1, 1, 3}) * 3;
  RssmState busy{torch::randn({1, 16}), torch::zeros({1, 4, 3}), torch::zeros({1, 4, 3})};
  busy.stoch.index_put_({0, torch::indexing::Slice(), 1}, 1.0);
  // with is_first, the result equals a step from the zero state with zero input
  auto a = rssm->observe(embed, input, torch::ones({1, 1}), busy, false);
  auto b = rssm->observe(embed, torch::zeros({1, 1, 3}), torch::zeros({1, 1}), rssm->initial(1, torch::kCPU), false);
  EXPECT_TRUE(torch::allclose(a.post.deter, b.post.deter));
  EXPECT_TRUE(torch::allclose(a.post.logits, b.post.logits));
  // without it the carried state matters
  auto c = rssm->observe(embed, input, torch::zeros({1, 1}), busy, false);
  EXPECT_FALSE(torch::allclose(a.post.deter, c.post.deter));
}

TEST(WmRssm, ResetOnlyAffectsMarkedRow) {
  torch::manual_seed(2);
  Rssm rssm(tiny());
  const auto embed = torch::randn({2, 3, 5});
  const auto input = torch::randn({2, 3, 3});
  auto first = torch::zeros({2, 3});
  first[1][2] = 1.0;
  auto r1 = rssm->observe(embed, input, torch::zeros({2, 3}), rssm->initial(2, torch::kCPU), false);
  auto r2 = rssm->observe(embed, input, first, rssm->initial(2, torch::kCPU), false);
  EXPECT_TRUE(torch::allclose(r1.post.deter[0], r2.post.deter[0]));
  EXPECT_TRUE(torch::allclose(r1.post.deter[1].slice(0, 0, 2), r2.post.deter[1].slice(0, 0, 2)));
  EXPECT_FALSE(torch::allclose(r1.post.deter[1][2], r2.post.deter[1][2]));
}

TEST(WmRssm, InputIsSoftBoundedWithoutGradientThroughDenominator) {
  torch::manual_seed(3);
  Rssm rssm(tiny());
  const auto s = rssm->initial(1, torch::kCPU);
  // inputs beyond 1 in magnitude are divided by |a|, so 5 and 9 give the same core output
  const auto h5 = rssm->core(s.deter, s.stoch.flatten(1), torch::tensor({{5.0f, -0.5f, 9.0f}}));
  const auto h9 = rssm->core(s.deter, s.stoch.flatten(1), torch::tensor({{9.0f, -0.5f, 2.0f}}));
  EXPECT_TRUE(torch::allclose(h5, h9, 1e-6, 1e-6));
  // the gradient w.r.t. an input above 1 is that of a / sg(|a|): 1 / |a| times the branch gradient
  auto a = torch::tensor({{4.0f, 0.2f, 0.3f}}, torch::requires_grad());
  rssm->core(s.deter, s.stoch.flatten(1), a).sum().backward();
  EXPECT_TRUE(torch::isfinite(a.grad()).all().item<bool>());
  EXPECT_NE(a.grad()[0][0].item<float>(), 0.0f);
}

TEST(WmRssm, ShiftTransitionInputs) {
  const auto x = torch::arange(6, torch::kFloat32).reshape({1, 3, 2});
  const auto s = shift_transition_inputs(x);
  EXPECT_TRUE(torch::equal(s[0][0], torch::zeros({2})));
  EXPECT_TRUE(torch::equal(s[0][2], x[0][1]));
  const auto f = shift_transition_inputs(x, torch::full({1, 2}, 7.0f));
  EXPECT_TRUE(torch::equal(f[0][0], torch::full({2}, 7.0f)));
}

TEST(WmRssm, RejectsBadSizes) {
  auto o = tiny();
  o.deter = 20;  // not divisible by 8 blocks
  EXPECT_THROW(Rssm{o}, std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model::wm
