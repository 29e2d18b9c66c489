// Tests model/fused_adam.cpp: the fused step is torch::optim::Adam's step, on Adam's own state.

#include "model/fused_adam.h"

#include <gtest/gtest.h>

#include <sstream>

namespace lidarad::model {
namespace {

// Parameters of two shapes in two groups, with the gradient a fixed function of the parameters
// (so that a difference in one step shows in the next steps' gradients too).
struct Problem {
  std::vector<torch::Tensor> params;
  explicit Problem(int64_t seed) {
    torch::manual_seed(seed);
    params = {torch::randn({7, 5}).requires_grad_(true), torch::randn({5}).requires_grad_(true),
              torch::randn({3}).requires_grad_(true)};
  }
  void set_gradients() {
    torch::NoGradGuard no_grad;
    for (size_t i = 0; i < params.size(); ++i) params[i].mutable_grad() = params[i].sin() * (1.0 + i) + 0.01;
  }
};

torch::optim::Adam make_adam(Problem& pr) {
  torch::optim::AdamOptions first(0.05), second(0.02);
  second.betas(std::make_tuple(0.8, 0.99)).eps(1e-6);
  return torch::optim::Adam({torch::optim::OptimizerParamGroup({pr.params[0], pr.params[1]}, std::make_unique<torch::optim::AdamOptions>(first)),
                             torch::optim::OptimizerParamGroup({pr.params[2]}, std::make_unique<torch::optim::AdamOptions>(second))});
}

// `steps` steps of both problems: Adam's own step on `ref`, `step_other` on `other`
template <typename Step>
void run_side_by_side(int steps, Problem& ref, torch::optim::Adam& adam_ref, Problem& other, Step step_other) {
  for (int step = 0; step < steps; ++step) {
    ref.set_gradients();
    other.set_gradients();
    adam_ref.step();
    step_other();
  }
}

double max_abs_diff(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i] - b[i]).abs().max().item<double>());
  return d;
}

TEST(FusedAdam, MatchesAdamStepOverManySteps) {
  Problem ref(3), fused(3);
  auto adam_ref = make_adam(ref), adam_fused = make_adam(fused);
  run_side_by_side(200, ref, adam_ref, fused, [&] { fused_adam_step(adam_fused); });
  // float32 rounding only: the parameters moved by O(1) over the run
  EXPECT_LT(max_abs_diff(ref.params, fused.params), 1e-5);
  Problem start(3);
  EXPECT_GT(max_abs_diff(ref.params, start.params), 0.5);
  // the same state, under Adam's keys: step counts and moments
  for (const auto& p : fused.params) {
    const auto key = c10::guts::to_string(p.unsafeGetTensorImpl());
    ASSERT_EQ(adam_fused.state().count(key), 1u);
    EXPECT_EQ(static_cast<torch::optim::AdamParamState&>(*adam_fused.state().at(key)).step(), 200);
  }
}

TEST(FusedAdam, StateIsAdamsAcrossMixedStepsAndACheckpoint) {
  // 50 fused steps, a save and load into a fresh optimiser, then Adam's own steps: the same run as
  // Adam's throughout (a state under other keys would restart Adam's moments and step count)
  Problem ref(8), mixed(8);
  auto adam_ref = make_adam(ref), adam_mixed = make_adam(mixed);
  run_side_by_side(50, ref, adam_ref, mixed, [&] { fused_adam_step(adam_mixed); });
  std::stringstream buffer;
  {
    torch::serialize::OutputArchive archive;
    adam_mixed.save(archive);
    archive.save_to(buffer);
  }
  auto adam_loaded = make_adam(mixed);
  {
    torch::serialize::InputArchive archive;
    archive.load_from(buffer);
    adam_loaded.load(archive);
  }
  run_side_by_side(50, ref, adam_ref, mixed, [&] { adam_loaded.step(); });
  EXPECT_LT(max_abs_diff(ref.params, mixed.params), 1e-5);
}

TEST(FusedAdam, SkipsParametersWithoutGradientAndBumpsVersions) {
  Problem pr(4);
  auto adam = make_adam(pr);
  pr.set_gradients();
  pr.params[1].mutable_grad() = torch::Tensor();
  const torch::Tensor before = pr.params[1].detach().clone();
  const auto version0 = pr.params[0]._version();
  fused_adam_step(adam);
  EXPECT_TRUE(torch::equal(pr.params[1].detach(), before));
  EXPECT_EQ(adam.state().count(c10::guts::to_string(pr.params[1].unsafeGetTensorImpl())), 0u);
  EXPECT_GT(pr.params[0]._version(), version0);  // caches keyed on the version see the change
}

TEST(FusedAdam, FallsBackToAdamForOptionsItDoesNotFuse) {
  for (const bool amsgrad : {true, false}) {
    Problem ref(5), fused(5);
    torch::optim::AdamOptions options(0.05);
    if (amsgrad)
      options.amsgrad(true);
    else
      options.weight_decay(0.1);
    torch::optim::Adam adam_ref(ref.params, options), adam_fused(fused.params, options);
    run_side_by_side(20, ref, adam_ref, fused, [&] { fused_adam_step(adam_fused); });
    EXPECT_EQ(max_abs_diff(ref.params, fused.params), 0.0) << (amsgrad ? "amsgrad" : "weight decay");
  }
}

}  // namespace
}  // namespace lidarad::model
