// The single optimiser of current DreamerV3 (spec/world-model-agents.md §1.7): per-tensor adaptive
// gradient clipping followed by LaProp (or Adam), with a linear learning-rate warm-up.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace lidarad::model::wm {

/// Optimiser settings; defaults are current DreamerV3's.
struct OptimizerOptions {
  std::string kind = "laprop";  ///< "laprop" (normalise, then momentum) or "adam"
  double lr = 4e-5;             ///< peak learning rate
  double eps = 1e-20;           ///< added to sqrt(nu_hat)
  double beta1 = 0.9;           ///< momentum decay
  double beta2 = 0.999;         ///< second-moment decay
  double agc = 0.3;             ///< AGC ratio; g <- g / max(1, |g| / (agc * max(agc_pmin, |p|))); 0 disables
  double agc_pmin = 1e-3;       ///< lower bound on the parameter norm in AGC
  int64_t warmup = 1000;        ///< updates over which lr ramps linearly: lr_t = lr * min(1, t / warmup)
  /// The actor's and the critic's learning rates are lr times these. Current DreamerV3 uses one
  /// rate for everything (1, 1); the 2023 DreamerV3 paper used 3e-5 for both against 1e-4 for the
  /// world model (0.3, 0.3). A slower actor keeps its mean from drifting to the action bounds while
  /// the world model is still young (docs/world-model.md, "Learning tests").
  double actor_lr_scale = 1.0;
  double critic_lr_scale = 1.0;

  /// The field list (core/options_yaml.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("kind", o.kind);
    v("lr", o.lr);
    v("eps", o.eps);
    v("beta1", o.beta1);
    v("beta2", o.beta2);
    v("agc", o.agc);
    v("agc_pmin", o.agc_pmin);
    v("warmup", o.warmup);
    v("actor_lr_scale", o.actor_lr_scale);
    v("critic_lr_scale", o.critic_lr_scale);
  }
};

/// AGC + LaProp / Adam over a fixed list of parameter tensors. Parameters without a gradient are
/// skipped (their moments stay untouched).
class WorldModelOptimizer {
 public:
  /// `lr_scales` (one per tensor of `params`, each > 0; empty = all 1) multiply the learning rate
  /// of each tensor. Throws std::invalid_argument for bad options or scales.
  WorldModelOptimizer(std::vector<torch::Tensor> params, const OptimizerOptions& options,
                      std::vector<double> lr_scales = {});

  const OptimizerOptions& options() const { return options_; }
  /// Updates performed so far (t of the last step).
  int64_t step_count() const { return step_; }
  /// The learning rate the next step() will use.
  double current_lr() const;

  /// Clears every gradient.
  void zero_grad();
  /// Applies one update from the current gradients.
  void step();

  /// Writes / restores the moments and the step counter under `prefix`.
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  OptimizerOptions options_;
  std::vector<torch::Tensor> params_;
  std::vector<double> lr_scales_;     ///< per tensor of params_
  std::vector<torch::Tensor> m_, v_;  ///< first and second moments, same shapes as params_
  int64_t step_ = 0;
};

}  // namespace lidarad::model::wm
