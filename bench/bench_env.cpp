// Env throughput, side by side in one run: env steps/s with the IDM+MOBIL driver and with random
// actions, and SUMO's own step rate on the same net and traffic without the ego module (no ODE,
// LiDAR, localisation, reward), and their ratio. Reset time is excluded from every rate (as in
// MetaDrive's profile script); resets are timed separately.
//   bench_env [--scenario FILE] [--density D] [--steps N] [--repeats R] [--backend libsumo|traci]
//   bench_env --traffic-counts N [--scenario FILE] [--density D]
//       instead: the background cars placed at reset on seeds 0..N-1, per seed and block, against
//       MetaDrive's formula (placement `blocks`), and the mean
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "apps/policy.h"
#include "apps/scenario_loader.h"
#include "cosim/driving_env.h"

using namespace lidarad;
using Clock = std::chrono::steady_clock;

namespace {

struct Rate {
  double steps_per_s = 0.0;
  double resets_per_s = 0.0;
};

Rate run_policy(cosim::DrivingEnv& env, apps::Policy& policy, long steps, uint64_t seed0) {
  double step_time = 0.0, reset_time = 0.0;
  long done = 0, resets = 0;
  uint64_t seed = seed0;
  while (done < steps) {
    auto t0 = Clock::now();
    auto obs = env.reset(seed++);
    reset_time += std::chrono::duration<double>(Clock::now() - t0).count();
    ++resets;
    policy.begin_episode(env);
    auto t1 = Clock::now();
    while (done < steps) {
      auto r = env.step(policy.act(env, obs));
      ++done;
      obs = std::move(r.obs);
      if (r.terminated || r.truncated) break;
    }
    step_time += std::chrono::duration<double>(Clock::now() - t1).count();
  }
  return {done / step_time, resets / reset_time};
}

double run_sumo_only(cosim::DrivingEnv& env, long steps, uint64_t seed) {
  // the same net and traffic: reset inserts it; then the ego leaves SUMO and only SUMO steps,
  // with the same respawns that keep the density
  env.reset(seed);
  auto t0 = Clock::now();
  for (long k = 0; k < steps; ++k) env.step_traffic_only();
  return steps / std::chrono::duration<double>(Clock::now() - t0).count();
}

int traffic_counts(cosim::DrivingEnv& env, int seeds) {
  double placed_sum = 0.0, formula_sum = 0.0;
  std::printf("seed  blocks  cars at reset  MetaDrive formula  per block (cars/formula)\n");
  for (int s = 0; s < seeds; ++s) {
    env.reset(static_cast<uint64_t>(s));
    const auto& sc = env.scenario();
    std::string blocks, per_block;
    for (const auto& b : sc.traffic_blocks) blocks += b.type;
    for (const auto& b : env.spawner().blocks())
      per_block += " " + std::string(1, sc.traffic_blocks[static_cast<size_t>(b.block)].type) + " " +
                   std::to_string(b.handles.size()) + "/" + std::to_string(b.metadrive_count);
    const int placed = env.traffic().background_count();
    const int formula = env.spawner().metadrive_count();
    std::printf("%4d  %-6s  %13d  %17d %s\n", s, blocks.empty() ? "-" : blocks.c_str(), placed, formula, per_block.c_str());
    placed_sum += placed;
    formula_sum += formula;
  }
  std::printf("mean  %21.1f  %17.1f\n", placed_sum / seeds, formula_sum / seeds);
  return 0;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  std::string scenario = std::string(LIDARAD_SOURCE_DIR) + "/scenarios/roundabout_net.yaml";
  double density = 0.2;
  long steps = 5000;
  int repeats = 5;
  std::string backend = "libsumo";
  int count_seeds = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--scenario") scenario = argv[i + 1];
    else if (k == "--density") density = std::stod(argv[i + 1]);
    else if (k == "--steps") steps = std::stol(argv[i + 1]);
    else if (k == "--repeats") repeats = std::stoi(argv[i + 1]);
    else if (k == "--backend") backend = argv[i + 1];
    else if (k == "--traffic-counts") count_seeds = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  auto spec = apps::load_spec(scenario, density);
  cosim::EnvOptions o;
  o.backend = cosim::parse_backend_kind(backend);
  cosim::DrivingEnv env(apps::make_provider(spec), o);
  if (count_seeds > 0) return traffic_counts(env, count_seeds);
  std::vector<double> idm, rnd, sumo, idm_reset, ratio_idm, ratio_rnd;
  for (int r = 0; r < repeats; ++r) {
    apps::IdmMobilPolicy idm_policy;
    apps::RandomPolicy random_policy(static_cast<uint64_t>(r));
    const Rate a = run_policy(env, idm_policy, steps, 1000 + 100 * r);
    const Rate b = run_policy(env, random_policy, steps, 5000 + 100 * r);
    const double s = run_sumo_only(env, steps, 9000 + r);
    idm.push_back(a.steps_per_s);
    idm_reset.push_back(a.resets_per_s);
    rnd.push_back(b.steps_per_s);
    sumo.push_back(s);
    ratio_idm.push_back(a.steps_per_s / s);
    ratio_rnd.push_back(b.steps_per_s / s);
    std::printf("repeat %d: idm-mobil %.0f steps/s, random %.0f steps/s, SUMO alone %.0f steps/s, resets %.1f/s\n", r,
                a.steps_per_s, b.steps_per_s, s, a.resets_per_s);
  }
  std::printf("\n%s, density %.2f, %s, %ld steps x %d repeats (medians)\n", spec.name.c_str(), density, backend.c_str(), steps, repeats);
  std::printf("  env steps/s, idm-mobil driver : %8.0f\n", median(idm));
  std::printf("  env steps/s, random actions   : %8.0f\n", median(rnd));
  std::printf("  SUMO steps/s, no ego module   : %8.0f\n", median(sumo));
  std::printf("  ratio env/SUMO (idm-mobil)    : %8.2f   (target >= 0.5)\n", median(ratio_idm));
  std::printf("  ratio env/SUMO (random)       : %8.2f\n", median(ratio_rnd));
  std::printf("  resets/s                      : %8.1f\n", median(idm_reset));
  const auto& pr = env.profile();
  const double n = static_cast<double>(std::max(1LL, pr.steps));
  std::printf("  per env step (all runs): physics %.1f us, SUMO %.1f us, sensors+obs %.1f us, task %.1f us\n",
              1e6 * pr.physics / n, 1e6 * pr.traffic / n, 1e6 * pr.sensors / n, 1e6 * pr.task / n);
  return 0;
}
