// The agent interface every learned method (and the training loop in apps/) uses.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/action.h"
#include "core/observation_spec.h"

namespace lidarad::model {

/// What an agent returns for one decision.
struct ActOutput {
  Action action;  ///< the command sent to the env, clipped to the action bounds [-1, 1]
  /// The policy's own sample before clipping, [acc, steer]. This is what replay stores and what
  /// the world model sees (spec/world-model-agents.md §5, pitfall 9). Equal to `action` for
  /// agents whose samples are already bounded.
  std::array<double, Action::kDim> raw{0.0, 0.0};
  /// The latent residual du_t of LIDAR-AD's RAWM, [acc, steer]; zeros for agents without one.
  std::array<double, Action::kDim> residual{0.0, 0.0};
};

/// What one decision depends on, for diagnostics (`lidarad eval --trace-latent`, `--trace-saliency`;
/// docs/experiments.md, "Latent and saliency figures").
struct ActDiagnosis {
  /// The recurrent model state the policy reads at this observation, after the posterior step: a
  /// world model's deterministic state h_t, [deter]. Empty for agents without one.
  std::vector<float> latent;
  /// Policy saliency, [obs_dim]: for each raw observation entry o_i, sqrt(sum_k (d a_k / d o_i)^2)
  /// over the components k of the mode action a (the command before clipping to the bounds),
  /// with the agent's recurrent state held fixed. Empty for agents that cannot give it.
  std::vector<float> saliency;
};

/// Which parts of ActDiagnosis an agent's diagnose() fills.
struct DiagnosisSupport {
  bool latent = false;
  bool saliency = false;
  int latent_dim = 0;  ///< entries of ActDiagnosis::latent when `latent`
};

/// One environment transition o_t --a_t--> (r_{t+1}, o_{t+1}).
struct Transition {
  std::vector<float> obs;       ///< o_t, [obs_dim], values as the env returned them
  ActOutput act;                ///< what the agent returned at o_t
  double reward = 0.0;          ///< r_{t+1}, the env's reward for this step
  std::vector<float> next_obs;  ///< o_{t+1}, [obs_dim]
  bool terminated = false;      ///< the task ended the episode (success, crash, out of road)
  bool truncated = false;       ///< the horizon ended the episode (bootstrap from next_obs)
};

/// One named scalar produced by an update (loss, gradient norm, entropy, ...).
struct UpdateDatum {
  std::string name;  ///< e.g. "wm/loss", "actor/entropy"
  double value = 0.0;
};

/// What one call of Agent::update did.
struct UpdateResult {
  int num_updates = 0;               ///< gradient updates performed in this call (0 if not due)
  int num_skipped_nonfinite = 0;     ///< updates skipped because a loss or gradient was not finite
  std::vector<UpdateDatum> metrics;  ///< means over the updates performed in this call
};

/// A learning (or fixed) policy for the driving task.
///
/// Call order in the training loop: begin_episode(); then per step act() -> env.step() ->
/// observe() -> update(). update() decides from the agent's own schedule (train ratio, rollout
/// length, warm-up) whether any gradient step is due. Evaluation runs whole episodes between
/// training episodes, with explore = false, so a single policy state is enough.
class Agent {
 public:
  virtual ~Agent() = default;

  /// The name the agent is selected by (--agent NAME).
  virtual std::string name() const = 0;

  /// Resets the per-episode policy state (recurrent latent, previous action).
  virtual void begin_episode() = 0;

  /// Chooses the action for observation `obs` ([obs_dim]); explore = false gives the
  /// deterministic (mode) action used in evaluation.
  virtual ActOutput act(const std::vector<float>& obs, bool explore) = 0;

  /// What act(obs, false) would depend on now, computed without changing any state (call it
  /// before act). The default diagnoses nothing (see diagnosis_support()).
  virtual ActDiagnosis diagnose(const std::vector<float>& obs) {
    (void)obs;
    return {};
  }
  /// The parts of ActDiagnosis that diagnose() fills.
  virtual DiagnosisSupport diagnosis_support() const { return {}; }

  /// Whether the agent keeps an averaged policy it can act with (world models with
  /// actor_average_rate > 0); the default keeps none.
  virtual bool supports_averaged_actor() const { return false; }
  /// Whether the agent's evaluated policy (the evaluation protocol's mode) is its averaged
  /// policy rather than the one it trains (world models with evaluated_actor "averaged").
  virtual bool evaluates_averaged_actor() const { return false; }
  /// While on, act() and diagnose() use the averaged policy (a no-op without one). Training
  /// (observe, update) is unaffected.
  virtual void use_averaged_actor(bool on) { (void)on; }

  /// Records a transition of the behaviour policy (training episodes only).
  virtual void observe(const Transition& transition) = 0;

  /// Runs the gradient updates that are due after the latest observe().
  virtual UpdateResult update() = 0;

  /// Writes model, optimiser, RNG, counters and replay to files under `dir` (atomically: a
  /// crash leaves the previous checkpoint intact).
  virtual void save(const std::string& dir) const = 0;

  /// Restores everything save() wrote; throws std::runtime_error on a missing or corrupt file.
  virtual void load(const std::string& dir) = 0;
};

}  // namespace lidarad::model
