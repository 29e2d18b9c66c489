// Extension points of the world-model agent (docs/world-model.md, "Hooks"). LIDAR-AD plugs its
// DLIR encoder and loss, residual actor, action embedding and ARC-CL in through these; the
// DreamerV3 / R2-Dreamer defaults implement the same interfaces.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/observation_spec.h"
#include "model/wm_rssm.h"

namespace lidarad::model::wm {

struct WorldModelOptions;

/// Sizes known when the hook modules are built.
struct HookContext {
  const ObservationSpec* spec = nullptr;        ///< observation layout (groups, action bounds)
  const WorldModelOptions* options = nullptr;   ///< the agent's resolved options
  int64_t embed_dim = 0;                        ///< encoder output E (0 while building the encoder)
  int64_t feat_dim = 0;                         ///< RSSM feature F = D + S*C (0 until the RSSM exists)
  int64_t transition_dim = 0;                   ///< RSSM input A' (0 until the transition input exists)
  int64_t action_dim = 2;                       ///< action components A
};

/// What an encoder returns.
struct EncoderOutput {
  torch::Tensor embed;                          ///< [N, E], the posterior's observation input
  std::map<std::string, torch::Tensor> extras;  ///< any further outputs (e.g. per-group embeddings), [N, ...]
};

/// (a) Observation encoder: obs [N, obs_dim] (the flat vector laid out by the ObservationSpec)
/// -> EncoderOutput. Its parameters are trained by the world-model loss.
class EncoderModule : public torch::nn::Module {
 public:
  /// The size E of EncoderOutput::embed.
  virtual int64_t embed_dim() const = 0;
  virtual EncoderOutput encode(const torch::Tensor& obs) = 0;
  /// As encode(), for an observation the agent has standardised (`obs`, WorldModelOptions::obs_norm),
  /// with the values as the env returned them (`raw`, same shape) for encoders that compute
  /// quantities with a physical meaning (DLIR's risk descriptor). Default: encode(obs).
  virtual EncoderOutput encode_standardised(const torch::Tensor& obs, const torch::Tensor& raw) {
    (void)raw;
    return encode(obs);
  }
};

/// One named loss term: the total adds scale * value.
struct LossTerm {
  std::string name;     ///< metric name, e.g. "wm/barlow"
  torch::Tensor value;  ///< scalar tensor (unscaled)
  double scale = 1.0;   ///< weight in the total loss
};

/// Input of a representation loss, all flattened over the B*T replayed steps (N = B*T).
struct RepresentationLossInput {
  torch::Tensor post_feat;        ///< posterior feat(s_t), [N, F], with gradient
  const EncoderOutput* encoder;   ///< encoder outputs of the same steps (embed [N, E] with gradient)
  torch::Tensor obs;              ///< the observations, [N, obs_dim]
};

/// (b) Representation loss (decoder reconstruction, Barlow, DLIR, ...). Parameters it owns
/// (decoder, projector) are trained with the world model.
class RepresentationLossModule : public torch::nn::Module {
 public:
  virtual std::vector<LossTerm> compute(const RepresentationLossInput& input) = 0;
};

/// The result of mapping a policy sample to an action.
struct ComposedAction {
  torch::Tensor action;    ///< a_t, [N, A]: what the env receives (before its clip) and replay stores
  torch::Tensor residual;  ///< du_t, [N, A]; zeros for absolute actions
};

/// (c) Action parametrisation. The actor's input is [feat; context(a_{t-1})] and its sample x_t is
/// turned into a_t by compose(x_t, a_{t-1}). The agent carries a_{t-1} in the policy state and in
/// imagination (a_{-1} = 0 at an episode start). Must be stateless and differentiable-free
/// (samples are stop-gradiented).
class ActionParametrisation {
 public:
  virtual ~ActionParametrisation() = default;
  /// Name used in metrics and errors.
  virtual std::string name() const = 0;
  /// Size of context(); 0 for absolute actions.
  virtual int64_t context_dim(int64_t action_dim) const = 0;
  /// The actor's extra input from the previous action [N, A] -> [N, context_dim].
  virtual torch::Tensor context(const torch::Tensor& prev_action) const = 0;
  /// The action and residual from the policy sample [N, A] and the previous action [N, A].
  virtual ComposedAction compose(const torch::Tensor& sample, const torch::Tensor& prev_action) const = 0;
  /// The sample [N, A] whose composed action goes from prev_action [N, A] toward the action
  /// `target` [N, A] in [-1, 1] (held random exploration, explore_hold_steps): absolute actions take
  /// the target at once; residual actions step toward it as far as their bound allows.
  virtual torch::Tensor sample_toward(const torch::Tensor& target, const torch::Tensor& prev_action) const {
    (void)prev_action;
    return target;
  }
};

/// Absolute actions (DreamerV3): the sample is the action, no context, zero residual.
class AbsoluteActions : public ActionParametrisation {
 public:
  std::string name() const override { return "absolute"; }
  int64_t context_dim(int64_t) const override { return 0; }
  torch::Tensor context(const torch::Tensor& prev_action) const override;
  ComposedAction compose(const torch::Tensor& sample, const torch::Tensor& prev_action) const override;
};

/// (d) Transition input f(a_t, du_t) [N, A] x [N, A] -> [N, A'] fed to the RSSM core. Trained with
/// the world model.
class TransitionInputModule : public torch::nn::Module {
 public:
  virtual int64_t dim() const = 0;
  virtual torch::Tensor embed(const torch::Tensor& action, const torch::Tensor& residual) = 0;
};

/// The default transition input: the action itself, A' = A.
class ActionTransitionInput : public TransitionInputModule {
 public:
  explicit ActionTransitionInput(int64_t action_dim) : dim_(action_dim) {}
  int64_t dim() const override { return dim_; }
  torch::Tensor embed(const torch::Tensor& action, const torch::Tensor&) override { return action; }

 private:
  int64_t dim_;
};

/// Input of an extra world-model loss: one replay batch after the posterior pass.
struct WorldModelLossInput {
  const RssmObserveResult* states;    ///< posterior and prior sequences [B, T, ...] (with gradient)
  torch::Tensor transition_inputs;   ///< d_t from the action at step t, [B, T, A'] (with gradient)
  torch::Tensor is_first;            ///< [B, T], 0/1
  const EncoderOutput* encoder;      ///< encoder outputs, flattened [B*T, ...]
  std::shared_ptr<RssmImpl> rssm;    ///< the model, for extra prior rollouts (imagine_step, feat)
};

/// (e) Extra world-model losses (e.g. ARC-CL), added to the world-model loss.
class WorldModelLossModule : public torch::nn::Module {
 public:
  virtual std::vector<LossTerm> compute(const WorldModelLossInput& input) = 0;
};

/// Factories for the hooks; an empty one selects the method's default.
struct WorldModelHooks {
  std::string name;  ///< Agent::name() override (default: the method name)
  std::function<std::shared_ptr<EncoderModule>(const HookContext&)> make_encoder;
  std::function<std::shared_ptr<RepresentationLossModule>(const HookContext&)> make_representation_loss;
  std::shared_ptr<ActionParametrisation> action_parametrisation;
  std::function<std::shared_ptr<TransitionInputModule>(const HookContext&)> make_transition_input;
  std::vector<std::function<std::shared_ptr<WorldModelLossModule>(const HookContext&)>> make_extra_losses;
  /// The hooks' own options as YAML text (LIDARAD: its LidarAdOptions). Saved in every checkpoint
  /// next to the WorldModelOptions, and load() refuses a checkpoint whose options differ.
  std::string options_yaml;
  /// Reads hook options YAML and writes it again in canonical form (every key, defaults filled in),
  /// so that a checkpoint written before a hook option existed compares equal when the option is at
  /// its default. Empty: the texts are compared as YAML.
  std::function<std::string(const std::string&)> canonical_options_yaml;
};

}  // namespace lidarad::model::wm
