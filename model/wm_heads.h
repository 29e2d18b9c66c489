// Encoder, decoder and heads of the world-model agents (spec/world-model-agents.md §1.4-1.6, §2):
// the symlog MLP encoder, the vector decoder, reward / continue / actor / critic heads, the
// R2-Dreamer Barlow loss and the percentile return normaliser.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "model/wm_hooks.h"
#include "model/wm_nn.h"

namespace lidarad::model::wm {

/// MLP trunk plus a linear output layer whose init is scaled by `outscale`.
class MlpHeadImpl : public torch::nn::Module {
 public:
  MlpHeadImpl(int64_t in_dim, int64_t units, int layers, int64_t out_dim, double outscale);
  /// x [..., in] -> [..., out].
  torch::Tensor forward(const torch::Tensor& x);

 private:
  MLP trunk_{nullptr};
  torch::nn::Linear out_{nullptr};
};
TORCH_MODULE(MlpHead);

/// DreamerV3's vector encoder: symlog(obs) -> layers x [Linear(units), RMSNorm, SiLU]; E = units.
class MlpEncoder : public EncoderModule {
 public:
  MlpEncoder(int64_t obs_dim, int64_t units, int layers);
  int64_t embed_dim() const override { return embed_dim_; }
  EncoderOutput encode(const torch::Tensor& obs) override;

 private:
  MLP mlp_{nullptr};
  int64_t embed_dim_;
};

/// DreamerV3's vector decoder as a representation loss: MLP(feat) -> Linear(obs_dim) predicting
/// symlog(obs); loss "wm/rec" = mean over steps of sum over dims (pred - symlog(obs))^2.
class DecoderLoss : public RepresentationLossModule {
 public:
  DecoderLoss(int64_t feat_dim, int64_t obs_dim, int64_t units, int layers, double scale);
  std::vector<LossTerm> compute(const RepresentationLossInput& input) override;
  /// The decoder's prediction of symlog(obs), [N, obs_dim].
  torch::Tensor predict(const torch::Tensor& feat);

 private:
  MlpHead head_{nullptr};
  double scale_;
};

/// The Barlow-Twins redundancy-reduction loss of R2-Dreamer between x1 and x2, both [N, E]
/// (N >= 2): standardise every column over the batch (unbiased std, + 1e-8), C = x1^T x2 / N,
/// loss = sum_i (C_ii - 1)^2 + lambda_off * sum_{i != j} C_ij^2. A scalar tensor.
torch::Tensor barlow_loss(const torch::Tensor& x1, const torch::Tensor& x2, double lambda_off);

/// R2-Dreamer's representation loss: a bias-free Linear(F -> E) projector on the posterior
/// feature against the detached embedding, "wm/barlow".
class BarlowLoss : public RepresentationLossModule {
 public:
  BarlowLoss(int64_t feat_dim, int64_t embed_dim, double lambda_off, double scale);
  std::vector<LossTerm> compute(const RepresentationLossInput& input) override;

 private:
  torch::nn::Linear projector_{nullptr};
  double lambda_off_, scale_;
};

/// Percentile return normaliser (retnorm "perc"): lo, hi are EMAs (rate, starting at 0, no debias)
/// of the 5th and 95th percentile of the returns; scale S = max(1, hi - lo).
class ReturnNormaliser {
 public:
  explicit ReturnNormaliser(double rate = 0.01, double low_q = 0.05, double high_q = 0.95);
  /// Updates lo and hi from returns (any shape).
  void update(const torch::Tensor& returns);
  double scale() const;
  double lo() const { return lo_; }
  double hi() const { return hi_; }
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  double rate_, low_q_, high_q_;
  double lo_ = 0.0, hi_ = 0.0;
};

}  // namespace lidarad::model::wm
