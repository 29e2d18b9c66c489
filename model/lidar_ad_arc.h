// ARC-CL: residual-action chain contrastive learning (paper eqs. 35-38,
// spec/lidar-ad-method.md "ARC-CL").
//
// From every posterior state s_q_t whose t + K lies inside the sequence, the prior is rolled K
// steps with the replayed transition inputs d_t .. d_{t+K-1} and no observations, giving s_p_{t+K}.
// l_{b,b'} = cos(feat(s_q_{t+K}^(b)), feat(s_p_{t+K}^(b'))) over the batch of start points, and
// L_ARC = -mean_b log softmax_b'(l_{b,.} / tau)_b (InfoNCE against the diagonal).
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include <torch/torch.h>

namespace lidarad::model {

/// ARC-CL constants. Defaults: spec/lidar-ad-method.md (the paper gives no scale nor tau).
struct ArcOptions {
  int horizon = 10;           ///< K, prior steps per chain (the paper sweeps {1, 5, 10, 15})
  double temperature = 0.1;   ///< tau of the InfoNCE
  double loss_scale = 0.1;    ///< lambda_ARC in the world-model loss (eq. 39)
  bool detach_target = true;  ///< stop-gradient on the target posterior feature feat(s_q_{t+K})
  bool sample_prior = true;   ///< prior steps draw z (straight-through), as imagination does; false: the mode
  int max_starts = 0;         ///< 0: every valid start point; > 0: a uniform random subset of at most this
                              ///< many (drawn with torch's generator), to bound the K-step rollout's cost

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;

  /// The field list (core/options_yaml.h; YAML layout in lidar_ad_options.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("horizon", o.horizon);
    v("temperature", o.temperature);
    v("loss_scale", o.loss_scale);
    v("detach_target", o.detach_target);
    v("sample_prior", o.sample_prior);
    v("max_starts", o.max_starts);
  }
};

/// InfoNCE result.
struct InfoNceResult {
  torch::Tensor loss;      ///< mean over rows of -log softmax(cos / tau) at the diagonal, scalar
  torch::Tensor accuracy;  ///< fraction of rows whose best-scoring key is their own (no gradient), scalar
};

/// InfoNCE over cosine similarities: row b of `queries` [M, F] is scored against every row of
/// `keys` [M, F]; the positive is key b. Throws std::invalid_argument on mismatched shapes or M < 1.
InfoNceResult info_nce_cosine(const torch::Tensor& queries, const torch::Tensor& keys, double temperature);

/// How ARC-CL reaches an RSSM whose state type is `State`.
///
/// All three functions must keep the batch layout: a state "of shape [M]" is a state whose
/// tensors have leading dimension M.
template <class State>
struct ArcRssm {
  /// One prior step T(s, d): state [M], transition input [M, D_d] -> next prior state [M].
  std::function<State(const State&, const torch::Tensor&)> prior_step;
  /// feat(s): state [M] -> features [M, F].
  std::function<torch::Tensor(const State&)> feature;
  /// The states at times [t0, t0 + len) of a state sequence [B, T], flattened b-major to [B * len]
  /// (row b * len + j holds time t0 + j of sequence b).
  std::function<State(const State&, int64_t t0, int64_t len)> time_slice;
  /// Rows `index` ([M'] long) of a state [M]. Optional: with it, dropped start points are removed
  /// before the rollout (cheaper); without it they are removed afterwards, and max_starts > 0 is
  /// rejected.
  std::function<State(const State&, const torch::Tensor& index)> select_rows;
};

/// What arc_cl_loss returns.
struct ArcLossOutput {
  torch::Tensor loss;      ///< L_ARC (unscaled), scalar; 0 when fewer than 2 valid start points
  torch::Tensor accuracy;  ///< InfoNCE top-1 accuracy, scalar
  int64_t num_starts = 0;  ///< number of start points that entered the loss
};

/// Start points (b, t), t in [0, T - K), flattened b-major, that are valid: no episode starts at
/// any of t+1 .. t+K. is_first [B, T] (bool or 0/1); returns a bool mask [B * (T - K)].
torch::Tensor arc_valid_starts(const torch::Tensor& is_first, int64_t horizon);

/// The K-step ARC-CL loss.
///
/// posterior: the posterior state sequence [B, T] (not detached: gradients reach the encoder
/// through the start states); transition_inputs d [B, T, D_d] (d_t is the input that takes s_t to
/// s_{t+1}, built from the replayed a_t and du_t); is_first [B, T] or an undefined tensor (then all
/// start points are used). Throws std::invalid_argument when T <= K or the shapes disagree.
/// With options.max_starts > 0 the subset is drawn with torch's default generator.
template <class State>
ArcLossOutput arc_cl_loss(const State& posterior, const torch::Tensor& transition_inputs, const torch::Tensor& is_first,
                          const ArcRssm<State>& rssm, const ArcOptions& options) {
  options.validate();
  if (!rssm.prior_step || !rssm.feature || !rssm.time_slice) {
    throw std::invalid_argument("arc_cl_loss: prior_step, feature and time_slice must all be set");
  }
  if (transition_inputs.dim() != 3) {
    throw std::invalid_argument("arc_cl_loss: transition_inputs must be [B, T, D_d]");
  }
  const int64_t b = transition_inputs.size(0);
  const int64_t t = transition_inputs.size(1);
  const int64_t k = options.horizon;
  if (t <= k) {
    throw std::invalid_argument("arc_cl_loss: sequence length T = " + std::to_string(t) +
                                " must exceed the horizon K = " + std::to_string(k));
  }
  const int64_t len = t - k;
  const auto long_options = torch::TensorOptions().dtype(torch::kLong).device(transition_inputs.device());
  // the start points (b-major rows of [B * len]) that enter the loss; undefined: all of them
  torch::Tensor rows;
  if (is_first.defined()) {
    if (is_first.dim() != 2 || is_first.size(0) != b || is_first.size(1) != t) {
      throw std::invalid_argument("arc_cl_loss: is_first must be [B, T] like transition_inputs");
    }
    rows = arc_valid_starts(is_first, k).nonzero().squeeze(1);
  }
  if (options.max_starts > 0) {
    if (!rssm.select_rows) throw std::invalid_argument("arc_cl_loss: max_starts > 0 needs select_rows");
    if (!rows.defined()) rows = torch::arange(b * len, long_options);
    if (rows.size(0) > options.max_starts) {
      rows = rows.index_select(0, torch::randperm(rows.size(0), long_options).slice(0, 0, options.max_starts));
    }
  }
  const bool select_first = rows.defined() && static_cast<bool>(rssm.select_rows);
  State state = rssm.time_slice(posterior, 0, len);
  State target_state = rssm.time_slice(posterior, k, len);
  if (select_first) {
    state = rssm.select_rows(state, rows);
    target_state = rssm.select_rows(target_state, rows);
  }
  // roll every start point K prior steps with its own replayed inputs
  for (int64_t i = 0; i < k; ++i) {
    auto d = transition_inputs.slice(1, i, i + len).reshape({b * len, transition_inputs.size(2)});
    if (select_first) d = d.index_select(0, rows);
    state = rssm.prior_step(state, d);
  }
  auto predicted = rssm.feature(state);
  auto target = rssm.feature(target_state);
  if (options.detach_target) target = target.detach();
  if (rows.defined() && !select_first) {
    predicted = predicted.index_select(0, rows);
    target = target.index_select(0, rows);
  }
  ArcLossOutput out;
  out.num_starts = predicted.size(0);
  if (out.num_starts < 2) {
    out.loss = torch::zeros({}, predicted.options());
    out.accuracy = torch::zeros({}, predicted.options());
    return out;
  }
  const InfoNceResult nce = info_nce_cosine(target, predicted, options.temperature);
  out.loss = nce.loss;
  out.accuracy = nce.accuracy;
  return out;
}

}  // namespace lidarad::model
