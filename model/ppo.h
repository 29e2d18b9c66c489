// Proximal Policy Optimisation (Schulman et al. 2017) with a diagonal Gaussian policy and GAE: the
// model-free on-policy baseline. Defaults follow spec/world-model-agents.md §4 (CleanRL / SB3);
// see docs/sac-ppo.md.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "core/observation_spec.h"
#include "core/options_yaml.h"
#include "model/agent.h"
#include "model/model_free_util.h"

namespace lidarad::model {

/// Every PPO hyper-parameter. Read with from_yaml (unknown keys rejected), written with to_yaml.
struct PpoOptions {
  std::vector<int64_t> hidden_sizes{64, 64};  ///< hidden layers of the policy-mean and value nets
  std::string activation = "tanh";            ///< hidden non-linearity, "relu" or "tanh"
  double learning_rate = 3e-4;                ///< Adam learning rate (constant)
  double adam_eps = 1e-5;                     ///< Adam epsilon
  int64_t rollout_length = 2048;              ///< env steps collected per update (one env)
  int64_t num_epochs = 10;                    ///< passes over each rollout
  int64_t minibatch_size = 64;                ///< transitions per gradient step (>= 2)
  double gamma = 0.99;                        ///< discount per env step, [0, 1]
  double gae_lambda = 0.95;                   ///< GAE lambda, [0, 1]
  double clip_range = 0.2;                    ///< ratio clip epsilon, > 0
  double value_coef = 0.5;                    ///< weight of the value MSE in the total loss
  double entropy_coef = 0.0;                  ///< weight of the entropy bonus (nats) in the total loss
  double max_grad_norm = 0.5;                 ///< global gradient-norm clip; 0 disables clipping
  bool normalize_advantages = true;           ///< (A - mean) / (std + 1e-8) per minibatch
  bool normalize_observations = true;         ///< running mean/std normalisation of observations
  double obs_clip = 10.0;                     ///< normalised observations are clipped to +-obs_clip
  double init_log_std = 0.0;                  ///< initial state-independent log sigma of the policy
  bool orthogonal_init = true;  ///< orthogonal init, gains sqrt(2) hidden, 0.01 policy out, 1 value out
  uint64_t seed = 0;            ///< seeds network initialisation, action noise and minibatch order
  std::string device = "cpu";   ///< "cpu", "cuda" or "cuda:N"

  /// Throws std::invalid_argument naming the first out-of-range field.
  void validate() const;

  /// Reads options from a YAML map; absent keys keep their defaults, unknown keys throw
  /// std::invalid_argument naming the key.
  static PpoOptions from_yaml(const YAML::Node& node);

  /// The resolved options as a YAML map.
  YAML::Node to_yaml() const;

  /// Calls v(key, field) for every field, in the YAML order; the one list that from_yaml, to_yaml
  /// and the unknown-key check use (core/options_yaml.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("hidden_sizes", o.hidden_sizes);
    v("activation", o.activation);
    v("learning_rate", o.learning_rate);
    v("adam_eps", o.adam_eps);
    v("rollout_length", o.rollout_length);
    v("num_epochs", o.num_epochs);
    v("minibatch_size", o.minibatch_size);
    v("gamma", o.gamma);
    v("gae_lambda", o.gae_lambda);
    v("clip_range", o.clip_range);
    v("value_coef", o.value_coef);
    v("entropy_coef", o.entropy_coef);
    v("max_grad_norm", o.max_grad_norm);
    v("normalize_advantages", o.normalize_advantages);
    v("normalize_observations", o.normalize_observations);
    v("obs_clip", o.obs_clip);
    v("init_log_std", o.init_log_std);
    v("orthogonal_init", o.orthogonal_init);
    v("seed", o.seed);
    v("device", o.device);
  }
};

/// Generalised advantage estimates for one rollout of T consecutive transitions.
struct GaeResult {
  std::vector<double> advantages;  ///< [T], A_t
  std::vector<double> returns;     ///< [T], value targets A_t + V(o_t)
};

/// GAE(gamma, lambda) over T transitions in collection order:
///   delta_t = r_t + gamma (1 - terminated_t) next_value_t - value_t
///   A_t     = delta_t + gamma lambda (1 - done_t) A_{t+1},  done_t = terminated_t or truncated_t,
/// with A_T = 0. next_value_t = V(o_{t+1}), so a truncated step still bootstraps from its own next
/// observation while the recursion stops at every episode end. All vectors [T]; throws
/// std::invalid_argument on a length mismatch.
GaeResult compute_gae(const std::vector<double>& rewards, const std::vector<double>& values,
                      const std::vector<double>& next_values, const std::vector<bool>& terminated,
                      const std::vector<bool>& truncated, double gamma, double lambda);

/// Clipped surrogate loss -mean(min(rho A, clip(rho, 1 - eps, 1 + eps) A)), rho = exp(log_prob -
/// old_log_prob). All inputs [B]; returns a scalar.
torch::Tensor ppo_clip_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip_range);

/// Fraction of samples with |rho - 1| > clip_range. Inputs [B].
double ppo_clip_fraction(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob, double clip_range);

/// The k3 estimator of KL(old || new): mean((rho - 1) - log rho). Inputs [B].
double ppo_approx_kl(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob);

/// (A - mean(A)) / (std(A) + 1e-8) with the unbiased std; returned unchanged when B < 2. [B].
torch::Tensor normalize_advantages(const torch::Tensor& advantages);

/// Log density of x under N(mean, exp(log_std)^2), summed over the last dimension. mean, x [B, A];
/// log_std [A] or [B, A]; returns [B].
torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& x);

/// Entropy of a diagonal Gaussian, sum(0.5 + 0.5 log(2 pi) + log_std) over the last dimension, nats.
torch::Tensor gaussian_entropy(const torch::Tensor& log_std);

/// The PPO agent (name "ppo"). spec.action_dim must be Action::kDim.
///
/// Schedule: observe() appends to the rollout; update() does nothing until the rollout holds
/// rollout_length transitions, then computes GAE (bootstrapping from V(next_obs) for truncated
/// steps and at the rollout end), runs num_epochs passes of shuffled minibatches, and clears the
/// rollout. Observation statistics are updated with o_t in observe(), after o_t was normalised for
/// storage with the statistics act() used, so stored log-probs match the acting policy exactly.
/// ActOutput::raw is the unclipped Gaussian sample (stored, used for log-probs); ActOutput::action
/// is it clipped to the action bounds.
class PpoAgent : public Agent {
 public:
  /// Builds networks and optimiser; throws std::invalid_argument for invalid options or spec.
  PpoAgent(const ObservationSpec& spec, const PpoOptions& options);
  ~PpoAgent() override;

  std::string name() const override { return "ppo"; }
  void begin_episode() override {}
  ActOutput act(const std::vector<float>& obs, bool explore) override;
  void observe(const Transition& transition) override;
  /// Metrics: "ppo/policy_loss", "ppo/value_loss", "ppo/entropy" (nats), "ppo/approx_kl",
  /// "ppo/clip_fraction", "ppo/grad_norm" (before clipping), "ppo/explained_variance", "ppo/std"
  /// (mean policy sigma). num_updates counts minibatch gradient steps.
  UpdateResult update() override;
  /// Writes <dir>/ppo.pt: networks, log sigma, optimiser, normaliser statistics, partial rollout,
  /// RNG and counters.
  void save(const std::string& dir) const override;
  void load(const std::string& dir) override;

  const PpoOptions& options() const { return options_; }
  int64_t env_steps() const { return env_steps_; }          ///< transitions observed
  int64_t gradient_steps() const { return gradient_steps_; }  ///< minibatch steps performed
  int64_t rollout_size() const;                              ///< transitions waiting in the rollout
  const RunningMeanStd& obs_stats() const { return obs_rms_; }
  torch::Tensor log_std() const { return log_std_; }  ///< [A], state-independent log sigma

 private:
  struct Rollout;

  std::vector<float> normalized(const std::vector<float>& obs) const;

  ObservationSpec spec_;
  PpoOptions options_;
  torch::Device device_;
  int obs_dim_;
  int act_dim_;

  Mlp actor_{nullptr};   ///< normalised obs [B, D] -> action mean [B, A]
  Mlp critic_{nullptr};  ///< normalised obs [B, D] -> value [B, 1]
  torch::Tensor log_std_;
  std::unique_ptr<torch::optim::Adam> opt_;
  std::vector<torch::Tensor> params_;  ///< actor, critic, log_std_: everything opt_ steps
  RunningMeanStd obs_rms_;
  std::unique_ptr<Rollout> rollout_;
  at::Generator gen_;  ///< CPU generator for action noise and minibatch permutations

  int64_t env_steps_ = 0;
  int64_t gradient_steps_ = 0;
  int64_t num_skipped_nonfinite_ = 0;
};

}  // namespace lidarad::model
