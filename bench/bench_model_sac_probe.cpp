// What a trained SAC critic believes along its own deterministic episode. For a SAC checkpoint and
// one scenario seed it drives one episode with the deterministic policy tanh(mean) and prints, at
// every --every-th step t: speed, the policy's action (acc, steer) and the mean of its stochastic
// action E[tanh(u)] (u ~ N(mean, std), 256 draws) and its entropy H (nats, the squashed density's,
// estimated from the same draws), the soft critic min(Q1, Q2)(o_t, a) for the
// policy's action and for each --acc value with the policy's steering, and G_t, the real
// discounted return (the agent's gamma) of the rest of the episode from a_t on. A critic that
// ranks throttles the way the env rewards them prefers a high throttle on an empty straight road;
// docs/learning-runs.md ("Session 24") uses it to read why SAC's deterministic policy slows down.
//
//   bench_model_sac_probe --checkpoint runs/NAME[/checkpoints/step_N] [--scenario FILE]
//       [--seed 10000] [--every 5] [--acc -1,-0.5,0,0.5,1]
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <torch/torch.h>

#include "bench/probe_support.h"
#include "cosim/driving_env.h"
#include "model/sac.h"

namespace {

/// What the command line asks for (see main's options).
struct SacProbeArgs {
  std::string run_dir, scenario;
  uint64_t seed = 10000;
  int every = 5;
  std::vector<double> accs{-1.0, -0.5, 0.0, 0.5, 1.0};
};

/// One step of the episode: what the policy saw and did, and what it received after.
struct ProbeStep {
  std::vector<float> obs;  ///< o_t, ObservationSpec::metadrive() entries
  lidarad::Action action;  ///< a_t = tanh(mean(o_t)), the deterministic action
  double speed_kmh = 0.0;  ///< ego speed at o_t, km/h
  double reward = 0.0;     ///< r_{t+1}, received for a_t
};

int run_sac_probe(const SacProbeArgs& args) {
  const auto run = lidarad::bench::load_probed_run(args.run_dir, args.scenario);
  auto* agent = dynamic_cast<lidarad::model::SacAgent*>(run.agent.get());
  if (!agent) {
    std::fprintf(stderr, "%s: '%s' is not a SAC run\n", args.run_dir.c_str(), run.agent_name.c_str());
    return 2;
  }
  const auto& spec = run.spec;
  const auto& opt = agent->options();
  lidarad::cosim::DrivingEnv env(lidarad::apps::make_provider(spec), lidarad::cosim::EnvOptions{});

  std::vector<ProbeStep> ep;
  auto obs = env.reset(args.seed);
  std::string end = "horizon";
  for (;;) {
    ProbeStep s;
    s.obs = obs;
    s.action = agent->act(obs, false).action;
    s.speed_kmh = env.state().ego_speed * 3.6;
    const auto r = env.step(s.action);
    s.reward = r.reward;
    ep.push_back(s);
    obs = r.obs;
    if (r.terminated || r.truncated) {
      if (r.terminated) end = lidarad::cosim::to_string(r.info.reason);
      break;
    }
  }
  // G_t = r_{t+1} + gamma G_{t+1}: the real discounted return from o_t on with the policy's actions
  std::vector<double> to_go(ep.size() + 1, 0.0);
  for (size_t t = ep.size(); t-- > 0;) to_go[t] = ep[t].reward + opt.gamma * to_go[t + 1];

  std::printf("%s (%s), scenario %s seed %llu: %zu steps, ended by %s; gamma %.3f, alpha %.4f\n", args.run_dir.c_str(),
              run.ref.checkpoint.c_str(), spec.name.c_str(), static_cast<unsigned long long>(args.seed), ep.size(),
              end.c_str(), opt.gamma, agent->alpha());
  std::printf("%5s %6s %7s %7s %7s %7s %6s | %8s", "t", "km/h", "acc", "steer", "E[acc]", "E[str]", "H", "Q(pi)");
  for (double a : args.accs) std::printf("  Q(a=%+.1f)", a);
  std::printf(" | %8s\n", "G_t");

  torch::NoGradGuard no_grad;
  torch::manual_seed(args.seed);  // the policy draws below: the same printout for the same arguments
  const int64_t obs_dim = static_cast<int64_t>(ep.front().obs.size());
  const auto q_min = [&](const torch::Tensor& x, double acc, double steer) {
    const auto a = torch::tensor({static_cast<float>(acc), static_cast<float>(steer)}).reshape({1, 2});
    const auto in = torch::cat({x, a}, 1);
    return torch::min(agent->q1()->forward(in), agent->q2()->forward(in)).item<double>();
  };
  for (size_t t = 0; t < ep.size(); t += static_cast<size_t>(args.every)) {
    const auto& s = ep[t];
    const auto x = torch::from_blob(const_cast<float*>(s.obs.data()), {1, obs_dim}, torch::kFloat32).clone();
    // the stochastic policy at o_t: the mean of its action and its entropy -E[log pi(a|o_t)] (nats,
    // the squashed density) over 256 draws
    const auto g = agent->policy(x);
    const auto mean = g.mean.expand({256, 2}), log_std = g.log_std.expand({256, 2});
    const auto u = mean + torch::exp(log_std) * torch::randn({256, 2});
    const auto draws = torch::tanh(u).mean(0);
    const double entropy = -lidarad::model::squashed_gaussian_log_prob(mean, log_std, u).mean().item<double>();
    std::printf("%5zu %6.1f %7.3f %7.3f %7.3f %7.3f %6.2f | %8.2f", t, s.speed_kmh, s.action.acc, s.action.steer,
                draws[0].item<double>(), draws[1].item<double>(), entropy, q_min(x, s.action.acc, s.action.steer));
    for (double a : args.accs) std::printf("  %9.2f", q_min(x, a, s.action.steer));
    std::printf(" | %8.2f\n", to_go[t]);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"a SAC critic's values along its deterministic episode, beside the real discounted return"};
  SacProbeArgs a;
  app.add_option("--checkpoint", a.run_dir, "run directory written by `lidarad train --agent sac` (its latest checkpoint) or one of its checkpoints/step_N folders")->required();
  app.add_option("--scenario", a.scenario, "scenario YAML (default: the run's own)");
  app.add_option("--seed", a.seed, "scenario seed of the episode")->capture_default_str();
  app.add_option("--every", a.every, "print every N-th step")->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--acc", a.accs, "throttles (normalised, [-1, 1]) whose Q is printed beside the policy's")
      ->delimiter(',')->capture_default_str();
  return lidarad::bench::probe_main(app, argc, argv, "bench_model_sac_probe", [&] { return run_sac_probe(a); });
}
