// `lidarad train`: collects with an agent, updates on its schedule, evaluates every E steps on
// the scenario's fixed evaluation seeds, logs, checkpoints atomically, resumes.
#pragma once

#include <optional>
#include <string>

#include "cosim/driving_env.h"

namespace lidarad::cosim {
/// `backend: libsumo | traci` for the option reader (core/options_yaml.h).
inline void option_from_string(const std::string& name, BackendKind* out) { *out = parse_backend_kind(name); }
}  // namespace lidarad::cosim

namespace lidarad::apps {

/// Everything `lidarad train` takes. Defaults are the documented ones (docs/training.md).
struct TrainOptions {
  std::string agent;                 ///< agent name (apps/agent_factory.h)
  std::string scenario;              ///< scenario YAML
  long long steps = 100000;          ///< total env steps to train for
  bool steps_given = false;          ///< --resume: true when --steps was given (else the run's own)
  uint64_t seed = 0;                 ///< drives the agent, the training-seed sampler and torch
  std::string out;                   ///< run directory runs/<name>
  std::string resume;                ///< continue the run in this directory ("" = new run)
  std::string agent_config;          ///< YAML file with the agent's options ("" = defaults)
  std::optional<double> density;     ///< overrides the scenario's traffic density
  long long eval_every = 10000;      ///< env steps between evaluations (0 = only at the end)
  int eval_episodes = 5;             ///< evaluation episodes (the scenario's first eval seeds)
  /// Also evaluate the exploring (stochastic) policy at every evaluation, on the same seeds, as a
  /// diagnostic: metrics.jsonl records "eval_stochastic/*" beside "eval/*" (episodes.csv keeps the
  /// deterministic evaluation only).
  bool eval_stochastic = false;
  /// Also evaluate the agent's averaged actor (world models with actor_average_rate > 0) at every
  /// evaluation, on the same seeds: "eval_averaged/*" records beside "eval/*" (episodes.csv keeps
  /// the evaluation of the actor itself). Training is unchanged by it. Refused when the agent's
  /// evaluated policy is already the averaged actor (evaluated_actor "averaged").
  bool eval_averaged = false;
  /// For an agent whose evaluated policy is its averaged actor (evaluated_actor "averaged"): also
  /// evaluate the actor it trains at every evaluation, on the same seeds: "eval_actor/*" records
  /// beside "eval/*" (episodes.csv keeps the protocol's evaluation). Refused for other agents.
  bool eval_actor = false;
  long long checkpoint_every = 10000;  ///< env steps between checkpoints
  /// Also keep the agent of every evaluation as checkpoints/eval_N (never pruned; ~50 MB each for
  /// the small world model), so that a lost evaluation can be traced and probed afterwards.
  bool keep_eval_checkpoints = false;
  long long log_every = 1000;        ///< env steps between metrics.jsonl records
  std::string device = "cpu";        ///< cpu | cuda
  cosim::EnvOptions env;             ///< backend, LiDAR options
  bool progress = true;              ///< print progress lines

  /// The field list (core/options_yaml.h) of what a run stores in the `train:` section of its
  /// config.yaml and `--resume` reads back (the scenario as an absolute path; density "auto" =
  /// the scenario's own).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("agent", o.agent);
    v("scenario", o.scenario);
    v("steps", o.steps);
    v("seed", o.seed);
    v("density", o.density);
    v("eval_every", o.eval_every);
    v("eval_episodes", o.eval_episodes);
    v("eval_stochastic", o.eval_stochastic);
    v("eval_averaged", o.eval_averaged);
    v("eval_actor", o.eval_actor);
    v("checkpoint_every", o.checkpoint_every);
    v("keep_eval_checkpoints", o.keep_eval_checkpoints);
    v("log_every", o.log_every);
    v("device", o.device);
    v("backend", o.env.backend);
  }
};

/// What a finished (or interrupted) run reached.
struct TrainResult {
  long long env_steps = 0;
  long long episodes = 0;
  long long updates = 0;
  long long skipped_updates = 0;  ///< updates skipped for a non-finite loss or action
  bool interrupted = false;       ///< stopped by SIGINT/SIGTERM (a checkpoint was written)
  double last_eval_return = 0.0;
  double last_eval_success = 0.0;
};

/// Runs `lidarad train`. Throws InputError for bad input before anything is written.
TrainResult run_train(const TrainOptions& options);

}  // namespace lidarad::apps
