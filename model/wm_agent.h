// The world-model agent: current DreamerV3 ("dreamerv3") and R2-Dreamer ("r2dreamer") on the
// flat vector observation, with hooks for LIDAR-AD (docs/world-model.md).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "core/observation_spec.h"
#include "model/agent.h"
#include "model/obs_norm.h"
#include "model/wm_heads.h"
#include "model/wm_hooks.h"
#include "model/wm_nn.h"
#include "model/wm_optim.h"
#include "model/wm_replay.h"
#include "model/wm_rssm.h"

namespace lidarad::model::wm {

/// Every setting of a world-model agent. Defaults: current DreamerV3 / R2-Dreamer
/// (spec/world-model-agents.md §1-2) with the "cpu" size preset.
struct WorldModelOptions {
  std::string method = "dreamerv3";  ///< "dreamerv3" (decoder) or "r2dreamer" (Barlow, no decoder)
  std::string size = "cpu";          ///< preset that filled the sizes below: cpu, size1m, size12m, deter512

  // sizes (set by the preset; explicit keys override it)
  int64_t deter = 256;    ///< GRU state D
  int64_t hidden = 128;   ///< RSSM layer width
  int64_t units = 128;    ///< width of every MLP (encoder, decoder, heads); E = units
  int64_t stoch = 32;     ///< categorical latents S
  int64_t classes = 8;    ///< classes per latent C
  int64_t blocks = 8;     ///< GRU blocks G
  int encoder_layers = 3, decoder_layers = 3, reward_layers = 1, continue_layers = 1;
  int actor_layers = 3, critic_layers = 3;
  double unimix = 0.01;   ///< latent uniform mixture

  // schedule
  /// Replayed steps per policy step; updates/step = ratio / (B*T). DreamerV3 and R2-Dreamer use
  /// 512 on proprioceptive control; 32 (DreamerV3's Atari setting) is this project's CPU default:
  /// 100k policy steps make 3,125 updates, about an hour on 2 cores at the `cpu` size, where 512
  /// would make 50,000 (more than 10 h). Spec pitfall 1: lower ratios learn less per env step.
  double train_ratio = 32.0;
  int64_t batch = 16;               ///< B, sequences per update
  int64_t length = 64;              ///< T, steps per sequence
  int64_t replay_capacity = 500000; ///< steps
  /// DreamerV3's replay context: 1 = each replayed sequence starts from the posterior latent stored
  /// for the step before it (written when acting, refreshed after every training pass) with the
  /// true previous action a_{-1}; 0 = from the zero state with a_{-1} = 0.
  int64_t replay_context = 1;
  /// DreamerV3's online queue (`replay.online`): every new window of length + context steps is
  /// trained on in the next batches before uniform sampling resumes.
  bool replay_online = true;
  /// Not DreamerV3's (0 = uniform, DreamerV3): the share of each batch's sequences drawn to end
  /// on a stored terminal step (crash, out of road, success), so the reward and continue heads
  /// see the events that end episodes in every batch (ReplayOptions::terminal_share). In [0, 1).
  double replay_terminal_share = 0.0;
  /// What the terminal-share sequences train: true = everything, as the other sequences (they are
  /// also imagination starts and rows of the replay value loss); false = the world-model losses
  /// only, so the actor, the critic and the return percentiles see the online and uniform
  /// sequences alone (B - round(share * B) of them). No effect with replay_terminal_share 0.
  bool replay_terminal_share_actor = true;

  // imagination and returns
  int64_t horizon = 15;              ///< imagined steps H
  double gamma = 1.0 - 1.0 / 333.0;  ///< discount (learned inside the continue target, contdisc)
  double lambda = 0.95;              ///< lambda-return mixing
  double entropy = 3e-4;             ///< actor entropy bonus eta
  double actor_min_std = 0.1, actor_max_std = 1.0;  ///< bounded-normal std range
  /// Not DreamerV3's (which explores with its actor from the first step): for the first
  /// `explore_hold_steps` exploring steps the actor's sample is replaced by one that goes toward a
  /// uniform-random action target in [-1, 1]^A held for `explore_hold_length` steps (or to the
  /// episode's end), so the early replay shows what sustained actions do (absolute actions: the
  /// target is the action; residual actions: u steps toward atanh(target) by at most delta per step,
  /// ActionParametrisation::sample_toward). 0 = off. docs/learning-runs.md has why.
  int64_t explore_hold_steps = 0;
  int64_t explore_hold_length = 20;  ///< env steps one random sample is held
  /// Not DreamerV3's (which feeds the symlog of the raw observation): standardise every
  /// observation entry before the encoder and as the decoder's target (model/obs_norm.h has why),
  /// with statistics from the first `obs_norm_steps` training steps, fixed from then on; encoders
  /// that compute physical quantities (DLIR's risk) still get the raw values. false = DreamerV3.
  bool obs_norm = false;
  int64_t obs_norm_steps = 5000;   ///< training steps that set the statistics (0 = never fixed)
  double obs_norm_min_std = 0.01;  ///< floor of the divisor, observation units (amplifies at most 100x)
  /// Actor gradient: "reinforce" (current DreamerV3: log-prob times the normalised advantage) or
  /// "dynamics" (pathwise: the normalised lambda-return is differentiated through the imagined
  /// rewards, values and RSSM steps into the reparameterised action samples; Dreamer v1/v2,
  /// DreamerV3-2023 for continuous actions, LIDAR-AD eq. 42). With "dynamics" only the actor's
  /// parameters receive the actor loss's gradient (the world model and critic are not moved by it).
  std::string actor_grad = "reinforce";
  /// The critic (and slow critic) also sees the actor's context from the previous action (for
  /// residual actions: u_{t-1}), i.e. v(feat, u_{t-1}). No effect for absolute actions (context 0).
  bool critic_context = false;
  double retnorm_rate = 0.01;        ///< EMA rate of the 5th / 95th return percentiles
  double slow_rate = 0.02;           ///< slow critic EMA rate
  /// Not DreamerV3's (0 = off): keep an averaged actor, an exponential moving average of the
  /// actor's parameters updated after every optimiser step with this rate (1/rate is its horizon in
  /// updates), as in weight averaging for RL (Nikishin et al. 2018). It never acts in training; the
  /// agent acts with it only while use_averaged_actor(true) is on (the `eval_averaged` diagnostic
  /// of `lidarad train`, `lidarad eval --averaged-actor`), so a run with it trains exactly as one
  /// without it.
  double actor_average_rate = 0.0;
  /// Which actor the agent's evaluated policy is: "actor" (default) or "averaged", the averaged
  /// actor above (needs actor_average_rate > 0). With "averaged", the protocol's evaluations
  /// (`lidarad train`'s eval/*, `lidarad eval --checkpoint`) act with the averaged actor's mode;
  /// training still acts with the actor, so a run trains exactly as with "actor" (the actor itself
  /// is then scored by `train --eval-actor`, eval_actor/*, and `lidarad eval --actor`).
  std::string evaluated_actor = "actor";
  /// Not DreamerV3's (0 = off): the temporal term of CAPS (Mysore et al. 2021) in the actor loss,
  /// `action_change_penalty` times the mean over imagined steps (with the returns' continuation
  /// weights) of |a_mode_t - a_{t-1}|^2 summed over the action components, where a_mode_t is the
  /// action the mode of the actor's head composes from the executed a_{t-1} (held constant). An
  /// actor whose consecutive commands alternate (a residual head flipping between +delta and
  /// -delta) pays for it, a constant command does not. Units: squared executed command ([-1, 1]^A)
  /// per step, in units of the normalised return.
  double action_change_penalty = 0.0;
  int64_t slow_every = 1;            ///< slow critic update period (updates)
  double slowreg = 1.0;              ///< weight of the slow-critic regulariser in value losses

  // world-model loss
  double free_nats = 1.0;       ///< free bits per step (after summing over latents)
  double barlow_lambda = 5e-4;  ///< off-diagonal weight of the Barlow loss

  /// Not DreamerV3's (1 = DreamerV3): the reward and continue losses of replay rows that end an
  /// episode by termination (success, crash, out of road) count `terminal_weight` times as much
  /// as the other rows (the mean over rows is kept, so the other rows' scale is unchanged). A
  /// terminal is one row in ~100 on the driving task, and at CPU budgets the heads learn the base
  /// rate but not the event: docs/learning-runs.md ("The end of the route") has the evidence.
  double terminal_weight = 1.0;

  // loss scales
  double scale_rec = 1.0, scale_rew = 1.0, scale_con = 1.0, scale_dyn = 1.0, scale_rep = 0.1;
  double scale_barlow = 0.05, scale_policy = 1.0, scale_value = 1.0, scale_repval = 0.3;

  OptimizerOptions optimizer;  ///< AGC + LaProp defaults
  uint64_t seed = 0;           ///< seed of the agent's own torch generator (init, sampling) and replay sampler
  std::string device = "cpu";  ///< "cpu" or "cuda"

  /// The field list (core/options_yaml.h): YAML keys in the order config files print them.
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("method", o.method);
    v("size", o.size);
    v("deter", o.deter);
    v("hidden", o.hidden);
    v("units", o.units);
    v("stoch", o.stoch);
    v("classes", o.classes);
    v("blocks", o.blocks);
    v("encoder_layers", o.encoder_layers);
    v("decoder_layers", o.decoder_layers);
    v("reward_layers", o.reward_layers);
    v("continue_layers", o.continue_layers);
    v("actor_layers", o.actor_layers);
    v("critic_layers", o.critic_layers);
    v("unimix", o.unimix);
    v("train_ratio", o.train_ratio);
    v("batch", o.batch);
    v("length", o.length);
    v("replay_capacity", o.replay_capacity);
    v("replay_context", o.replay_context);
    v("replay_online", o.replay_online);
    v("replay_terminal_share", o.replay_terminal_share);
    v("replay_terminal_share_actor", o.replay_terminal_share_actor);
    v("horizon", o.horizon);
    v("gamma", o.gamma);
    v("lambda", o.lambda);
    v("entropy", o.entropy);
    v("actor_min_std", o.actor_min_std);
    v("actor_max_std", o.actor_max_std);
    v("explore_hold_steps", o.explore_hold_steps);
    v("explore_hold_length", o.explore_hold_length);
    v("obs_norm", o.obs_norm);
    v("obs_norm_steps", o.obs_norm_steps);
    v("obs_norm_min_std", o.obs_norm_min_std);
    v("actor_grad", o.actor_grad);
    v("critic_context", o.critic_context);
    v("retnorm_rate", o.retnorm_rate);
    v("slow_rate", o.slow_rate);
    v("actor_average_rate", o.actor_average_rate);
    v("evaluated_actor", o.evaluated_actor);
    v("action_change_penalty", o.action_change_penalty);
    v("slow_every", o.slow_every);
    v("slowreg", o.slowreg);
    v("free_nats", o.free_nats);
    v("barlow_lambda", o.barlow_lambda);
    v("terminal_weight", o.terminal_weight);
    v("scale_rec", o.scale_rec);
    v("scale_rew", o.scale_rew);
    v("scale_con", o.scale_con);
    v("scale_dyn", o.scale_dyn);
    v("scale_rep", o.scale_rep);
    v("scale_barlow", o.scale_barlow);
    v("scale_policy", o.scale_policy);
    v("scale_value", o.scale_value);
    v("scale_repval", o.scale_repval);
    v("seed", o.seed);
    v("device", o.device);
    v("optimizer", o.optimizer);
  }

  /// Sets the sizes of preset `name`; throws std::invalid_argument for an unknown name.
  void apply_size_preset(const std::string& name);
  /// Throws std::invalid_argument naming the first bad value.
  void validate() const;
  /// Parses a mapping; `size` is applied first, other keys override it; unknown keys throw
  /// std::invalid_argument naming the key.
  static WorldModelOptions from_yaml(const YAML::Node& node);
  static WorldModelOptions from_yaml_string(const std::string& text);
  /// Every field as YAML (round-trips through from_yaml_string).
  std::string to_yaml() const;
};

/// The losses of one update, each a scalar tensor.
struct WorldModelLosses {
  torch::Tensor total;        ///< everything, scaled, as optimised
  torch::Tensor world_model;  ///< scaled world-model part (KL, reward, continue, representation, extras)
  torch::Tensor actor;        ///< scaled policy loss
  torch::Tensor critic;       ///< scaled imagination value loss
  torch::Tensor repval;       ///< scaled replay value loss
  std::vector<UpdateDatum> metrics;  ///< unscaled terms and diagnostics
  RssmState posterior;               ///< the posterior sequence of the batch, detached, [B, T, ...] (replay context)
};

/// Wall-clock seconds of the phases of the latest compute_losses / train_step.
struct UpdateTimings {
  double world_model_forward = 0.0;  ///< encoder, posterior pass, world-model losses
  double imagination = 0.0;          ///< no-grad rollout of H steps from B*T starts
  double actor_critic = 0.0;         ///< returns, actor, critic and repval losses
  double backward = 0.0;             ///< autograd of the total loss
  double optimizer = 0.0;            ///< AGC + LaProp step and slow critic EMA
};

/// TD(lambda) returns of an imagined trajectory: R_k = r_k + c_{k+1} ((1 - lambda) v_{k+1} + lambda R_{k+1}),
/// R_H = v_H. reward [H, N] (r_k is the reward of the step into state k+1), cont and value [H+1, N]
/// -> [H, N]. Differentiable in all three inputs.
torch::Tensor lambda_returns(const torch::Tensor& reward, const torch::Tensor& cont, const torch::Tensor& value,
                             double lambda);

/// How often the imagined and the replayed futures of the same start states survive H steps
/// (a calibration check of the continue head as the actor uses it; both are logged by training).
struct HorizonSurvival {
  double imagined = 0.0;   ///< mean over the starts of prod_{k=1..H} min(1, c_k / gamma), c the imagined continue
  double replayed = 0.0;   ///< share of the starts whose replayed sequence has no terminal step in (t, t+H]
  int64_t starts = 0;      ///< starts counted: t + H <= T - 1, the start not the last step of an
                           ///< episode and no truncation in (t, t+H]; 0 = none (the means are then 0)
};

/// HorizonSurvival of imagination started from every replayed step. `imagined_cont` [H, B*T] is
/// gamma * P(continue) of imagined states 1..H, start (b, t) in column b*T + t; is_terminal and
/// is_last [B, T] are the replayed flags. The replayed futures follow the policy that collected
/// them, the imagined ones the current actor.
HorizonSurvival horizon_survival(const torch::Tensor& imagined_cont, const torch::Tensor& is_terminal,
                                 const torch::Tensor& is_last, double gamma);

/// All trainable modules of the agent, registered under one root (saved and loaded together).
struct WorldModelNetsImpl : torch::nn::Module {
  std::shared_ptr<EncoderModule> encoder;
  std::shared_ptr<TransitionInputModule> transition;
  Rssm rssm{nullptr};
  std::shared_ptr<RepresentationLossModule> representation;  ///< null: no representation loss
  std::vector<std::shared_ptr<WorldModelLossModule>> extra_losses;
  MlpHead reward{nullptr}, cont{nullptr}, actor{nullptr}, critic{nullptr};
};
TORCH_MODULE(WorldModelNets);

/// DreamerV3 / R2-Dreamer agent (Agent interface). Not thread-safe.
class WorldModelAgent : public Agent {
 public:
  /// Builds every module; `hooks` replace the method's default components.
  WorldModelAgent(const ObservationSpec& spec, const WorldModelOptions& options, WorldModelHooks hooks = {});

  std::string name() const override;
  void begin_episode() override;
  ActOutput act(const std::vector<float>& obs, bool explore) override;
  /// latent = h_t of the posterior act(obs, false) would reach; saliency through the encoder, the
  /// posterior (its straight-through mode) and the actor, from the current policy state.
  ActDiagnosis diagnose(const std::vector<float>& obs) override;
  DiagnosisSupport diagnosis_support() const override { return {true, true, static_cast<int>(options_.deter)}; }
  void observe(const Transition& transition) override;
  UpdateResult update() override;
  /// Writes `dir`/agent.pt (modules, optimiser, RNG, counters, policy state) and `dir`/replay.pt.
  void save(const std::string& dir) const override;
  void load(const std::string& dir) override;

  /// Every loss of one update on `batch` (side effect: updates the return normaliser).
  WorldModelLosses compute_losses(const ReplayBatch& batch);
  /// One gradient update on `batch`; false (and counted) when a loss or gradient is not finite.
  bool train_step(const ReplayBatch& batch, std::vector<UpdateDatum>* metrics = nullptr);

  const WorldModelOptions& options() const { return options_; }
  const ObservationSpec& spec() const { return spec_; }
  WorldModelNets& nets() { return nets_; }
  MlpHead& slow_critic() { return slow_critic_; }
  /// The averaged actor (options.actor_average_rate > 0), else null.
  MlpHead& averaged_actor() { return averaged_actor_; }
  /// Act with the averaged actor instead of the actor (no effect while the rate is 0; see
  /// supports_averaged_actor()).
  void use_averaged_actor(bool on) override { acting_averaged_ = on && options_.actor_average_rate > 0.0; }
  bool supports_averaged_actor() const override { return options_.actor_average_rate > 0.0; }
  bool evaluates_averaged_actor() const override { return options_.evaluated_actor == "averaged"; }
  SequenceReplay& replay() { return replay_; }
  WorldModelOptimizer& optimizer() { return *optimizer_; }
  const ReturnNormaliser& return_normaliser() const { return retnorm_; }
  const UpdateTimings& last_timings() const { return timings_; }
  int64_t num_updates() const { return num_updates_; }
  int64_t num_skipped_nonfinite() const { return num_skipped_; }
  torch::Device device() const { return device_; }
  /// The posterior state act() carries between calls, [1, ...].
  const RssmState& policy_state() const { return policy_state_; }
  /// The observation standardisation (options.obs_norm), or null when it is off.
  const ObservationNormaliser* obs_normaliser() const { return obs_norm_.get(); }
  /// The agent's own CPU random stream (act() and train_step() draw from it through a
  /// GeneratorScope; model_free_util.h). Tests replay a draw by saving and restoring its state.
  at::Generator& generator() const { return gen_; }

  /// Parameters trained by the world-model loss (encoder, transition input, RSSM, reward and
  /// continue heads, representation and extra losses).
  std::vector<torch::Tensor> world_model_parameters() const;
  std::vector<torch::Tensor> actor_parameters() const;
  std::vector<torch::Tensor> critic_parameters() const;
  /// The critic's input for features feat [N, F] and the previous actions a_{t-1} [N, A] (env
  /// units): feat, or feat with the actor's context of a_{t-1} (residual actions: u_{t-1})
  /// appended when options.critic_context is on.
  torch::Tensor critic_input(const torch::Tensor& feat, const torch::Tensor& prev_action) const;

 private:
  /// The options, name and hook options as text, stored in and checked against agent.pt.
  std::string checkpoint_config() const;
  torch::Tensor policy_input(const torch::Tensor& feat, const torch::Tensor& prev_action) const;
  /// The actor's distribution for `input`; `averaged`: the averaged actor's (where there is one).
  /// Imagination always rolls out the actor being trained.
  BoundedNormal policy(const torch::Tensor& input, bool averaged = false);
  void update_slow_critic();
  void update_averaged_actor();
  void add_replay_step(const std::vector<float>& obs, const ActOutput* act, float reward, bool first, bool last,
                       bool terminal);

  ObservationSpec spec_;
  WorldModelOptions options_;
  WorldModelHooks hooks_;
  torch::Device device_;
  TwoHot twohot_;
  WorldModelNets nets_{nullptr};
  MlpHead slow_critic_{nullptr};
  MlpHead averaged_actor_{nullptr};  ///< null unless options.actor_average_rate > 0
  bool acting_averaged_ = false;     ///< act() and diagnose() use the averaged actor
  std::shared_ptr<ActionParametrisation> action_param_;
  std::unique_ptr<WorldModelOptimizer> optimizer_;
  SequenceReplay replay_;
  ReturnNormaliser retnorm_;
  UpdateTimings timings_;

  // policy state (one environment)
  RssmState policy_state_;
  torch::Tensor prev_input_;   ///< [1, A'] transition input of the previous action
  torch::Tensor prev_action_;  ///< [1, A] previous action a_{t-1}
  /// The agent's own CPU random stream (init, latent and action sampling), drawn through a
  /// GeneratorScope (model_free_util.h) so the process's default generator is left alone.
  mutable at::Generator gen_;
  std::unique_ptr<ObservationNormaliser> obs_norm_;  ///< null unless options.obs_norm
  torch::Tensor hold_sample_;  ///< [1, A] the held random action target (explore_hold_steps)
  int64_t hold_left_ = 0;      ///< steps the held sample still lasts
  bool policy_first_ = true;

  // replay bookkeeping
  bool replay_in_episode_ = false;
  float replay_pending_reward_ = 0.0f;  ///< r_{t+1} of the latest transition, stored with o_{t+1}

  // schedule counters
  int64_t num_updates_ = 0;
  int64_t num_skipped_ = 0;
  int64_t policy_steps_ = 0;
  int64_t pending_steps_ = 0;
  double credit_ = 0.0;
  int64_t num_nonfinite_actions_ = 0;
};

}  // namespace lidarad::model::wm
