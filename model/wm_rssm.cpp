#include "model/wm_rssm.h"

#include <stdexcept>
#include <string>

namespace lidarad::model::wm {

RssmState RssmState::flatten_time() const {
  return {deter.flatten(0, 1), stoch.flatten(0, 1), logits.flatten(0, 1)};
}

RssmState RssmState::select(const torch::Tensor& index) const {
  return {deter.index_select(0, index), stoch.index_select(0, index), logits.index_select(0, index)};
}

RssmImpl::RssmImpl(const RssmOptions& o) : options_(o) {
  if (o.deter <= 0 || o.hidden <= 0 || o.stoch <= 0 || o.classes <= 0 || o.blocks <= 0 || o.embed_dim <= 0 ||
      o.transition_dim <= 0) {
    throw std::invalid_argument("Rssm: deter, hidden, stoch, classes, blocks, embed_dim and transition_dim must be > 0");
  }
  if (o.deter % o.blocks != 0) {
    throw std::invalid_argument("Rssm: deter (" + std::to_string(o.deter) + ") must be divisible by blocks (" +
                                std::to_string(o.blocks) + ")");
  }
  if (o.dyn_layers < 1) throw std::invalid_argument("Rssm: dyn_layers must be >= 1");
  const int64_t g = o.blocks;
  h_in_ = register_module("h_in", torch::nn::Linear(o.deter, o.hidden));
  z_in_ = register_module("z_in", torch::nn::Linear(o.stoch * o.classes, o.hidden));
  a_in_ = register_module("a_in", torch::nn::Linear(o.transition_dim, o.hidden));
  for (auto* l : {&h_in_, &z_in_, &a_in_}) init_linear_(*l);
  h_norm_ = register_module("h_norm", RMSNorm(o.hidden));
  z_norm_ = register_module("z_norm", RMSNorm(o.hidden));
  a_norm_ = register_module("a_norm", RMSNorm(o.hidden));
  int64_t in = g * (o.deter / g + 3 * o.hidden);
  for (int i = 0; i < o.dyn_layers; ++i) {
    dyn_.push_back(register_module("dyn" + std::to_string(i), BlockLinear(in, o.deter, g)));
    dyn_norm_.push_back(register_module("dyn_norm" + std::to_string(i), RMSNorm(o.deter)));
    in = o.deter;
  }
  gates_ = register_module("gates", BlockLinear(o.deter, 3 * o.deter, g));
  prior_net_ = register_module("prior_net", MLP(o.deter, o.hidden, o.img_layers));
  prior_out_ = register_module("prior_out", torch::nn::Linear(prior_net_->out_dim(), o.stoch * o.classes));
  post_net_ = register_module("post_net", MLP(o.deter + o.embed_dim, o.hidden, o.obs_layers));
  post_out_ = register_module("post_out", torch::nn::Linear(post_net_->out_dim(), o.stoch * o.classes));
  init_linear_(prior_out_);
  init_linear_(post_out_);
}

RssmState RssmImpl::initial(int64_t batch, const torch::Device& device) const {
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(device);
  const auto& o = options_;
  // the logits of an all-zeros state are those of the uniform distribution
  return {torch::zeros({batch, o.deter}, opts), torch::zeros({batch, o.stoch, o.classes}, opts),
          torch::full({batch, o.stoch, o.classes}, -std::log(static_cast<double>(o.classes)), opts)};
}

torch::Tensor RssmImpl::core(const torch::Tensor& deter, const torch::Tensor& stoch_flat, const torch::Tensor& input) {
  const auto& o = options_;
  const int64_t g = o.blocks;
  const int64_t n = deter.size(0);
  // soft-bound the input; the denominator carries no gradient
  const auto a = input / torch::clamp_min(input.abs(), 1.0).detach();
  const auto x = torch::cat({torch::silu(h_norm_(linear(h_in_, deter))), torch::silu(z_norm_(linear(z_in_, stoch_flat))),
                             torch::silu(a_norm_(linear(a_in_, a)))},
                            -1);                                                           // [B, 3H]
  // first dynamics layer: block g maps [h_g; x] with weight[g] = [D/G + 3H, D/G]. The x rows of all
  // blocks side by side form one dense [3H, D] matrix, so the G copies of x are never built.
  const int64_t dg = o.deter / g, xin = x.size(-1);
  const auto& w = dyn_[0]->weight;                                                      // [G, D/G + 3H, D/G]
  const auto w_h = w.narrow(1, 0, dg);                                                  // [G, D/G, D/G]
  const auto w_x = w.narrow(1, dg, xin).permute({1, 0, 2}).reshape({xin, o.deter});     // [3H, D]
  const auto yh = torch::bmm(deter.reshape({n, g, dg}).transpose(0, 1), w_h).transpose(0, 1).reshape({n, o.deter});
  auto y = torch::silu(dyn_norm_[0](torch::addmm(dyn_[0]->bias, x, w_x) + yh));         // [B, D]
  for (size_t i = 1; i < dyn_.size(); ++i) y = torch::silu(dyn_norm_[i](dyn_[i](y)));
  const auto parts = gates_(y).reshape({n, g, 3, o.deter / g});                             // per-block chunks
  const auto reset = torch::sigmoid(parts.select(2, 0).reshape({n, o.deter}));
  const auto cand = torch::tanh(reset * parts.select(2, 1).reshape({n, o.deter}));
  const auto update = torch::sigmoid(parts.select(2, 2).reshape({n, o.deter}) - 1.0);
  return update * cand + (1.0 - update) * deter;
}

torch::Tensor RssmImpl::prior_logits(const torch::Tensor& deter) {
  const auto raw = linear(prior_out_, prior_net_(deter)).reshape({deter.size(0), options_.stoch, options_.classes});
  return unimix_log_probs(raw, options_.unimix);
}

torch::Tensor RssmImpl::post_logits(const torch::Tensor& deter, const torch::Tensor& embed) {
  const auto raw =
      linear(post_out_, post_net_(torch::cat({deter, embed}, -1))).reshape({deter.size(0), options_.stoch, options_.classes});
  return unimix_log_probs(raw, options_.unimix);
}

torch::Tensor RssmImpl::latent_sample(const torch::Tensor& log_probs, bool sample) const {
  return sample ? sample_onehot_st(log_probs) : mode_onehot_st(log_probs);
}

RssmObserveResult RssmImpl::obs_step(const RssmState& prev, const torch::Tensor& input, const torch::Tensor& embed,
                                     const torch::Tensor& is_first, bool sample) {
  const auto keep = (1.0 - is_first.to(torch::kFloat32)).reshape({-1, 1});  // [B, 1]
  const auto deter_prev = prev.deter * keep;
  const auto stoch_prev = prev.stoch.flatten(1) * keep;
  const auto input_prev = input * keep;
  const auto deter = core(deter_prev, stoch_prev, input_prev);
  const auto prior_lp = prior_logits(deter);
  const auto post_lp = post_logits(deter, embed);
  RssmObserveResult out;
  out.post = {deter, latent_sample(post_lp, sample), post_lp};
  // the prior's sample is never used in training; store its mode without extra randomness
  out.prior = {deter, mode_onehot_st(prior_lp).detach(), prior_lp};
  return out;
}

RssmState RssmImpl::post_step(const RssmState& prev, const torch::Tensor& input, const torch::Tensor& embed,
                               const torch::Tensor& is_first, bool sample) {
  const auto keep = (1.0 - is_first.to(torch::kFloat32)).reshape({-1, 1});  // [B, 1]
  const auto deter = core(prev.deter * keep, prev.stoch.flatten(1) * keep, input * keep);
  const auto post_lp = post_logits(deter, embed);
  return {deter, latent_sample(post_lp, sample), post_lp};
}

RssmObserveResult RssmImpl::observe(const torch::Tensor& embed, const torch::Tensor& input,
                                    const torch::Tensor& is_first, const RssmState& start, bool sample) {
  const int64_t t_len = embed.size(1);
  if (input.size(1) != t_len || is_first.size(1) != t_len) {
    throw std::invalid_argument("Rssm::observe: embed, input and is_first must share [B, T]");
  }
  std::vector<torch::Tensor> pd, ps, pl, qd, qs, ql;
  RssmState state = start;
  for (int64_t t = 0; t < t_len; ++t) {
    auto step = obs_step(state, input.select(1, t), embed.select(1, t), is_first.select(1, t), sample);
    pd.push_back(step.post.deter);
    ps.push_back(step.post.stoch);
    pl.push_back(step.post.logits);
    ql.push_back(step.prior.logits);
    qs.push_back(step.prior.stoch);
    state = step.post;
  }
  RssmObserveResult out;
  const auto deter = torch::stack(pd, 1);
  out.post = {deter, torch::stack(ps, 1), torch::stack(pl, 1)};
  out.prior = {deter, torch::stack(qs, 1), torch::stack(ql, 1)};
  return out;
}

RssmState RssmImpl::imagine_step(const RssmState& state, const torch::Tensor& input, bool sample) {
  const auto deter = core(state.deter, state.stoch.flatten(1), input);
  const auto lp = prior_logits(deter);
  return {deter, latent_sample(lp, sample), lp};
}

torch::Tensor RssmImpl::feat(const RssmState& state) const {
  return torch::cat({state.deter, state.stoch.flatten(-2)}, -1);
}

torch::Tensor shift_transition_inputs(const torch::Tensor& inputs, const torch::Tensor& first) {
  using torch::indexing::Slice;
  auto head = first.defined() ? first.unsqueeze(1) : torch::zeros_like(inputs.index({Slice(), Slice(0, 1)}));
  return torch::cat({head, inputs.index({Slice(), Slice(0, inputs.size(1) - 1)})}, 1);
}

}  // namespace lidarad::model::wm
