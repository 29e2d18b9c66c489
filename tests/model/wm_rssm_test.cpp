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
  // post_step is obs_step without the prior
  auto p = rssm->post_step(busy, input.select(1, 0), embed.select(1, 0), torch::ones({1}), false);
  EXPECT_TRUE(torch::allclose(p.deter, a.post.deter.select(1, 0)));
  EXPECT_TRUE(torch::allclose(p.logits, a.post.logits.select(1, 0)));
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

// the core written out literally as spec §1.3 describes it, from the module's parameters
torch::Tensor reference_core(Rssm& rssm, const torch::Tensor& h, const torch::Tensor& z, const torch::Tensor& a) {
  auto p = rssm->named_parameters();
  const auto& o = rssm->options();
  auto dense = [&](const std::string& name, const torch::Tensor& in) {
    auto y = torch::matmul(in, p[name + "_in.weight"].t()) + p[name + "_in.bias"];
    return torch::silu(y * torch::rsqrt(y.pow(2).mean(-1, true) + 1e-4) * p[name + "_norm.scale"]);
  };
  auto rms = [](const torch::Tensor& y, const torch::Tensor& scale) {
    return y * torch::rsqrt(y.pow(2).mean(-1, true) + 1e-4) * scale;
  };
  auto block = [](const torch::Tensor& in, const torch::Tensor& w, const torch::Tensor& b) {
    const int64_t g = w.size(0);
    std::vector<torch::Tensor> outs;
    for (int64_t i = 0; i < g; ++i) outs.push_back(torch::matmul(in.chunk(g, -1)[i], w[i]));
    return torch::cat(outs, -1) + b;
  };
  const int64_t n = h.size(0), g = o.blocks;
  const auto abound = a / torch::clamp_min(a.abs(), 1.0);
  const auto x = torch::cat({dense("h", h), dense("z", z), dense("a", abound)}, -1);
  // every block's input is its slice of h followed by the whole x
  const auto in = torch::cat({h.reshape({n, g, -1}), x.unsqueeze(1).expand({n, g, x.size(-1)})}, -1).reshape({n, -1});
  auto y = torch::silu(rms(block(in, p["dyn0.weight"], p["dyn0.bias"]), p["dyn_norm0.scale"]));
  const auto gates = block(y, p["gates.weight"], p["gates.bias"]).reshape({n, g, 3, o.deter / g});
  const auto r = torch::sigmoid(gates.select(2, 0).reshape({n, -1}));
  const auto c = torch::tanh(r * gates.select(2, 1).reshape({n, -1}));
  const auto u = torch::sigmoid(gates.select(2, 2).reshape({n, -1}) - 1.0);
  return u * c + (1.0 - u) * h;
}

TEST(WmRssm, CoreMatchesLiteralBlockGru) {
  torch::manual_seed(4);
  Rssm rssm(tiny());
  {
    torch::NoGradGuard g;  // make biases and scales non-trivial
    for (auto& p : rssm->parameters()) p.add_(0.1 * torch::randn_like(p));
  }
  const auto h = torch::randn({3, 16}), z = torch::rand({3, 12}), a = torch::randn({3, 3}) * 2;
  EXPECT_TRUE(torch::allclose(rssm->core(h, z, a), reference_core(rssm, h, z, a), 1e-5, 1e-5));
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
