// lidarad: the command-line program (eval, train, scenarios, import).
#include <cstdio>
#include <cstdlib>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/eval.h"
#include "cosim/error.h"

namespace {

void add_env_options(CLI::App* cmd, lidarad::cosim::EnvOptions* env, std::string* backend) {
  cmd->add_option("--backend", *backend, "SUMO coupling: libsumo (in process) or traci (a sumo server)")
      ->check(CLI::IsMember({"libsumo", "traci"}))
      ->capture_default_str();
  cmd->add_flag("--gui", env->gui, "run sumo-gui (implies --backend traci)");
  cmd->add_option("--attach", env->attach_port, "attach to a SUMO server already listening on PORT (TraCI)");
  cmd->add_option("--port", env->server_port, "TraCI port for the server lidarad starts (0 = a free port)")
      ->capture_default_str();
  cmd->add_option("--sumo-binary", env->sumo_binary, "SUMO server binary for TraCI (default: sumo / sumo-gui on PATH)");
  cmd->add_option("--lidar-noise", env->lidar.gaussian_noise, "std of Gaussian noise on LiDAR readings (normalised)")
      ->capture_default_str();
  cmd->add_option("--lidar-dropout", env->lidar.dropout_prob, "probability that a LiDAR reading drops to 0")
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
  ev->add_option("--policy", eval.policy, "idm-mobil | random (or the agent name with --checkpoint)")->capture_default_str();
  ev->add_option("--scenario", eval.scenario, "scenario YAML file (see docs/scenarios.md)")->required();
  ev->add_option("--episodes", eval.episodes, "number of episodes (default: one per evaluation seed of the scenario)");
  auto* seed_opt = ev->add_option("--seed", eval_seed, "first episode seed (then +1); default: the scenario's evaluation seeds");
  auto* density_opt = ev->add_option("--density", eval_density, "traffic density in [0, 1] (overrides the scenario)");
  ev->add_option("--out", eval.out, "run directory for config.yaml, episodes.csv, summary.json (e.g. runs/NAME)");
  ev->add_option("--checkpoint", eval.checkpoint, "evaluate the trained agent in this checkpoint directory");
  add_env_options(ev, &eval.env, &eval_backend);

  CLI11_PARSE(app, argc, argv);
  try {
    if (ev->parsed()) {
      if (*seed_opt) eval.seed = eval_seed;
      if (*density_opt) eval.density = eval_density;
      eval.env.backend = lidarad::cosim::parse_backend_kind(eval_backend);
      if (eval.env.gui || eval.env.attach_port > 0) eval.env.backend = lidarad::cosim::BackendKind::kTraci;
      lidarad::apps::run_eval(eval);
    }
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
