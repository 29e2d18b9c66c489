// `lidarad eval`: runs a policy for N episodes and writes runs/<name>/{config.yaml,
// episodes.csv, summary.json}.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/policy.h"
#include "cosim/driving_env.h"
#include "cosim/episode_metrics.h"

#include "apps/scenario_loader.h"

namespace lidarad::apps {

/// Everything `lidarad eval` takes.
struct EvalOptions {
  std::string policy = "idm-mobil";        ///< idm-mobil | random | a checkpoint's agent
  std::string scenario;                    ///< scenario YAML file
  int episodes = 0;                        ///< 0 = one per evaluation seed of the scenario
  std::optional<uint64_t> seed;            ///< first episode seed (then +1 each); none = the scenario's eval seeds
  std::optional<double> density;           ///< overrides the scenario's traffic density
  cosim::EnvOptions env;                   ///< backend, GUI, LiDAR options
  int map_cache = kDefaultMapCache;        ///< compiled procedural maps kept in memory (0 = none)
  std::string out;                         ///< run directory ("" = write nothing)
  std::string checkpoint;                  ///< trained agent checkpoint directory (learned policies)
  bool stochastic = false;                 ///< with a checkpoint: sample the exploring policy, not its mode (a diagnostic)
  bool averaged_actor = false;             ///< with a checkpoint: act with its averaged actor (actor_average_rate > 0)
  /// With a checkpoint whose agent evaluates its averaged actor (evaluated_actor "averaged"): act
  /// with the actor it trains instead. Without either flag the checkpoint's evaluated policy acts.
  bool actor = false;
  bool progress = true;                    ///< print a line per episode and the summary table
  /// Per-step trace CSV ("" = none): seed, step, ego pose (m, rad, world frame), speed (km/h), the
  /// executed [acc, steer], reward, route completion, lane, termination, the policy's latent
  /// residual [du_acc, du_steer] (LIDAR-AD; 0 for other policies), then the ego and
  /// navigation observation entries obs[0..18] (docs/task.md). Appended as the episodes finish.
  std::string trace;
  /// Bird's-eye-view MP4 ("" = none; apps/bev_video.h): one frame after each reset and each step,
  /// all episodes in one file, at 10 frames per second (real time), `video_size` px square.
  std::string video;
  int video_size = 720;
  /// Per-step observation CSV ("" = none): seed, step (0 = the reset observation), then all of
  /// obs[0..258] with 9 significant digits, which gives back each float32 exactly. For bit-exact
  /// comparisons (the Python binding's tests); appended as the episodes finish.
  std::string trace_obs;
  /// Per-step traffic CSV ("" = none): after each step, one row per background vehicle the env
  /// sees (within its context radius): seed, step, vehicle (the backend's insertion index, stable
  /// within an episode; -1 for one it did not insert), centre x, y (m, world frame), heading (rad,
  /// CCW from +x), speed (km/h), length and width (m). Appended as the episodes finish.
  std::string trace_traffic;
  /// Per-decision latent CSV ("" = none; world-model agents): seed, step (0 = the reset
  /// observation), then h0.. the deterministic state h_t the policy read (model::ActDiagnosis).
  std::string trace_latent;
  /// Per-decision saliency CSV ("" = none; world-model agents and SAC): seed, step, the ego pose
  /// (x_m, y_m, heading_rad), speed_kmh, the mode action [acc, steer] chosen, obs0..obs258 read and
  /// sal0..sal258, |d a / d o_i| (model::ActDiagnosis). Both appended as the episodes finish.
  std::string trace_saliency;
};

/// One step of an evaluation, as the per-step callback of evaluate() sees it.
struct EvalStep {
  uint64_t seed = 0;
  const cosim::EnvState* state = nullptr;     ///< after the step
  const cosim::StepResult* result = nullptr;  ///< the step's observation, reward, flags and info
  std::array<double, 2> residual{0.0, 0.0};  ///< the policy's latent residual du of this step's action (Policy::residual)
};

/// The result of an evaluation.
struct EvalResult {
  std::vector<cosim::EpisodeMetrics> episodes;
  cosim::EvaluationSummary summary;
  double env_steps_per_second = 0.0;  ///< env steps (policy included) per wall-clock second
};

/// The seeds an evaluation runs, in order. Throws InputError when more episodes are asked for than
/// the scenario has evaluation seeds and no --seed is given.
std::vector<uint64_t> evaluation_seeds(const cosim::ScenarioSpec& spec, int episodes, std::optional<uint64_t> seed);

/// Runs `policy` on `env` for the given seeds; calls `on_episode` after each episode, `on_step`
/// after each step and `on_reset` with each episode's first observation ([259]).
EvalResult evaluate(cosim::DrivingEnv& env, Policy& policy, const std::vector<uint64_t>& seeds,
                    const std::function<void(const cosim::EpisodeMetrics&, int index)>& on_episode = {},
                    const std::function<void(const EvalStep&)>& on_step = {},
                    const std::function<void(uint64_t seed, const std::vector<float>& obs)>& on_reset = {});

/// The header and one row of the per-step trace CSV (EvalOptions::trace).
std::string trace_csv_header();
std::string trace_csv_row(const EvalStep& step);
/// The header and the rows of one step of the traffic CSV (EvalOptions::trace_traffic).
std::string trace_traffic_csv_header();
std::string trace_traffic_csv_rows(const EvalStep& step);
/// One row of the observation CSV (EvalOptions::trace_obs): seed, step, every observation entry.
std::string trace_obs_csv_row(uint64_t seed, int step, const std::vector<float>& obs);
/// The headers of the latent and saliency CSVs (EvalOptions::trace_latent, trace_saliency).
std::string trace_latent_csv_header(int latent_dim);
std::string trace_saliency_csv_header(int obs_dim);

/// `lidarad eval`: validates every input first (nothing is written on bad input), runs, writes.
EvalResult run_eval(const EvalOptions& options);

/// episodes.csv content (header + one row per episode).
std::string episodes_csv(const std::vector<cosim::EpisodeMetrics>& episodes);
/// The summary table printed at the end ("metric  mean ± std").
std::string summary_table(const cosim::EvaluationSummary& summary);

}  // namespace lidarad::apps
