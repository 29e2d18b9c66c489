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
//
// With --along H it instead drives one episode with the agent's deterministic policy and prints,
// for every step t, the real reward r_t and termination beside what the model predicts from its
// posterior of o_t (reward, P(continue)), and the imagined return and P(alive) over the next H
// steps when the model is given the actions the policy really took (open loop from o_t) beside
// the real return of those steps. It shows whether the model sees a crash coming. The last two
// columns set the critic's value V(s_t) (with critic_context: V(s_t, u_{t-1})) beside G_t, the real
// discounted return to go (gamma of the agent) of the rest of the episode: where V far exceeds G
// near the goal, reaching the goal looks like a loss to the actor.
#include <cmath>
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

#include "bench/probe_support.h"
#include "cosim/driving_env.h"
#include "model/lidar_ad_rawm.h"
#include "model/model_free_util.h"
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

/// What the command line asks for (see main's options).
struct ProbeArgs {
  std::string run_dir, scenario;
  uint64_t seed = 10000;
  int warmup = 0, steps = 30, along = 0;
  std::vector<std::string> probes;
};

int run_probe(const ProbeArgs& args) {
  const auto& [run_dir, scenario, seed, warmup, steps, along, probes] = args;
  const auto run = lidarad::bench::load_probed_run(run_dir, scenario);
  const auto& config = run.config;
  const auto& name = run.agent_name;
  const auto& spec = run.spec;
  const auto& ref = run.ref;
  auto* agent = dynamic_cast<lidarad::model::wm::WorldModelAgent*>(run.agent.get());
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
              ref.checkpoint.c_str(), spec.name.c_str(), static_cast<unsigned long long>(seed), warmup, steps);
  std::printf("%-12s %12s %10s %-12s %14s %14s\n", "probe", "real return", "real steps", "real end", "imagined ret",
              "imagined alive");
  torch::NoGradGuard no_grad;
  const double gamma = agent->options().gamma;
  // predicted reward and P(continue) (the continue head predicts gamma * P(continue)) of a state
  const auto heads = [&](const lidarad::model::wm::RssmState& state) {
    const auto feat = nets->rssm->feat(state);
    const double reward = twohot.mean(nets->reward(feat)).item<double>();
    const double alive = std::min(1.0, torch::sigmoid(nets->cont(feat)).item<double>() / gamma);
    return std::pair<double, double>{reward, alive};
  };
  const auto action_tensor = [](const Action& a) {
    return torch::tensor({static_cast<float>(a.acc), static_cast<float>(a.steer)}).reshape({1, 2});
  };
  if (along > 0) {
    struct Step {
      lidarad::model::wm::RssmState state;  // posterior of o_t
      Action action;                         // a_t, chosen at o_t
      double reward = 0.0;                   // r_t, received on arriving at o_t
      std::string end = "none";              // termination at o_t
      std::vector<float> obs;                // o_t
    };
    std::vector<Step> ep;
    auto obs = env.reset(seed);
    agent->begin_episode();
    double reward = 0.0;
    std::string end = "none";
    for (;;) {
      Step s;
      s.action = agent->act(obs, false).action;
      s.state = agent->policy_state();
      s.reward = reward;
      s.end = end;
      s.obs = obs;
      ep.push_back(s);
      if (end != "none") break;
      const auto r = env.step(s.action);
      obs = r.obs;
      reward = r.reward;
      if (r.terminated || r.truncated) end = r.terminated ? lidarad::cosim::to_string(r.info.reason) : "horizon";
    }
    std::printf("%4s %7s %7s %7s %6s %6s | %8s %8s %-12s | %8s %8s | %9s %9s %9s | %8s %8s\n", "t", "obs0", "obs1", "obs2",
                "acc", "steer", "r_t", "r_pred", "end_t", "P(cont)", "", "real_H", "imag_H", "P(alive)", "V", "G");
    // G_t = sum_k gamma^k r_{t+1+k}: the real discounted return after o_t
    std::vector<double> to_go(ep.size(), 0.0);
    for (size_t t = ep.size() - 1; t-- > 0;) to_go[t] = ep[t + 1].reward + gamma * to_go[t + 1];
    for (size_t t = 0; t < ep.size(); ++t) {
      const auto [r_pred, cont] = heads(ep[t].state);
      double real_h = 0.0, imag_h = 0.0, alive_h = 1.0;
      auto state = ep[t].state;
      // a_{t-1}, the zero action at the episode's start (as begin_episode() sets it)
      const auto action_before = action_tensor(t > 0 ? ep[t - 1].action : Action{});
      auto prev = action_before;
      for (size_t k = t; k < std::min(ep.size() - 1, t + static_cast<size_t>(along)); ++k) {
        real_h += ep[k + 1].reward;
        const auto a = action_tensor(ep[k].action);
        state = nets->rssm->imagine_step(state, nets->transition->embed(a, lidarad::model::rawm_derived_residual(a, prev, eps)), false);
        const auto [r_k, alive_k] = heads(state);
        imag_h += alive_h * r_k;
        alive_h *= alive_k;
        prev = a;
      }
      const auto critic_in = agent->critic_input(nets->rssm->feat(ep[t].state), action_before);
      const double value = twohot.mean(nets->critic(critic_in)).item<double>();
      std::printf("%4zu %7.4f %7.4f %7.4f %6.3f %6.3f | %8.4f %8.4f %-12s | %8.3f %8s | %9.3f %9.3f %9.3f | %8.2f %8.2f\n", t,
                  ep[t].obs[0], ep[t].obs[1], ep[t].obs[2], ep[t].action.acc, ep[t].action.steer, ep[t].reward, r_pred,
                  ep[t].end.c_str(), cont, "", real_h, imag_h, alive_h, value, to_go[t]);
    }
    return 0;
  }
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
    const auto a = action_tensor(probe);
    auto prev = action_tensor(last);
    for (int k = 0; k < steps; ++k) {
      const auto du = lidarad::model::rawm_derived_residual(a, prev, eps);
      state = nets->rssm->imagine_step(state, nets->transition->embed(a, du), false);
      const auto [reward, alive] = heads(state);
      r.imagined_return += r.imagined_alive * reward;
      r.imagined_alive *= alive;
      prev = a;
    }
    std::printf("%-12s %12.3f %10d %-12s %14.3f %14.3f\n", text.c_str(), r.real_return, r.real_steps,
                r.real_end.c_str(), r.imagined_return, r.imagined_alive);
  }
  return 0;
}

int main(int argc, char** argv) {
  CLI::App app{"compare a world model's imagined returns with the env's for fixed action sequences"};
  ProbeArgs a;
  a.probes = {"1,0", "0.5,0", "0,0", "-1,0", "0.5,0.5", "0.5,-0.5"};
  app.add_option("--checkpoint", a.run_dir, "run directory written by `lidarad train` (its latest checkpoint) or one of its checkpoints/step_N folders")->required();
  app.add_option("--scenario", a.scenario, "scenario YAML (default: the run's own)");
  app.add_option("--seed", a.seed, "scenario seed of the episode")->capture_default_str();
  app.add_option("--warmup", a.warmup, "steps the agent's deterministic policy drives first")->capture_default_str();
  app.add_option("--steps", a.steps, "steps each probe action is held")->capture_default_str();
  app.add_option("--probe", a.probes, "held actions ACC,STEER (normalised, [-1, 1])")->capture_default_str();
  app.add_option("--along", a.along, "instead of probes: follow the policy's own episode, imagining H steps ahead of each step");
  return lidarad::bench::probe_main(app, argc, argv, "bench_model_wm_probe", [&] { return run_probe(a); });
}
