// RAWM: LIDAR-AD's residual action interface (paper eqs. 21-31, Proposition 1;
// spec/lidar-ad-method.md "RAWM").
//
//   u_{t-1} = atanh(clip(a_{t-1}, -1 + eps, 1 - eps))        (eq. 21; a_{-1} = 0 at an episode start)
//   du_t    ~ pi(du | feat(s_t), u_{t-1})                     (eq. 22, ResidualActor)
//   u_t     = u_{t-1} + du_t,  a_t = tanh(u_t)               (eqs. 23-24; a_t is what the env executes)
//   d_t     = E_act([a_t; du_t])                              (eq. 25, ActionEmbedding; the GRU input)
// Shapes: actions and residuals are [..., A] with A = Action::kDim = 2 in the order [acc, steer].
#pragma once

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include "model/wm_nn.h"

namespace lidarad::model {

/// How RAWM's two clamps (u_{t-1} + du to the latent domain in rawm_advance, the explored sample to
/// [-1, 1] in the bounded residual head) pass their gradient. A plain clamp passes none outside the
/// bound, which makes the bound absorbing for the pathwise actor gradient (session 8,
/// docs/learning-runs.md).
enum class ClampGradient {
  kStraight,  ///< straight through everywhere, also where the gradient pushes further out. An actor
              ///< at the bound whose return asks for more keeps pushing its head's mean outward
              ///< while the clamp discards the push (wind-up, session 15)
  kInward,    ///< straight through inside the bound; outside it (or on it) only where a descent
              ///< step moves the input back inside (anti-windup)
};

std::string to_string(ClampGradient g);
/// Parses the names to_string writes ('straight', 'inward'); throws std::invalid_argument otherwise.
ClampGradient clamp_gradient_from_string(const std::string& s);
/// The same for the option reader (core/options_yaml.h).
inline void option_from_string(const std::string& s, ClampGradient* out) { *out = clamp_gradient_from_string(s); }

/// Which residual RAWM hands on as du_t: to E_act([a_t; du_t]), to replay and so to ARC-CL.
enum class TransitionResidual {
  kSampled,  ///< the head's bounded residual as sampled (spec: "du_t as produced by the behaviour
             ///< actor"); at the bound of u it can be +delta while a_t does not move
  kApplied,  ///< the increment u_t - u_{t-1} that the clamp of u let through (= the sampled du
             ///< inside the bound, 0 for a residual that pushes further out at the bound)
};

std::string to_string(TransitionResidual r);
/// Parses 'sampled' or 'applied'; throws std::invalid_argument otherwise.
TransitionResidual transition_residual_from_string(const std::string& s);
inline void option_from_string(const std::string& s, TransitionResidual* out) {
  *out = transition_residual_from_string(s);
}

/// clamp(x, lo, hi) elementwise, with its gradient passed as `mode` says. Shapes as x.
torch::Tensor rawm_clamp(const torch::Tensor& x, double lo, double hi, ClampGradient mode);

/// Constants of RAWM. Defaults: spec/lidar-ad-method.md (eps 1e-4, max_residual 1); E_act's size is
/// this project's choice ("a small MLP").
struct RawmOptions {
  double eps = 1e-4;            ///< clip margin of eq. 21, so |u| <= atanh(1 - eps) ~ 4.95
  double max_residual = 1.0;    ///< du = max_residual * x, x the bounded-normal policy sample
  int act_embed_units = 64;     ///< width (and output size) of E_act
  int act_embed_layers = 1;     ///< [Linear, RMSNorm, SiLU] layers of E_act (>= 1)
  ClampGradient clamp_gradient = ClampGradient::kStraight;  ///< gradient of the clamps of u and the sample
  TransitionResidual transition_residual = TransitionResidual::kSampled;  ///< the du of E_act and replay

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;

  /// The field list (core/options_yaml.h; YAML layout in lidar_ad_options.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("eps", o.eps);
    v("max_residual", o.max_residual);
    v("act_embed_units", o.act_embed_units);
    v("act_embed_layers", o.act_embed_layers);
    v("clamp_gradient", o.clamp_gradient);
    v("transition_residual", o.transition_residual);
  }
};

/// Sizes of the standalone ResidualActor. Inside the WorldModelAgent the residual actor is the
/// agent's own actor head (its sizes and std range come from WorldModelOptions), fed
/// [feat; u_{t-1}] through the action-parametrisation hook (model/lidar_ad_agent.h); these are
/// DreamerV3's policy defaults (3 layers, sigma in [0.1, 1], output init scale 0.01).
struct ResidualActorOptions {
  int units = 256;          ///< width of every layer
  int layers = 3;           ///< [Linear, RMSNorm, SiLU] layers (>= 1)
  double min_std = 0.1;     ///< sigma lower bound of the bounded normal (in units of max_residual)
  double max_std = 1.0;     ///< sigma upper bound
  double outscale = 0.01;   ///< init scale of the output layer

  /// Throws std::invalid_argument naming the first field out of range.
  void validate() const;
};

/// u = atanh(clip(a, -1 + eps, 1 - eps)) elementwise (eq. 21).
torch::Tensor rawm_inverse_action(const torch::Tensor& a, double eps = 1e-4);

/// The latent-tanh residual map F(a_prev, du) = tanh(atanh(clip(a_prev)) + du) (eq. 26).
torch::Tensor rawm_latent_tanh_step(const torch::Tensor& a_prev, const torch::Tensor& du, double eps = 1e-4);

/// The naive action-space residual tanh(a_prev + du) (ResAct/ResWM form), which drifts to 0 under
/// zero residuals (eq. 30); kept for the comparison test and analysis only.
torch::Tensor rawm_naive_step(const torch::Tensor& a_prev, const torch::Tensor& du);

/// The residual that takes a_prev to a in one latent-tanh step: atanh(clip(a)) - atanh(clip(a_prev))
/// (eq. 28; the `lidar-ad-no-resact` ablation derives du this way from absolute actions).
torch::Tensor rawm_derived_residual(const torch::Tensor& a, const torch::Tensor& a_prev, double eps = 1e-4);

/// One step of the residual recursion.
struct RawmStep {
  torch::Tensor u;  ///< u_t = clamp(u_{t-1} + du_t, +-atanh(1 - eps)) = atanh(clip(a_t)), [..., A]
  torch::Tensor a;  ///< a_t = tanh(u_t), [..., A]
};

/// u_t and a_t from u_{t-1} and du_t. u_t is clamped to the valid latent domain so that carrying u
/// through imagination gives the same value as re-deriving it from the executed action (eq. 21);
/// `clamp` sets how that clamp passes its gradient.
RawmStep rawm_advance(const torch::Tensor& u_prev, const torch::Tensor& du, double eps = 1e-4,
                      ClampGradient clamp = ClampGradient::kStraight);

/// The residual policy's distribution: du = scale * x, x ~ Normal(mean, std) per action component.
struct ResidualPolicy {
  torch::Tensor mean;  ///< tanh-bounded mean of x, [..., A]
  torch::Tensor std;   ///< std of x in [min_std, max_std], [..., A]
  double scale = 1.0;  ///< max_residual

  /// A reparameterised sample of du, [..., A] (uses torch's default generator).
  torch::Tensor sample() const;
  /// The mode scale * mean, [..., A] (evaluation action).
  torch::Tensor mode() const;
  /// log density of du, summed over the action components, [...].
  torch::Tensor log_prob(const torch::Tensor& du) const;
  /// Entropy of the du distribution, summed over the action components, [...].
  torch::Tensor entropy() const;
};

/// The residual actor pi(du | feat, u_prev): MLP on [feat; u_prev] with a bounded-normal head.
class ResidualActorImpl : public torch::nn::Module {
 public:
  ResidualActorImpl(int64_t feat_dim, int64_t action_dim, const RawmOptions& options,
                    const ResidualActorOptions& actor = {});

  /// feat [..., feat_dim], u_prev [..., action_dim] -> the du distribution.
  ResidualPolicy forward(const torch::Tensor& feat, const torch::Tensor& u_prev);

 private:
  RawmOptions options_;
  ResidualActorOptions actor_;
  int64_t action_dim_;
  wm::MLP trunk_{nullptr};
  torch::nn::Linear head_{nullptr};  // -> [mean, s] per action component
};
TORCH_MODULE(ResidualActor);

/// E_act: d = MLP([a; du]) (eq. 25), the transition input of the residual-aware RSSM.
class ActionEmbeddingImpl : public torch::nn::Module {
 public:
  ActionEmbeddingImpl(int64_t action_dim, const RawmOptions& options);

  /// a [..., A], du [..., A] -> d [..., out_dim()].
  torch::Tensor forward(const torch::Tensor& a, const torch::Tensor& du);

  int64_t out_dim() const { return mlp_->out_dim(); }

 private:
  int64_t action_dim_;
  wm::MLP mlp_{nullptr};
};
TORCH_MODULE(ActionEmbedding);

}  // namespace lidarad::model
