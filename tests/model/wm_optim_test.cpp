// Tests model/wm_optim.cpp: AGC + LaProp against a hand computation, warm-up, Adam, save/load.
#include "model/wm_optim.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::model::wm {
namespace {

TEST(WmOptim, LaPropStepsMatchHandComputation) {
  auto p = torch::tensor({1.0, -2.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  OptimizerOptions o;
  o.lr = 0.1;
  o.eps = 1e-20;
  o.agc = 0.0;
  o.warmup = 4;
  WorldModelOptimizer opt({p}, o);
  double x[2] = {1.0, -2.0}, m[2] = {0, 0}, v[2] = {0, 0};
  const double grads[3][2] = {{0.5, -1.0}, {0.1, 2.0}, {-0.3, 0.0}};
  for (int t = 1; t <= 3; ++t) {
    p.mutable_grad() = torch::tensor({grads[t - 1][0], grads[t - 1][1]}, torch::kFloat64);
    opt.step();
    const double lr = 0.1 * std::min(1.0, t / 4.0);
    for (int i = 0; i < 2; ++i) {
      const double g = grads[t - 1][i];
      v[i] = 0.999 * v[i] + 0.001 * g * g;
      const double u = g / (std::sqrt(v[i] / (1 - std::pow(0.999, t))) + 1e-20);
      m[i] = 0.9 * m[i] + 0.1 * u;
      x[i] -= lr * m[i] / (1 - std::pow(0.9, t));
    }
    EXPECT_NEAR(p[0].item<double>(), x[0], 1e-12) << "step " << t;
    EXPECT_NEAR(p[1].item<double>(), x[1], 1e-12) << "step " << t;
  }
  EXPECT_EQ(opt.step_count(), 3);
  EXPECT_NEAR(opt.current_lr(), 0.1, 1e-15);
}

TEST(WmOptim, FirstLaPropStepIsSignTimesWarmupLr) {
  auto p = torch::tensor({3.0, 3.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  OptimizerOptions o;  // defaults: lr 4e-5, warm-up 1000
  o.agc = 0.0;
  WorldModelOptimizer opt({p}, o);
  p.mutable_grad() = torch::tensor({1e-6, -50.0}, torch::kFloat64);
  opt.step();
  EXPECT_NEAR(p[0].item<double>(), 3.0 - 4e-8, 1e-9);
  EXPECT_NEAR(p[1].item<double>(), 3.0 + 4e-8, 1e-9);
}

TEST(WmOptim, LrScalesMultiplyEachTensorsStep) {
  // the first LaProp step is -lr * sign(g) (warm-up 1: full lr), so a scale shows up directly
  auto a = torch::tensor({1.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  auto b = torch::tensor({1.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  OptimizerOptions o;
  o.lr = 0.01;
  o.agc = 0.0;
  o.warmup = 1;
  WorldModelOptimizer opt({a, b}, o, {1.0, 0.1});
  a.mutable_grad() = torch::tensor({2.0}, torch::kFloat64);
  b.mutable_grad() = torch::tensor({2.0}, torch::kFloat64);
  opt.step();
  EXPECT_NEAR(a.item<double>(), 1.0 - 0.01, 1e-12);
  EXPECT_NEAR(b.item<double>(), 1.0 - 0.001, 1e-12);
  EXPECT_THROW(WorldModelOptimizer({a, b}, o, {1.0}), std::invalid_argument);       // one scale per tensor
  EXPECT_THROW(WorldModelOptimizer({a, b}, o, {1.0, 0.0}), std::invalid_argument);  // scales > 0
  o.actor_lr_scale = -1.0;
  EXPECT_THROW(WorldModelOptimizer({a}, o), std::invalid_argument);
}

TEST(WmOptim, AgcClipsRelativeToParameterNorm) {
  // |p| = 5, |g| = 10, agc 0.3: g is scaled by 1.5 / 10. With Adam-like normalisation a single
  // step is insensitive to scale, so check the moments via two tensors instead: compare with a
  // hand-scaled gradient fed to an optimiser without AGC.
  auto p1 = torch::tensor({3.0, 4.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  auto p2 = torch::tensor({3.0, 4.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  OptimizerOptions with;
  with.kind = "adam";
  with.eps = 1.0;  // large eps makes the step scale-dependent
  with.lr = 1.0;
  with.warmup = 0;
  auto without = with;
  without.agc = 0.0;
  WorldModelOptimizer a({p1}, with), b({p2}, without);
  p1.mutable_grad() = torch::tensor({6.0, 8.0}, torch::kFloat64);
  p2.mutable_grad() = torch::tensor({6.0, 8.0}, torch::kFloat64) * (1.5 / 10.0);
  a.step();
  b.step();
  EXPECT_TRUE(torch::allclose(p1, p2, 1e-12, 1e-12));
  // a small gradient is left alone
  auto p3 = torch::tensor({3.0, 4.0}, torch::dtype(torch::kFloat64).requires_grad(true));
  auto p4 = p3.detach().clone().requires_grad_(true);
  WorldModelOptimizer c({p3}, with), d({p4}, without);
  p3.mutable_grad() = torch::tensor({0.3, 0.4}, torch::kFloat64);
  p4.mutable_grad() = torch::tensor({0.3, 0.4}, torch::kFloat64);
  c.step();
  d.step();
  EXPECT_TRUE(torch::allclose(p3, p4, 1e-12, 1e-12));
}

TEST(WmOptim, SaveLoadRestoresMoments) {
  auto p = torch::tensor({1.0f, 2.0f}, torch::requires_grad());
  auto q = p.detach().clone().requires_grad_(true);
  OptimizerOptions o;
  o.warmup = 2;
  WorldModelOptimizer a({p}, o), b({q}, o);
  p.mutable_grad() = torch::tensor({0.4f, -0.2f});
  a.step();
  torch::serialize::OutputArchive out;
  a.save(out, "opt/");
  std::stringstream ss;
  out.save_to(ss);
  torch::serialize::InputArchive in;
  in.load_from(ss);
  b.load(in, "opt/");
  {
    torch::NoGradGuard g;
    q.copy_(p);
  }
  p.mutable_grad() = torch::tensor({0.1f, 0.3f});
  q.mutable_grad() = torch::tensor({0.1f, 0.3f});
  a.step();
  b.step();
  EXPECT_TRUE(torch::equal(p, q));
  EXPECT_EQ(b.step_count(), 2);
}

TEST(WmOptim, RejectsUnknownKind) {
  OptimizerOptions o;
  o.kind = "sgd";
  EXPECT_THROW(WorldModelOptimizer({}, o), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::model::wm
