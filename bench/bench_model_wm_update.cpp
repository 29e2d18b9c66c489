// Times one world-model agent update (world-model part, imagination, actor-critic, backward,
// optimiser) at a given size, and policy act() latency at batch 1.
//
// Usage: bench_model_wm_update [--method dreamerv3|r2dreamer|lidar-ad|lidar-ad-no-*] [--deter 512] [--hidden 256]
//        [--units 256] [--classes 16] [--batch 16] [--length 64] [--horizon 15] [--repeats 5]
//        [--act-repeats 2000] [--threads N] [--blas-threads N] [--profile trace.json] [--linear dnnl|torch]
// Run with OMP_NUM_THREADS / OPENBLAS_NUM_THREADS set deliberately; the program prints them.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <torch/csrc/autograd/profiler_legacy.h>

#include "bench/bench_support.h"
#include "model/lidar_ad_agent.h"
#include "model/process_settings.h"
#include "model/wm_agent.h"

namespace {

using lidarad::bench::env_or;
using lidarad::bench::median;

// CPU seconds used by the whole process (all threads): on a shared machine this is a steadier
// figure than wall time for single-threaded runs
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  using lidarad::model::wm::WorldModelAgent;
  using lidarad::model::wm::WorldModelOptions;
  CLI::App app("world-model update benchmark");
  WorldModelOptions o;
  int repeats = 5, act_repeats = 2000, threads = 0, blas_threads = 0;
  std::string profile, linear_backend = "dnnl";
  std::string method = "dreamerv3";
  app.add_option("--method", method, "dreamerv3, r2dreamer, or a LIDAR-AD method (default LidarAdOptions)");
  app.add_option("--deter", o.deter, "GRU size");
  app.add_option("--hidden", o.hidden, "RSSM hidden width");
  app.add_option("--units", o.units, "MLP width");
  app.add_option("--classes", o.classes, "classes per latent (32 latents)");
  app.add_option("--batch", o.batch, "sequences per update");
  app.add_option("--length", o.length, "sequence length");
  app.add_option("--horizon", o.horizon, "imagination horizon");
  app.add_option("--actor-grad", o.actor_grad, "reinforce or dynamics (pathwise through the imagined rollout)");
  app.add_flag("--critic-context", o.critic_context, "the critic also sees context(a_{t-1}) (u_{t-1} for residual actions)");
  app.add_option("--repeats", repeats, "timed updates (after one warm-up)");
  app.add_option("--act-repeats", act_repeats, "timed act() calls");
  app.add_option("--threads", threads, "torch::set_num_threads (0: leave LibTorch's default)");
  app.add_option("--profile", profile, "write a chrome trace of one extra update to this file");
  app.add_option("--blas-threads", blas_threads,
                 "openblas_set_num_threads (0: as lidarad: 1 with --linear dnnl, else --threads)");
  app.add_option("--linear", linear_backend, "linear layers through dnnl (oneDNN sgemm) or torch (OpenBLAS)")
      ->check(CLI::IsMember({"dnnl", "torch"}));
  CLI11_PARSE(app, argc, argv);
  lidarad::model::wm::set_dnnl_linear(linear_backend == "dnnl");
  // as `lidarad` does at program start (denormals flushed, malloc tuned)
  lidarad::model::ProcessSettings process;
  process.threads = threads > 0 ? threads : torch::get_num_threads();
  process.blas_threads = blas_threads;
  lidarad::model::apply_process_settings(process);
  o.size = "bench";
  o.replay_capacity = std::max<int64_t>(o.batch * o.length * 2, 4096);

  const auto spec = lidarad::ObservationSpec::metadrive(240);
  std::unique_ptr<WorldModelAgent> agent_ptr;
  if (lidarad::model::is_lidar_ad_method(method)) {
    agent_ptr = lidarad::model::make_lidar_ad_agent(method, spec, o, lidarad::model::LidarAdOptions{});
  } else {
    o.method = method;
    agent_ptr = std::make_unique<WorldModelAgent>(spec, o);
  }
  WorldModelAgent& agent = *agent_ptr;
  // fill the replay with a random-policy stream
  agent.begin_episode();
  lidarad::bench::RandomStream stream(agent, spec.dim());
  for (int64_t i = 0; i < o.batch * o.length + o.length; ++i) stream.step();

  std::printf("env: OMP_NUM_THREADS=%s OPENBLAS_NUM_THREADS=%s OPENBLAS_CORETYPE=%s OMP_WAIT_POLICY=%s; "
              "torch threads %d; --blas-threads %d; linear layers: %s\n",
              env_or("OMP_NUM_THREADS"), env_or("OPENBLAS_NUM_THREADS"), env_or("OPENBLAS_CORETYPE"),
              env_or("OMP_WAIT_POLICY"), torch::get_num_threads(), blas_threads,
              lidarad::model::wm::dnnl_linear() ? "oneDNN sgemm" : "LibTorch (OpenBLAS)");
  std::printf("size: method %s deter %lld hidden %lld units %lld stoch %lld x classes %lld, batch %lld x length %lld, "
              "horizon %lld, actor_grad %s, critic_context %d\n",
              method.c_str(), static_cast<long long>(o.deter), static_cast<long long>(o.hidden),
              static_cast<long long>(o.units), static_cast<long long>(o.stoch), static_cast<long long>(o.classes),
              static_cast<long long>(o.batch), static_cast<long long>(o.length), static_cast<long long>(o.horizon),
              o.actor_grad.c_str(), o.critic_context ? 1 : 0);
  int64_t params = 0;
  for (const auto& p : agent.nets()->parameters()) params += p.numel();
  std::printf("parameters: %.3f M\n", static_cast<double>(params) / 1e6);

  std::vector<double> wm, im, ac, bw, op, total, sample, cpu;
  for (int i = 0; i <= repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto batch = agent.replay().sample(o.batch, o.length, agent.device());
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = process_cpu_seconds();
    agent.train_step(batch);
    const double c2 = process_cpu_seconds();
    const auto t2 = std::chrono::steady_clock::now();
    if (i == 0) continue;  // warm-up
    const auto& t = agent.last_timings();
    sample.push_back(std::chrono::duration<double>(t1 - t0).count());
    wm.push_back(t.world_model_forward);
    im.push_back(t.imagination);
    ac.push_back(t.actor_critic);
    bw.push_back(t.backward);
    op.push_back(t.optimizer);
    total.push_back(std::chrono::duration<double>(t2 - t0).count());
    cpu.push_back(c2 - c1);
  }
  std::printf("update medians over %d (s): sample %.4f | wm forward %.4f | imagination %.4f | actor-critic forward "
              "%.4f | backward %.4f | optimizer %.4f | total %.4f | process CPU %.4f\n",
              repeats, median(sample), median(wm), median(im), median(ac), median(bw), median(op), median(total),
              median(cpu));

  if (!profile.empty()) {
    auto batch = agent.replay().sample(o.batch, o.length, agent.device());
    torch::autograd::profiler::RecordProfile guard(profile);
    agent.train_step(batch);
  }

  // act latency at batch 1
  std::vector<double> lat, lat_cpu;
  agent.begin_episode();
  const auto o1 = stream.random_obs();
  for (int i = 0; i < act_repeats + 50; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_seconds();
    agent.act(o1, true);
    const double c1 = process_cpu_seconds();
    const auto t1 = std::chrono::steady_clock::now();
    if (i >= 50) {
      lat.push_back(std::chrono::duration<double>(t1 - t0).count());
      lat_cpu.push_back(c1 - c0);
    }
  }
  std::printf("act() batch 1 median over %d: %.3f ms wall, %.3f ms process CPU (wall p90 %.3f ms)\n", act_repeats,
              1e3 * median(lat), 1e3 * median(lat_cpu),
              1e3 * [&] {
                auto v = lat;
                std::sort(v.begin(), v.end());
                return v[static_cast<size_t>(0.9 * (v.size() - 1))];
              }());
  return 0;
}
