#include "model/fused_adam.h"

#include <cmath>
#include <string>

#include <c10/util/string_utils.h>

// Why our own loop: LibTorch 1.13's Adam::step makes eight passes over every parameter (mul_, add_,
// mul_, addcmul_, sqrt, div, add_, addcdiv_) and allocates two temporaries; for SAC's critics
// (266k floats) that took 306 us per step here against 148 us for this loop (one pass, vectorised;
// this file is compiled with -fno-math-errno so that std::sqrt vectorises), about 4 % of a
// bfloat16 SAC gradient step (2026-12-25). LibTorch has no fused CPU Adam in this version.

namespace lidarad::model {

namespace {

// The state key torch::optim::Adam uses for a parameter (adam.cpp, serialize.h).
std::string state_key(const torch::Tensor& p) { return c10::guts::to_string(p.unsafeGetTensorImpl()); }

bool fusable(const torch::Tensor& p) {
  return p.device().is_cpu() && p.scalar_type() == torch::kFloat32 && p.is_contiguous() &&
         p.grad().scalar_type() == torch::kFloat32 && p.grad().is_contiguous() && p.grad().layout() == torch::kStrided;
}

}  // namespace

void fused_adam_step(torch::optim::Adam& optimizer) {
  torch::NoGradGuard no_grad;
  for (auto& group : optimizer.param_groups()) {
    const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
    bool ok = !options.amsgrad() && options.weight_decay() == 0.0;
    for (const auto& p : group.params())
      if (p.grad().defined() && !fusable(p)) ok = false;
    if (!ok) {
      optimizer.step();  // Adam's own code for every group
      return;
    }
  }
  for (auto& group : optimizer.param_groups()) {
    const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
    const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
    for (auto& p : group.params()) {
      if (!p.grad().defined()) continue;
      const std::string key = state_key(p);
      auto it = optimizer.state().find(key);
      if (it == optimizer.state().end()) {
        auto state = std::make_unique<torch::optim::AdamParamState>();
        state->step(0);
        state->exp_avg(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        state->exp_avg_sq(torch::zeros_like(p, torch::MemoryFormat::Preserve));
        it = optimizer.state().emplace(key, std::move(state)).first;
      }
      auto& state = static_cast<torch::optim::AdamParamState&>(*it->second);
      state.step(state.step() + 1);
      const double bias_correction1 = 1.0 - std::pow(beta1, static_cast<double>(state.step()));
      const double bias_correction2 = 1.0 - std::pow(beta2, static_cast<double>(state.step()));
      // the scalars as ATen's float kernels receive them
      const float b1 = static_cast<float>(beta1), one_minus_b1 = static_cast<float>(1.0 - beta1);
      const float b2 = static_cast<float>(beta2), one_minus_b2 = static_cast<float>(1.0 - beta2);
      const float sqrt_bc2 = static_cast<float>(std::sqrt(bias_correction2));
      const float eps = static_cast<float>(options.eps());
      const float neg_step_size = static_cast<float>(-options.lr() / bias_correction1);
      float* __restrict__ param = p.data_ptr<float>();
      const float* __restrict__ grad = p.grad().data_ptr<float>();
      float* __restrict__ m = state.exp_avg().data_ptr<float>();
      float* __restrict__ v = state.exp_avg_sq().data_ptr<float>();
      const int64_t n = p.numel();
      for (int64_t i = 0; i < n; ++i) {
        const float g = grad[i];
        const float mi = m[i] * b1 + one_minus_b1 * g;
        const float vi = v[i] * b2 + one_minus_b2 * g * g;
        m[i] = mi;
        v[i] = vi;
        param[i] = param[i] + neg_step_size * mi / (std::sqrt(vi) / sqrt_bc2 + eps);
      }
      // in-place writes through raw pointers: bump the version counter as Adam's in-place ops do,
      // so that cached copies of the parameter (MlpImpl's bfloat16 copies) see the change
      p.unsafeGetTensorImpl()->bump_version();
      state.exp_avg().unsafeGetTensorImpl()->bump_version();
      state.exp_avg_sq().unsafeGetTensorImpl()->bump_version();
    }
  }
}

}  // namespace lidarad::model
