#include "model/lidar_ad_rawm.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lidarad::model {
namespace {

void check_eps(double eps) {
  if (!(eps > 0.0 && eps < 1.0)) {
    throw std::invalid_argument("RAWM: eps must lie in (0, 1), got " + std::to_string(eps));
  }
}

// clamp(x, lo, hi) whose backward passes the gradient inside [lo, hi] (open) and, outside or on the
// bound, only where gradient descent (x -= lr * g) moves x back inside: g > 0 at the upper bound,
// g < 0 at the lower one. Written as an autograd function because the mask depends on the incoming
// gradient's sign, which no composition of forward ops can see.
struct InwardClamp : public torch::autograd::Function<InwardClamp> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, double lo, double hi) {
    ctx->save_for_backward({x});
    ctx->saved_data["lo"] = lo;
    ctx->saved_data["hi"] = hi;
    return x.clamp(lo, hi);
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto x = ctx->get_saved_variables()[0];
    const double lo = ctx->saved_data["lo"].toDouble();
    const double hi = ctx->saved_data["hi"].toDouble();
    const auto& g = grads[0];
    // below the upper bound, or descent lowers x; above the lower bound, or descent raises x
    const auto pass = (x.lt(hi) | g.gt(0)) & (x.gt(lo) | g.lt(0));
    return {g * pass.to(g.scalar_type()), torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

std::string to_string(ClampGradient g) { return g == ClampGradient::kInward ? "inward" : "straight"; }

ClampGradient clamp_gradient_from_string(const std::string& s) {
  if (s == "straight") return ClampGradient::kStraight;
  if (s == "inward") return ClampGradient::kInward;
  throw std::invalid_argument("clamp_gradient: expected 'straight' or 'inward', got '" + s + "'");
}

std::string to_string(TransitionResidual r) { return r == TransitionResidual::kApplied ? "applied" : "sampled"; }

TransitionResidual transition_residual_from_string(const std::string& s) {
  if (s == "sampled") return TransitionResidual::kSampled;
  if (s == "applied") return TransitionResidual::kApplied;
  throw std::invalid_argument("transition_residual: expected 'sampled' or 'applied', got '" + s + "'");
}

torch::Tensor rawm_clamp(const torch::Tensor& x, double lo, double hi, ClampGradient mode) {
  if (mode == ClampGradient::kInward) return InwardClamp::apply(x, lo, hi);
  return x + (x.clamp(lo, hi) - x).detach();
}

void RawmOptions::validate() const {
  check_eps(eps);
  if (!(max_residual > 0.0)) throw std::invalid_argument("RawmOptions: max_residual must be > 0");
  if (act_embed_units < 1 || act_embed_layers < 1) {
    throw std::invalid_argument("RawmOptions: act_embed_units and act_embed_layers must be >= 1");
  }
}

void ResidualActorOptions::validate() const {
  if (units < 1 || layers < 1) throw std::invalid_argument("ResidualActorOptions: units and layers must be >= 1");
  if (!(min_std > 0.0 && max_std >= min_std)) {
    throw std::invalid_argument("ResidualActorOptions: expected 0 < min_std <= max_std, got min_std=" +
                                std::to_string(min_std) + " max_std=" + std::to_string(max_std));
  }
  if (!(outscale > 0.0)) throw std::invalid_argument("ResidualActorOptions: outscale must be > 0");
}

torch::Tensor rawm_inverse_action(const torch::Tensor& a, double eps) {
  check_eps(eps);
  return torch::atanh(a.clamp(-1.0 + eps, 1.0 - eps));
}

torch::Tensor rawm_latent_tanh_step(const torch::Tensor& a_prev, const torch::Tensor& du, double eps) {
  return torch::tanh(rawm_inverse_action(a_prev, eps) + du);
}

torch::Tensor rawm_naive_step(const torch::Tensor& a_prev, const torch::Tensor& du) { return torch::tanh(a_prev + du); }

torch::Tensor rawm_derived_residual(const torch::Tensor& a, const torch::Tensor& a_prev, double eps) {
  return rawm_inverse_action(a, eps) - rawm_inverse_action(a_prev, eps);
}

RawmStep rawm_advance(const torch::Tensor& u_prev, const torch::Tensor& du, double eps, ClampGradient clamp) {
  check_eps(eps);
  const double bound = std::atanh(1.0 - eps);
  RawmStep step;
  // the clamp passes its gradient (straight through, or only inward): a plain clamp has zero
  // gradient for every residual that points past the bound, so an actor whose u sits at the bound
  // (measured: full brake at -(1 - eps) for whole episodes, docs/learning-runs.md) never learns to
  // leave it through the pathwise objective. The value is the clamped one either way.
  step.u = rawm_clamp(u_prev + du, -bound, bound, clamp);
  step.a = torch::tanh(step.u);
  return step;
}

torch::Tensor ResidualPolicy::sample() const { return scale * (mean + std * torch::randn_like(mean)); }

torch::Tensor ResidualPolicy::mode() const { return scale * mean; }

torch::Tensor ResidualPolicy::log_prob(const torch::Tensor& du) const {
  const auto x = du / scale;
  const auto z = (x - mean) / std;
  const double log_norm = 0.5 * std::log(2.0 * M_PI) + std::log(scale);
  return (-0.5 * z.pow(2) - torch::log(std) - log_norm).sum(-1);
}

torch::Tensor ResidualPolicy::entropy() const {
  const double c = 0.5 * (1.0 + std::log(2.0 * M_PI)) + std::log(scale);
  return (torch::log(std) + c).sum(-1);
}

ResidualActorImpl::ResidualActorImpl(int64_t feat_dim, int64_t action_dim, const RawmOptions& options,
                                     const ResidualActorOptions& actor)
    : options_(options), actor_(actor), action_dim_(action_dim) {
  options_.validate();
  actor_.validate();
  if (feat_dim <= 0 || action_dim <= 0) throw std::invalid_argument("ResidualActor: feat_dim, action_dim > 0");
  trunk_ = register_module("trunk", wm::MLP(feat_dim + action_dim, actor_.units, actor_.layers));
  head_ = torch::nn::Linear(torch::nn::LinearOptions(trunk_->out_dim(), 2 * action_dim).bias(true));
  wm::init_linear_(head_, actor_.outscale);
  register_module("head", head_);
}

ResidualPolicy ResidualActorImpl::forward(const torch::Tensor& feat, const torch::Tensor& u_prev) {
  if (u_prev.size(-1) != action_dim_) {
    throw std::invalid_argument("ResidualActor: u_prev must be [..., " + std::to_string(action_dim_) + "]");
  }
  const auto out = head_->forward(trunk_->forward(torch::cat({feat, u_prev}, -1)));
  const auto parts = out.split(action_dim_, -1);
  ResidualPolicy policy;
  policy.mean = torch::tanh(parts[0]);
  policy.std = (actor_.max_std - actor_.min_std) * torch::sigmoid(parts[1] + 2.0) + actor_.min_std;
  policy.scale = options_.max_residual;
  return policy;
}

ActionEmbeddingImpl::ActionEmbeddingImpl(int64_t action_dim, const RawmOptions& options) : action_dim_(action_dim) {
  options.validate();
  if (action_dim <= 0) throw std::invalid_argument("ActionEmbedding: action_dim must be > 0");
  mlp_ = register_module("mlp", wm::MLP(2 * action_dim, options.act_embed_units, options.act_embed_layers));
}

torch::Tensor ActionEmbeddingImpl::forward(const torch::Tensor& a, const torch::Tensor& du) {
  if (a.size(-1) != action_dim_ || du.size(-1) != action_dim_) {
    throw std::invalid_argument("ActionEmbedding: a and du must be [..., " + std::to_string(action_dim_) + "]");
  }
  return mlp_->forward(torch::cat({a, du}, -1));
}

}  // namespace lidarad::model
