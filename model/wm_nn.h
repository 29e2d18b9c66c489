// Building blocks of the world-model agents (current DreamerV3, spec/world-model-agents.md §1):
// initialisation, RMSNorm, MLPs, block-diagonal linear layers, symlog/two-hot, latent and policy
// distributions.
#pragma once

#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace lidarad::model::wm {

// ---- initialisation -------------------------------------------------------------------------

/// Fills `w` in place with DreamerV3's truncated normal: values in [-2, 2] standard deviations,
/// times 1.1368 * sqrt(1 / fan_in) * outscale (1.1368 undoes the variance lost by truncation).
void trunc_normal_(torch::Tensor w, int64_t fan_in, double outscale = 1.0);

/// Re-initialises a Linear layer: truncated-normal weight (fan_in = in_features) times
/// `outscale`, zero bias.
void init_linear_(const torch::nn::Linear& layer, double outscale = 1.0);

// ---- layers ---------------------------------------------------------------------------------

/// y = x W^T + b for `layer`, x [..., in] -> [..., out]. Float32 CPU input goes through oneDNN's
/// sgemm on LibTorch's OpenMP threads when lidarad was built with oneDNN (LIDARAD_HAVE_DNNL) and
/// set_dnnl_linear(true) (the default); otherwise torch::nn::functional::linear. Same gradients.
torch::Tensor linear(const torch::nn::Linear& layer, const torch::Tensor& x);
/// Selects oneDNN (true, the default) or LibTorch (false) for `linear`, process-wide; a no-op
/// without oneDNN. For benchmarks and tests comparing the two.
void set_dnnl_linear(bool enabled);
/// Whether `linear` uses oneDNN now.
bool dnnl_linear();

/// x [..., d] -> x / sqrt(mean(x^2, last dim) + eps) * scale [d]. Contiguous float32 CPU input
/// takes a fused kernel with its own backward (first-order gradients only); anything else takes
/// the composite formula, `rms_norm_reference`.
torch::Tensor rms_norm(const torch::Tensor& x, const torch::Tensor& scale, double eps);
/// The same RMSNorm as plain LibTorch operations (autograd of every order, any device or dtype).
torch::Tensor rms_norm_reference(const torch::Tensor& x, const torch::Tensor& scale, double eps);

/// RMSNorm over the last dimension with a learned scale (initialised to 1), no bias.
class RMSNormImpl : public torch::nn::Module {
 public:
  explicit RMSNormImpl(int64_t dim, double eps = 1e-4);
  /// x [..., dim] -> x / sqrt(mean(x^2) + eps) * scale, same shape.
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor scale;  ///< [dim]

 private:
  double eps_;
};
TORCH_MODULE(RMSNorm);

/// `layers` x [Linear(units) -> RMSNorm -> SiLU]; with layers = 0 it is the identity.
class MLPImpl : public torch::nn::Module {
 public:
  MLPImpl(int64_t in_dim, int64_t units, int layers);
  /// x [..., in_dim] -> [..., out_dim()].
  torch::Tensor forward(torch::Tensor x);
  /// units, or in_dim when layers = 0.
  int64_t out_dim() const { return out_dim_; }

 private:
  std::vector<torch::nn::Linear> linears_;
  std::vector<RMSNorm> norms_;
  int64_t out_dim_;
};
TORCH_MODULE(MLP);

/// Block-diagonal linear layer: weight [G, in/G, out/G], bias [out]. Input block g only feeds
/// output block g. Initialised with the truncated normal, fan_in = in/G.
class BlockLinearImpl : public torch::nn::Module {
 public:
  BlockLinearImpl(int64_t in_dim, int64_t out_dim, int64_t blocks);
  /// x [..., in] -> [..., out].
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor weight;  ///< [G, in/G, out/G]
  torch::Tensor bias;    ///< [out]

 private:
  int64_t in_dim_, out_dim_, blocks_;
};
TORCH_MODULE(BlockLinear);

// ---- squashing and two-hot ------------------------------------------------------------------

/// sign(x) * ln(1 + |x|), elementwise.
torch::Tensor symlog(const torch::Tensor& x);
/// sign(x) * (exp(|x|) - 1), the inverse of symlog.
torch::Tensor symexp(const torch::Tensor& x);

/// The current DreamerV3 two-hot codec: `num_bins` bins at symexp(linspace(low, high)), i.e. in
/// raw space; targets are raw values (no squashing).
class TwoHot {
 public:
  explicit TwoHot(int64_t num_bins = 255, double low = -20.0, double high = 20.0);

  /// y [...] -> weights [..., K]: the two neighbouring bins b_k <= y < b_{k+1} share the mass in
  /// proportion to closeness; outside the range (or on an exact bin) one bin gets weight 1.
  torch::Tensor encode(const torch::Tensor& y) const;
  /// logits [..., K] -> expected value [...], summed from the centre bin outwards in symmetric
  /// pairs so that uniform logits give exactly 0.
  torch::Tensor mean(const torch::Tensor& logits) const;
  /// Cross entropy -sum(encode(y) * log_softmax(logits)), [...]. `y` is treated as a constant.
  torch::Tensor loss(const torch::Tensor& logits, const torch::Tensor& y) const;

  int64_t num_bins() const { return num_bins_; }
  /// The bin positions [K] on `device`.
  torch::Tensor bins(const torch::Device& device) const;

 private:
  int64_t num_bins_;
  torch::Tensor bins_;  ///< [K], CPU float32
};

// ---- distributions --------------------------------------------------------------------------

/// Categorical latents with unimix: logits [..., S, C] -> log p with
/// p = (1 - unimix) * softmax(logits) + unimix / C.
torch::Tensor unimix_log_probs(const torch::Tensor& logits, double unimix);

/// Samples one class per categorical from log-probabilities [..., S, C] and returns the one-hot
/// sample plus the straight-through term probs - sg(probs), [..., S, C].
torch::Tensor sample_onehot_st(const torch::Tensor& log_probs);

/// The most likely class as a one-hot plus the straight-through term, [..., S, C].
torch::Tensor mode_onehot_st(const torch::Tensor& log_probs);

/// KL(p || q) of categorical latents given log-probabilities [..., S, C]: sum over S and C of
/// p (log p - log q), shape [...].
torch::Tensor categorical_kl(const torch::Tensor& log_p, const torch::Tensor& log_q);

/// Free bits applied per sample: max(free_nats, kl), elementwise on the per-sample KL [...]
/// (already summed over the latents). Below the threshold the gradient is zero.
torch::Tensor free_bits(const torch::Tensor& kl, double free_nats);

/// DreamerV3's bounded normal policy: mean = tanh(m), std = (max_std - min_std) * sigmoid(s + 2)
/// + min_std. A plain diagonal Normal: samples are unbounded.
struct BoundedNormal {
  torch::Tensor mean;  ///< [..., A]
  torch::Tensor std;   ///< [..., A]

  /// From the head's raw output [..., 2A] = [m, s].
  static BoundedNormal from_head(const torch::Tensor& out, double min_std = 0.1, double max_std = 1.0);
  /// A reparametrised sample [..., A] (callers detach it for REINFORCE).
  torch::Tensor sample() const;
  /// The mode (= mean), [..., A].
  torch::Tensor mode() const { return mean; }
  /// Log density summed over the action components, [...].
  torch::Tensor log_prob(const torch::Tensor& x) const;
  /// Entropy summed over the action components, [...].
  torch::Tensor entropy() const;
};

/// Bernoulli from a logit, used by the continue head.
struct Bernoulli {
  torch::Tensor logit;  ///< [...]

  /// P(x = 1), [...].
  torch::Tensor prob() const { return torch::sigmoid(logit); }
  /// 1 where prob > 0.5, [...].
  torch::Tensor mode() const { return (logit > 0).to(logit.dtype()); }
  /// Log-likelihood of a (possibly soft) target in [0, 1]: t log p + (1 - t) log(1 - p), [...].
  torch::Tensor log_prob(const torch::Tensor& target) const;
};

}  // namespace lidarad::model::wm
