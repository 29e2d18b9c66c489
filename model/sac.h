// Soft Actor-Critic (Haarnoja et al. 2018, with automatic entropy tuning): the model-free
// off-policy baseline. Defaults follow spec/world-model-agents.md §4 (SB3 / CleanRL); see
// docs/sac-ppo.md.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "core/observation_spec.h"
#include "core/options_yaml.h"
#include "model/agent.h"
#include "model/model_free_util.h"

namespace lidarad::model {

/// Every SAC hyper-parameter. Read with from_yaml (unknown keys rejected), written with to_yaml.
struct SacOptions {
  std::vector<int64_t> hidden_sizes{256, 256};  ///< hidden layers of the actor and of each Q net
  std::string activation = "relu";              ///< hidden non-linearity, "relu" or "tanh"
  /// Layer-normalise the Q networks' hidden layers (Linear -> LayerNorm -> activation, as RLPD's
  /// critic; Mlp); the actor stays plain. Off by default (SB3 / CleanRL); docs/sac-ppo.md.
  bool critic_layer_norm = false;
  /// dtype of the networks' matrix products, forward and backward: "float32" or "bfloat16" (mixed
  /// precision: weights, Adam states, losses, targets and replay stay float32; see Mlp). bfloat16
  /// is faster only where the CPU has bf16 instructions (AVX512_BF16 or AMX; oneDNN emulates them
  /// elsewhere, more slowly) or on a GPU. docs/sac-ppo.md "Speed" has the figures.
  std::string compute_dtype = "float32";
  double actor_lr = 3e-4;                       ///< Adam learning rate of the policy
  double critic_lr = 3e-4;                      ///< Adam learning rate of both Q networks
  double alpha_lr = 3e-4;                       ///< Adam learning rate of log(alpha)
  int64_t batch_size = 256;                     ///< transitions per gradient step
  double gamma = 0.99;                          ///< discount per env step, [0, 1]
  double tau = 0.005;                           ///< target-network Polyak rate per gradient step, (0, 1]
  int64_t replay_capacity = 1000000;            ///< transitions kept (FIFO), grows on demand
  /// Env steps with uniform random actions before the policy acts and updates start (the
  /// "learning starts" of CleanRL/SB3). Counted over observe() calls.
  int64_t warmup_steps = 5000;
  int64_t updates_per_step = 1;   ///< gradient steps per observed env step after warm-up
  /// Rewards summed into the critic's target before it bootstraps (n-step returns, >= 1; 1 is SAC's
  /// one-step target, SB3 / CleanRL): y = sum_{k<m} gamma^k r_{t+k} + gamma^m (1 - d) (min Q'(o_{t+m},
  /// a') - alpha log pi(a'|o_{t+m})), m <= n_step, cut where the episode ends (d: it terminated). The
  /// intermediate steps' entropy terms are left out and the replayed actions after a_t are taken as
  /// they were (no off-policy correction), as in SB3's n-step replay.
  int64_t n_step = 1;
  bool auto_entropy = true;       ///< learn alpha towards target_entropy; false keeps alpha = init_alpha
  double init_alpha = 1.0;        ///< initial entropy temperature alpha (> 0)
  /// Entropy target H̄ in nats; unset means -|A| (minus the action dimension). YAML: "auto" or a number.
  std::optional<double> target_entropy;
  double log_std_min = -5.0;  ///< lower bound of the policy's log standard deviation (tanh-rescaled)
  double log_std_max = 2.0;   ///< upper bound of the policy's log standard deviation
  uint64_t seed = 0;          ///< seeds network initialisation, sampling and replay draws
  std::string device = "cpu";  ///< "cpu", "cuda" or "cuda:N"

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;

  /// Reads options from a YAML map; absent keys keep their defaults, unknown keys throw
  /// std::invalid_argument naming the key.
  static SacOptions from_yaml(const YAML::Node& node);

  /// The resolved options as a YAML map (target_entropy written as "auto" when unset).
  YAML::Node to_yaml() const;

  /// Calls v(key, field) for every field, in the YAML order; the one list that from_yaml, to_yaml
  /// and the unknown-key check use (core/options_yaml.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("hidden_sizes", o.hidden_sizes);
    v("activation", o.activation);
    v("critic_layer_norm", o.critic_layer_norm);
    v("compute_dtype", o.compute_dtype);
    v("actor_lr", o.actor_lr);
    v("critic_lr", o.critic_lr);
    v("alpha_lr", o.alpha_lr);
    v("batch_size", o.batch_size);
    v("gamma", o.gamma);
    v("tau", o.tau);
    v("replay_capacity", o.replay_capacity);
    v("warmup_steps", o.warmup_steps);
    v("updates_per_step", o.updates_per_step);
    v("n_step", o.n_step);
    v("auto_entropy", o.auto_entropy);
    v("init_alpha", o.init_alpha);
    v("target_entropy", o.target_entropy);
    v("log_std_min", o.log_std_min);
    v("log_std_max", o.log_std_max);
    v("seed", o.seed);
    v("device", o.device);
  }
};

/// Policy output for a batch: the pre-tanh Gaussian parameters, [B, A] each.
struct SquashedGaussian {
  torch::Tensor mean;     ///< [B, A], mean of the pre-tanh Gaussian u
  torch::Tensor log_std;  ///< [B, A], log standard deviation of u, in [log_std_min, log_std_max]
};

/// Log density of a = tanh(u) * scale + bias when u ~ N(mean, exp(log_std)^2), summed over the
/// last dimension: log N(u) - sum log(scale * (1 - tanh(u)^2)). All inputs [B, A]; returns [B].
/// Uses the stable form log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)).
torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                         const torch::Tensor& pre_tanh, double scale = 1.0);

/// Soft Bellman target y = r + gamma (1 - terminated) (next_q_min - alpha * next_log_prob).
/// All tensors [B]; `terminated` is 0/1 (truncated episodes bootstrap, so pass terminated only).
torch::Tensor sac_critic_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                                const torch::Tensor& next_q_min, const torch::Tensor& next_log_prob, double alpha,
                                double gamma);

/// The n-step part of a critic target (SacOptions::n_step) from replay row `row`: rows row, row + 1, ...
/// (modulo `capacity`) are summed while the previous row continues its episode, at most `n` rows.
struct NStepReturn {
  double reward = 0.0;      ///< sum_{k<m} gamma^k r_{row+k}
  double discount = 1.0;    ///< gamma^m, the weight of the bootstrap
  bool terminated = false;  ///< the last row summed terminated the episode (no bootstrap)
  int64_t last = 0;         ///< the last row summed: the target bootstraps from its next observation
};

/// `reward` and `terminated` are the replay's per-row columns; `continues(j)` says whether row
/// (j + 1) % capacity holds the next step of row j's episode (the same episode, stored, not the
/// overwritten oldest row). Throws std::invalid_argument for n < 1 or a row outside the columns.
NStepReturn n_step_return(const std::vector<float>& reward, const std::vector<float>& terminated, int64_t capacity,
                          int64_t row, int64_t n, double gamma, const std::function<bool(int64_t)>& continues);

/// Critic loss MSE(q1, target) + MSE(q2, target) (CleanRL's sum). All [B]; returns a scalar.
torch::Tensor sac_critic_loss(const torch::Tensor& q1, const torch::Tensor& q2, const torch::Tensor& target);

/// Actor loss mean(alpha * log_prob - q_min). [B] inputs; returns a scalar.
torch::Tensor sac_actor_loss(const torch::Tensor& log_prob, const torch::Tensor& q_min, double alpha);

/// Temperature loss -mean(log_alpha * (log_prob + target_entropy)) with log_prob detached (SB3).
/// Its gradient in log_alpha is -mean(log_prob + target_entropy): alpha grows while the policy's
/// entropy -log_prob is below the target. `log_alpha` is a scalar tensor, `log_prob` [B].
torch::Tensor sac_alpha_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_prob, double target_entropy);

/// The SAC agent (name "sac"). Action bounds come from spec.action_bounds; spec.action_dim must be
/// Action::kDim. Replay stores ActOutput::raw (equal to the bounded action for SAC).
///
/// Schedule: each observe() counts one env step. Until warmup_steps steps are observed, act(explore
/// = true) returns uniform random actions and update() does nothing; afterwards every update() runs
/// updates_per_step gradient steps per env step observed since the previous update() (once the
/// replay holds at least batch_size transitions). Each gradient step: critic, actor, alpha (when
/// auto_entropy), then Polyak update of both target Q networks with tau.
class SacAgent : public Agent {
 public:
  /// Builds networks and optimisers; throws std::invalid_argument for invalid options or spec.
  SacAgent(const ObservationSpec& spec, const SacOptions& options);
  ~SacAgent() override;

  std::string name() const override { return "sac"; }
  void begin_episode() override {}
  ActOutput act(const std::vector<float>& obs, bool explore) override;
  /// Saliency of the deterministic action tanh(mean) (scaled to the bounds); SAC has no latent.
  ActDiagnosis diagnose(const std::vector<float>& obs) override;
  DiagnosisSupport diagnosis_support() const override { return {false, true, 0}; }
  void observe(const Transition& transition) override;
  /// Metrics: "sac/critic_loss", "sac/actor_loss", "sac/alpha", "sac/alpha_loss", "sac/entropy"
  /// (-mean log pi, nats), "sac/q_mean".
  UpdateResult update() override;
  /// Writes <dir>/sac.pt (networks, optimisers, log alpha, RNGs, counters) and <dir>/sac_replay.pt.
  void save(const std::string& dir) const override;
  void load(const std::string& dir) override;

  const SacOptions& options() const { return options_; }
  int64_t env_steps() const { return env_steps_; }          ///< transitions observed
  int64_t gradient_steps() const { return gradient_steps_; }  ///< gradient steps performed
  int64_t replay_size() const;                               ///< transitions held in replay
  double alpha() const;                                      ///< current entropy temperature
  double target_entropy() const { return target_entropy_; }  ///< resolved H̄, nats

  /// The policy's pre-tanh Gaussian at `obs` [B, obs_dim] (the actor's mean and its log std
  /// rescaled into [log_std_min, log_std_max]); for the losses, act() and diagnostics.
  SquashedGaussian policy(const torch::Tensor& obs);

  /// The networks, for tests and diagnostics.
  Mlp actor() const { return actor_; }
  Mlp q1() const { return q1_; }
  Mlp q2() const { return q2_; }
  Mlp q1_target() const { return q1_target_; }
  Mlp q2_target() const { return q2_target_; }

 private:
  struct Replay;
  struct StepMetrics;

  StepMetrics gradient_step();

  ObservationSpec spec_;
  SacOptions options_;
  torch::Device device_;
  int obs_dim_;
  int act_dim_;
  double action_scale_;
  double action_bias_;
  double target_entropy_;

  Mlp actor_{nullptr};
  Mlp q1_{nullptr};
  Mlp q2_{nullptr};
  Mlp q1_target_{nullptr};
  Mlp q2_target_{nullptr};
  torch::Tensor log_alpha_;  ///< scalar, on device_
  std::unique_ptr<torch::optim::Adam> actor_opt_;
  std::unique_ptr<torch::optim::Adam> critic_opt_;
  std::vector<torch::Tensor> critic_params_;  ///< Q1 then Q2 parameters, as given to critic_opt_
  std::unique_ptr<torch::optim::Adam> alpha_opt_;

  std::unique_ptr<Replay> replay_;
  std::mt19937_64 rng_;   ///< warm-up actions and replay indices
  at::Generator gen_;     ///< CPU generator for policy noise

  int64_t env_steps_ = 0;
  int64_t pending_steps_ = 0;  ///< env steps observed since the last update()
  int64_t gradient_steps_ = 0;
  int64_t num_skipped_nonfinite_ = 0;
};

}  // namespace lidarad::model
