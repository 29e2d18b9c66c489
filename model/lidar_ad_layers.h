// Small building blocks shared by the LIDAR-AD modules (DLIR encoders, RAWM heads, E_act).
//
// They follow DreamerV3's current layer conventions (spec/world-model-agents.md §1.3-1.4):
// Linear -> RMSNorm (eps 1e-4, learned scale) -> SiLU, truncated-normal init scaled by
// 1.1368 * sqrt(1 / fan_in), zero biases. They are kept here, not borrowed from the wm_* files, so
// that the LIDAR-AD components build and test on their own.
#pragma once

#include <cstdint>

#include <torch/torch.h>

namespace lidarad::model {

/// symlog(x) = sign(x) * ln(1 + |x|), elementwise (DreamerV3 input squashing).
torch::Tensor lidar_ad_symlog(const torch::Tensor& x);

/// Fills a Linear layer with DreamerV3's initialiser: truncated normal in [-2, 2] standard
/// deviations, scaled by 1.1368 * sqrt(1 / fan_in) * `outscale`; bias (if any) zero.
void lidar_ad_init_linear(torch::nn::Linear& layer, double outscale = 1.0);

/// RMS normalisation over the last dimension with a learned per-feature scale (init 1).
class LidarAdRmsNormImpl : public torch::nn::Module {
 public:
  /// `dim`: size of the normalised (last) dimension; `eps`: added to the mean square.
  explicit LidarAdRmsNormImpl(int64_t dim, double eps = 1e-4);

  /// x [..., dim] -> x / sqrt(mean(x^2) + eps) * scale, same shape.
  torch::Tensor forward(const torch::Tensor& x);

 private:
  double eps_;
  torch::Tensor scale_;
};
TORCH_MODULE(LidarAdRmsNorm);

/// `layers` x [Linear(units), RMSNorm, SiLU]; with layers = 0 it is the identity.
class LidarAdMlpImpl : public torch::nn::Module {
 public:
  /// in_dim: input features; units: width of every layer (and the output); layers >= 0.
  LidarAdMlpImpl(int64_t in_dim, int64_t units, int layers);

  /// x [..., in_dim] -> [..., units] (or x itself when layers = 0).
  torch::Tensor forward(torch::Tensor x);

  /// Size of the last dimension of forward's output.
  int64_t out_dim() const { return out_dim_; }

 private:
  torch::nn::ModuleList linears_;
  torch::nn::ModuleList norms_;
  int64_t out_dim_;
};
TORCH_MODULE(LidarAdMlp);

}  // namespace lidarad::model
