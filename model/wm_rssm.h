// The recurrent state-space model of current DreamerV3 (spec/world-model-agents.md §1.3): a
// block-diagonal GRU core with separate h / z / transition-input branches, posterior and prior
// nets over 32 categorical latents with 1 % unimix.
#pragma once

#include <cstdint>

#include <torch/torch.h>

#include "model/wm_nn.h"

namespace lidarad::model::wm {

/// Sizes of the RSSM.
struct RssmOptions {
  int64_t deter = 256;          ///< GRU state size D (divisible by blocks)
  int64_t hidden = 128;         ///< width of the branch, posterior and prior layers
  int64_t stoch = 32;           ///< number of categorical latents S
  int64_t classes = 8;          ///< classes per latent C
  int64_t blocks = 8;           ///< GRU blocks G
  int64_t embed_dim = 128;      ///< encoder output size E (posterior input)
  int64_t transition_dim = 2;   ///< size A' of the transition input (the action for DreamerV3)
  int dyn_layers = 1;           ///< BlockLinear -> RMSNorm -> SiLU layers before the gates
  int obs_layers = 1;           ///< posterior hidden layers
  int img_layers = 2;           ///< prior hidden layers
  double unimix = 0.01;         ///< uniform mixture of the latent distributions

  /// Size of feat(state) = D + S * C.
  int64_t feat_dim() const { return deter + stoch * classes; }
};

/// One RSSM state (leading dims [B]) or a sequence of states (leading dims [B, T]).
struct RssmState {
  torch::Tensor deter;   ///< h, [B, D] or [B, T, D]
  torch::Tensor stoch;   ///< z, one-hot samples with straight-through gradient, [B, S, C] / [B, T, S, C]
  torch::Tensor logits;  ///< log-probabilities (after unimix) of z, same shape as stoch

  /// The same state with every tensor detached.
  RssmState detach() const { return {deter.detach(), stoch.detach(), logits.detach()}; }
  /// A sequence [B, T, ...] flattened to a batch of states [B * T, ...].
  RssmState flatten_time() const;
  /// Rows `index` ([K] long) of a state batch [B, ...].
  RssmState select(const torch::Tensor& index) const;
};

/// What observe() returns: both sequences [B, T, ...].
struct RssmObserveResult {
  RssmState post;   ///< posterior states (z drawn from q(z | h, e))
  RssmState prior;  ///< the prior at the same steps (logits of p(z | h); stoch sampled from it)
};

/// Block-GRU RSSM.
///
/// Convention for the transition input: `input[:, t]` is the vector that leads INTO step t, i.e.
/// it was produced from the action taken at step t-1 (see shift_transition_inputs()). On
/// is_first[:, t] the previous state and input are zeroed before the step.
class RssmImpl : public torch::nn::Module {
 public:
  explicit RssmImpl(const RssmOptions& options);

  const RssmOptions& options() const { return options_; }

  /// The all-zeros state, [B, ...], on `device`.
  RssmState initial(int64_t batch, const torch::Device& device) const;

  /// Rolls the posterior through a sequence. embed [B, T, E], input [B, T, A'], is_first [B, T]
  /// (bool or 0/1 float), start: state [B, ...]. Samples z (explore); with sample = false uses the
  /// mode.
  RssmObserveResult observe(const torch::Tensor& embed, const torch::Tensor& input, const torch::Tensor& is_first,
                            const RssmState& start, bool sample = true);

  /// One posterior step: returns {post, prior} for the new step, each [B, ...].
  RssmObserveResult obs_step(const RssmState& prev, const torch::Tensor& input, const torch::Tensor& embed,
                             const torch::Tensor& is_first, bool sample = true);

  /// One posterior step without the prior (what acting needs), [B, ...].
  RssmState post_step(const RssmState& prev, const torch::Tensor& input, const torch::Tensor& embed,
                      const torch::Tensor& is_first, bool sample = true);

  /// One prior step from `state` with transition input [B, A']: the next state, z drawn from the
  /// prior (mode when sample = false).
  RssmState imagine_step(const RssmState& state, const torch::Tensor& input, bool sample = true);

  /// The GRU core: h' from h [B, D], flat z [B, S*C] and input [B, A'].
  torch::Tensor core(const torch::Tensor& deter, const torch::Tensor& stoch_flat, const torch::Tensor& input);
  /// Prior log-probabilities (after unimix) from h, [B, S, C].
  torch::Tensor prior_logits(const torch::Tensor& deter);
  /// Posterior log-probabilities (after unimix) from h and embed, [B, S, C].
  torch::Tensor post_logits(const torch::Tensor& deter, const torch::Tensor& embed);

  /// concat(deter, flat stoch), [..., D + S*C].
  torch::Tensor feat(const RssmState& state) const;

 private:
  torch::Tensor latent_sample(const torch::Tensor& log_probs, bool sample) const;

  RssmOptions options_;
  torch::nn::Linear h_in_{nullptr}, z_in_{nullptr}, a_in_{nullptr};
  RMSNorm h_norm_{nullptr}, z_norm_{nullptr}, a_norm_{nullptr};
  std::vector<BlockLinear> dyn_;
  std::vector<RMSNorm> dyn_norm_;
  BlockLinear gates_{nullptr};
  MLP prior_net_{nullptr}, post_net_{nullptr};
  torch::nn::Linear prior_out_{nullptr}, post_out_{nullptr};
};
TORCH_MODULE(Rssm);

/// Builds the per-step RSSM input sequence from inputs produced at each step: inputs [B, T, A']
/// where inputs[:, t] came from the action at step t -> [B, T, A'] with row t = inputs[:, t-1]
/// and row 0 = `first` ([B, A'], zeros when undefined).
torch::Tensor shift_transition_inputs(const torch::Tensor& inputs, const torch::Tensor& first = {});

}  // namespace lidarad::model::wm
