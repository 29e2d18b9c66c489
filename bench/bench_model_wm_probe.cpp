// What a trained world model predicts against what the env does, for fixed action sequences from
// the same start. For a DreamerV3 / R2-Dreamer / LIDAR-AD checkpoint and one scenario seed: the
// agent's deterministic policy drives --warmup steps; from there each probe action [acc, steer] is
// held for --steps steps (a) in the env and (b) in imagination from the agent's posterior state
// (prior steps, no observations). Printed per probe: the real return and when the episode ended,
// the imagined return (sum of predicted rewards, each weighted by the predicted probability of
// still being alive), and that probability at the end. A model that is right ranks the probes as
// the env does; docs/learning-runs.md uses it to read why an agent stands or leaves the road.
//
//   bench_model_wm_probe --checkpoint runs/NAME [--scenario FILE] [--seed 10000] [--warmup 0]
//       [--steps 30] [--probe ACC,STEER ...]
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/scenario_loader.h"
#include "cosim/driving_env.h"
#include "model/lidar_ad_rawm.h"
#include "model/model_free_util.h"
#include "model/process_settings.h"
#include "model/wm_agent.h"

namespace fs = std::filesystem;
using lidarad::Action;

namespace {

struct ProbeResult {
  double real_return = 0.0;
  int real_steps = 0;             ///< steps until the episode ended (or --steps)
  std::string real_end = "none";  ///< termination reason, "none" when it ran all steps
  double imagined_return = 0.0;   ///< sum_k P(alive before k) * predicted reward k
  double imagined_alive = 1.0;    ///< predicted P(alive) after the last step (continue head, discount removed)
};

Action parse_probe(const std::string& text) {
  std::istringstream in(text);
  Action a;
  char comma = 0;
  if (!(in >> a.acc >> comma >> a.steer) || comma != ',') throw CLI::ValidationError("--probe", "expected ACC,STEER, got '" + text + "'");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compare a world model's imagined returns with the env's for fixed action sequences"};
  std::string run_dir, scenario;
  uint64_t seed = 10000;
  int warmup = 0, steps = 30;
  std::vector<std::string> probes = {"1,0", "0.5,0", "0,0", "-1,0", "0.5,0.5", "0.5,-0.5"};
  app.add_option("--checkpoint", run_dir, "run directory written by `lidarad train` (its latest checkpoint)")->required();
  app.add_option("--scenario", scenario, "scenario YAML (default: the run's own)");
  app.add_option("--seed", seed, "scenario seed of the episode")->capture_default_str();
  app.add_option("--warmup", warmup, "steps the agent's deterministic policy drives first")->capture_default_str();
  app.add_option("--steps", steps, "steps each probe action is held")->capture_default_str();
  app.add_option("--probe", probes, "held actions ACC,STEER (normalised, [-1, 1])")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  lidarad::model::apply_process_settings(lidarad::model::ProcessSettings{});

  const YAML::Node config = YAML::LoadFile((fs::path(run_dir) / "config.yaml").string());
  std::ifstream latest(fs::path(run_dir) / "checkpoints" / "latest");
  std::string ck;
  if (!(latest >> ck)) {
    std::fprintf(stderr, "%s: no complete checkpoint\n", run_dir.c_str());
    return 2;
  }
  const auto name = config["train"]["agent"].as<std::string>();
  if (scenario.empty()) scenario = config["train"]["scenario"].as<std::string>();
  std::optional<double> density;
  if (config["scenario"]["density"]) density = config["scenario"]["density"].as<double>();
  const auto spec = lidarad::apps::load_spec(scenario, density);
  auto agent_ptr = lidarad::apps::make_agent(name, lidarad::ObservationSpec::metadrive(), config["agent"],
                                             config["train"]["seed"].as<uint64_t>(), "cpu");
  agent_ptr->load((fs::path(run_dir) / "checkpoints" / ck / "agent").string());
  auto* agent = dynamic_cast<lidarad::model::wm::WorldModelAgent*>(agent_ptr.get());
  if (!agent) {
    std::fprintf(stderr, "%s: '%s' is not a world-model agent\n", run_dir.c_str(), name.c_str());
    return 2;
  }
  // LIDAR-AD's transition input also takes the latent residual du = atanh(a_t) - atanh(a_{t-1})
  const double eps = config["agent"]["lidar_ad"] ? config["agent"]["lidar_ad"]["rawm"]["eps"].as<double>(0.02) : 0.02;
  auto& nets = agent->nets();
  lidarad::model::wm::TwoHot twohot;
  lidarad::cosim::DrivingEnv env(lidarad::apps::make_provider(spec), lidarad::cosim::EnvOptions{});

  std::printf("%s (%s, %s), scenario %s seed %llu, warm-up %d, held %d steps\n", run_dir.c_str(), name.c_str(),
              ck.c_str(), spec.name.c_str(), static_cast<unsigned long long>(seed), warmup, steps);
  std::printf("%-12s %12s %10s %-12s %14s %14s\n", "probe", "real return", "real steps", "real end", "imagined ret",
              "imagined alive");
  torch::NoGradGuard no_grad;
  for (const auto& text : probes) {
    const Action probe = parse_probe(text);
    ProbeResult r;
    // the same start for every probe: reset, then the agent's own deterministic warm-up
    auto obs = env.reset(seed);
    agent->begin_episode();
    Action last{};
    bool ended = false;
    for (int k = 0; k < warmup && !ended; ++k) {
      last = agent->act(obs, false).action;
      const auto s = env.step(last);
      obs = s.obs;
      ended = s.terminated || s.truncated;
    }
    if (ended) {
      std::printf("%-12s the episode ended during the warm-up\n", text.c_str());
      continue;
    }
    // the posterior of the current observation (act() also picks an action, unused here)
    agent->act(obs, false);
    auto state = agent->policy_state();
    // (a) the env
    for (int k = 0; k < steps; ++k) {
      const auto s = env.step(probe);
      r.real_return += s.reward;
      r.real_steps = k + 1;
      if (s.terminated || s.truncated) {
        r.real_end = s.terminated ? lidarad::cosim::to_string(s.info.reason) : "horizon";
        break;
      }
    }
    // (b) imagination with the same held action
    const auto a = torch::tensor({static_cast<float>(probe.acc), static_cast<float>(probe.steer)}).reshape({1, 2});
    auto prev = torch::tensor({static_cast<float>(last.acc), static_cast<float>(last.steer)}).reshape({1, 2});
    const double gamma = agent->options().gamma;
    for (int k = 0; k < steps; ++k) {
      const auto du = lidarad::model::rawm_derived_residual(a, prev, eps);
      state = nets->rssm->imagine_step(state, nets->transition->embed(a, du), false);
      const auto feat = nets->rssm->feat(state);
      const double reward = twohot.mean(nets->reward(feat)).item<double>();
      // the continue head predicts gamma * P(continue) (DreamerV3's discounted continue target)
      const double alive = std::min(1.0, torch::sigmoid(nets->cont(feat)).item<double>() / gamma);
      r.imagined_return += r.imagined_alive * reward;
      r.imagined_alive *= alive;
      prev = a;
    }
    std::printf("%-12s %12.3f %10d %-12s %14.3f %14.3f\n", text.c_str(), r.real_return, r.real_steps,
                r.real_end.c_str(), r.imagined_return, r.imagined_alive);
  }
  return 0;
}
