// lidarad: the command-line program (eval, train, scenarios, import).

#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>
#ifdef LIDARAD_WITH_MODEL
#include "model/process_settings.h"
#endif

#include "apps/eval.h"
#include "apps/scenarios_cmd.h"
#ifdef LIDARAD_WITH_MODEL
#include "apps/train.h"
#endif
#include "core/blas_threads.h"
#include "core/error.h"

namespace {

// SUMO reads --seed as a 32-bit int: larger seeds (or negative ones, which an unsigned option
// would wrap) are refused at the command line.
constexpr long long kMaxSeed = 2147483647;

// CLI11 checks with plain messages ("--episodes: must be an integer >= 1, got 0").
CLI::Validator integer_at_least(long long min) {
  return CLI::Validator(
      [min](std::string& text) {
        long long v = 0;
        if (CLI::detail::lexical_cast(text, v) && v >= min) return std::string();
        return "must be an integer >= " + std::to_string(min) + ", got " + text;
      },
      "INT>=" + std::to_string(min));
}

CLI::Validator non_negative_number() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0.0;
        if (CLI::detail::lexical_cast(text, v) && v >= 0.0) return std::string();
        return "must be a number >= 0, got " + text;
      },
      "NUM>=0");
}

void add_env_options(CLI::App* cmd, lidarad::cosim::EnvOptions* env, std::string* backend) {
  cmd->add_option("--backend", *backend, "SUMO coupling: libsumo (in process) or traci (a sumo server)")
      ->check(CLI::IsMember({"libsumo", "traci"}))
      ->capture_default_str();
  cmd->add_flag("--gui", env->gui, "run sumo-gui (implies --backend traci)");
  cmd->add_option("--attach", env->attach_port, "attach to a SUMO server already listening on PORT (TraCI)")
      ->check(CLI::Range(1, 65535));
  cmd->add_option("--port", env->server_port, "TraCI port for the server lidarad starts (0 = a free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cmd->add_option("--sumo-binary", env->sumo_binary, "SUMO server binary for TraCI (default: sumo / sumo-gui on PATH)");
  cmd->add_option("--lidar-noise", env->lidar.gaussian_noise, "std of Gaussian noise on LiDAR readings (normalised)")
      ->check(non_negative_number())
      ->capture_default_str();
  cmd->add_option("--lidar-dropout", env->lidar.dropout_prob, "probability that a LiDAR reading drops to 0")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  // SUMO looks for its data (XML schemas, type maps) under SUMO_HOME
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  CLI::App app{"lidarad: LIDAR-AD world-model agents and baselines on a SUMO + ODE driving co-simulation"};
  app.require_subcommand(1);

  lidarad::apps::EvalOptions eval;
  std::string eval_backend = "libsumo";
  uint64_t eval_seed = 0;
  double eval_density = -1.0;
  auto* ev = app.add_subcommand("eval", "evaluate a policy (idm-mobil, random, or a --checkpoint) on a scenario");
  ev->add_option("--policy", eval.policy, "idm-mobil | random (with --checkpoint: ignored or the agent name, checked)")->capture_default_str();
  ev->add_option("--scenario", eval.scenario, "scenario YAML file (see docs/scenarios.md)")->required();
  ev->add_option("--episodes", eval.episodes, "number of episodes (default: one per evaluation seed of the scenario)")
      ->check(integer_at_least(1));
  auto* seed_opt = ev->add_option("--seed", eval_seed, "first episode seed (then +1); default: the scenario's evaluation seeds")
      ->check(CLI::Range(0LL, kMaxSeed));
  auto* density_opt = ev->add_option("--density", eval_density, "traffic density in [0, 1] (overrides the scenario)");
  ev->add_option("--map-cache", eval.map_cache,
                 "compiled procedural maps kept in memory (0 = none: flat memory when every episode has a new seed)")
      ->check(integer_at_least(0))
      ->capture_default_str();
  ev->add_option("--out", eval.out, "run directory for config.yaml, episodes.csv, summary.json (e.g. runs/NAME)");
  ev->add_option("--checkpoint", eval.checkpoint, "evaluate a trained agent: a run directory (latest checkpoint) or runs/NAME/checkpoints/step_N");
  ev->add_flag("--stochastic", eval.stochastic, "with --checkpoint: sample the exploring policy instead of its mode (diagnostic)");
  ev->add_flag("--averaged-actor", eval.averaged_actor,
               "with --checkpoint: act with the agent's averaged actor (world models trained with actor_average_rate > 0)");
  ev->add_flag("--actor", eval.actor,
               "with --checkpoint: act with the actor the agent trains, where its recipe evaluates the averaged actor "
               "(evaluated_actor: averaged)");
  ev->add_option("--trace", eval.trace, "write a per-step trace CSV (ego pose, speed, action, reward, RC, LIDAR-AD's residual du, obs 0-18) to FILE");
  ev->add_option("--video", eval.video,
                 "write a bird's-eye-view MP4 of the episodes to FILE (roads, route, traffic, ego, LiDAR, HUD; 10 fps)");
  ev->add_option("--video-size", eval.video_size, "frame width and height of --video, pixels")
      ->check(integer_at_least(64))
      ->capture_default_str();
  ev->add_option("--trace-obs", eval.trace_obs,
                 "write every observation (reset and each step, all entries, float32-exact) as CSV to FILE");
  ev->add_option("--trace-traffic", eval.trace_traffic,
                 "write the background vehicles the env sees after each step (pose, speed, size) as CSV to FILE");
  ev->add_option("--trace-latent", eval.trace_latent,
                 "with a world-model checkpoint: write the latent state h_t the policy reads at each step as CSV to FILE");
  ev->add_option("--trace-saliency", eval.trace_saliency,
                 "with a world-model or SAC checkpoint: write each step's pose, observation and policy saliency "
                 "|d action / d obs| as CSV to FILE");
  add_env_options(ev, &eval.env, &eval_backend);

#ifdef LIDARAD_WITH_MODEL
  lidarad::apps::TrainOptions train;
  std::string train_backend = "libsumo";
  double train_density = -1.0;
  auto* tr = app.add_subcommand("train", "train an agent on a scenario (evaluates, logs and checkpoints as it goes)");
  tr->add_option("--agent", train.agent, "agent: sac | ppo | dreamerv3 | r2dreamer | lidar-ad | lidar-ad-no-*");
  tr->add_option("--scenario", train.scenario, "scenario YAML file");
  auto* tr_steps = tr->add_option("--steps", train.steps, "env steps to train for (with --resume: the new total)")
                       ->check(integer_at_least(1))
                       ->capture_default_str();
  tr->add_option("--seed", train.seed, "seed of the agent, the training-seed sampler and torch")
      ->check(CLI::Range(0LL, kMaxSeed))
      ->capture_default_str();
  tr->add_option("--out", train.out, "run directory (runs/NAME): config.yaml, metrics.jsonl, episodes.csv, checkpoints/");
  tr->add_option("--resume", train.resume,
                 "continue the run in this directory from its latest checkpoint, with its own settings (only --steps may be given beside it)");
  tr->add_option("--config", train.agent_config, "YAML file with the agent's options (unknown keys are errors)");
  auto* tr_density = tr->add_option("--density", train_density, "traffic density in [0, 1] (overrides the scenario)");
  tr->add_option("--eval-every", train.eval_every, "env steps between evaluations (0 = only at the end)")
      ->check(integer_at_least(0))
      ->capture_default_str();
  tr->add_flag("--eval-stochastic", train.eval_stochastic,
               "also evaluate the exploring (stochastic) policy at every evaluation (diagnostic, eval_stochastic/* in metrics.jsonl)");
  tr->add_flag("--eval-averaged", train.eval_averaged,
               "also evaluate the averaged actor (actor_average_rate > 0) at every evaluation (eval_averaged/* in metrics.jsonl)");
  tr->add_flag("--eval-actor", train.eval_actor,
               "where the evaluation acts with the averaged actor (evaluated_actor: averaged), also evaluate the actor "
               "itself at every evaluation (eval_actor/* in metrics.jsonl)");
  tr->add_option("--eval-episodes", train.eval_episodes, "episodes per evaluation (the scenario's first eval seeds)")
      ->check(integer_at_least(1))
      ->capture_default_str();
  tr->add_option("--checkpoint-every", train.checkpoint_every, "env steps between checkpoints")
      ->check(integer_at_least(1))
      ->capture_default_str();
  tr->add_flag("--keep-eval-checkpoints", train.keep_eval_checkpoints,
               "also keep the agent of every evaluation as checkpoints/eval_N (never pruned; for eval --checkpoint and the probes)");
  tr->add_option("--log-every", train.log_every, "env steps between metrics.jsonl records and progress lines")
      ->check(integer_at_least(1))
      ->capture_default_str();
  tr->add_option("--device", train.device, "cpu | cuda")->capture_default_str();
  add_env_options(tr, &train.env, &train_backend);
#endif
  int threads = 1;
  app.add_option("--threads", threads,
                 "LibTorch intra-op threads (default 1: the env is single-threaded and two pools fighting over "
                 "2 cores cost more than they give; see docs/training.md)")
      ->check(integer_at_least(1))
      ->capture_default_str();

  auto* sc = app.add_subcommand("scenarios", "list scenario files, show one, or build (and cache) its nets");
  sc->require_subcommand(1);
  std::string sc_dir = std::string(LIDARAD_SOURCE_DIR) + "/scenarios";
  auto* sc_list = sc->add_subcommand("list", "list the scenario files of a folder");
  sc_list->add_option("dir", sc_dir, "folder of scenario YAML files")->capture_default_str();
  std::string sc_file;
  std::vector<uint64_t> sc_seeds = {0};
  auto* sc_show = sc->add_subcommand("show", "print a scenario and the maps it compiles to for some seeds");
  sc_show->add_option("file", sc_file, "scenario YAML file")->required();
  sc_show->add_option("--seeds", sc_seeds, "seeds to describe")->check(CLI::Range(0LL, kMaxSeed))->capture_default_str();
  auto* sc_build = sc->add_subcommand("build", "build (and cache) a scenario's nets for some seeds");
  sc_build->add_option("file", sc_file, "scenario YAML file")->required();
  sc_build->add_option("--seeds", sc_seeds, "seeds to build")->check(CLI::Range(0LL, kMaxSeed))->capture_default_str();

  lidarad::apps::ImportCommand imp;
  auto* im = lidarad::apps::add_import_command(&app, &imp);

  CLI11_PARSE(app, argc, argv);
  try {
    // process-wide settings, once, before any agent or env exists (model/process_settings.h)
#ifdef LIDARAD_WITH_MODEL
    lidarad::model::ProcessSettings process;
    process.threads = threads;
    lidarad::model::apply_process_settings(process);
#else
    lidarad::set_openblas_threads(threads);
#endif
    if (ev->parsed()) {
      if (*seed_opt) eval.seed = eval_seed;
      if (*density_opt) eval.density = eval_density;
      eval.env.backend = lidarad::cosim::parse_backend_kind(eval_backend);
      if (eval.env.gui || eval.env.attach_port > 0) eval.env.backend = lidarad::cosim::BackendKind::kTraci;
      lidarad::apps::run_eval(eval);
    }
    if (sc_list->parsed()) return lidarad::apps::scenarios_list(sc_dir);
    if (sc_show->parsed()) return lidarad::apps::scenarios_show(sc_file, sc_seeds);
    if (sc_build->parsed()) return lidarad::apps::scenarios_build(sc_file, sc_seeds);
    if (im->parsed()) return lidarad::apps::run_import(imp);
#ifdef LIDARAD_WITH_MODEL
    if (tr->parsed()) {
      if (*tr_density) train.density = train_density;
      train.steps_given = tr_steps->count() > 0;
      train.env.backend = lidarad::cosim::parse_backend_kind(train_backend);
      if (train.env.gui || train.env.attach_port > 0) train.env.backend = lidarad::cosim::BackendKind::kTraci;
      if (train.resume.empty() && (train.agent.empty() || train.scenario.empty()))
        throw lidarad::InputError("train needs --agent and --scenario (or --resume RUN_DIR)");
      if (!train.resume.empty()) {
        // a resumed run takes every setting from its config.yaml: an option given beside --resume
        // would be ignored, so it is refused
        std::string given;
        for (const auto* opt : tr->get_options()) {
          const std::string name = opt->get_name();
          if (opt->count() > 0 && name != "--resume" && name != "--steps" && name != "--help")
            given += (given.empty() ? "" : ", ") + name;
        }
        if (!given.empty())
          throw lidarad::InputError("train --resume takes the run's settings from RUN_DIR/config.yaml; only --steps "
                                    "may be given with it (got " + given + ")");
      }
      const auto r = lidarad::apps::run_train(train);
      if (r.interrupted) return 130;
    }
#endif
  } catch (const lidarad::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const lidarad::BackendError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
