// Times SAC's gradient step (critic, actor, temperature, Polyak) on a replay of random
// transitions, as lidarad's SAC runs it, and prints updates per second; the peer figure is
// ../shared/peer-bench/sac_update_bench.py (a CleanRL-shaped PyTorch SAC on the same CPU).
//
// Usage: bench_model_sac_update [--updates 300] [--rounds 5] [--batch 256] [--threads N] [--blas-threads N]
//        [--compute-dtype float32|bfloat16] [--profile trace.json]
// Each round times --updates gradient steps after the warm-up; the program prints every round and
// the median. Run with OMP_NUM_THREADS / OPENBLAS_NUM_THREADS / OPENBLAS_CORETYPE set deliberately;
// it prints them.

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <torch/csrc/autograd/profiler_legacy.h>

#include "bench/bench_support.h"
#include "model/process_settings.h"
#include "model/sac.h"

using lidarad::bench::env_or;
using lidarad::bench::median;

int main(int argc, char** argv) {
  CLI::App app("SAC gradient-step benchmark");
  lidarad::model::SacOptions o;
  int updates = 300, rounds = 5, threads = 1, blas_threads = 0;
  std::string profile;
  app.add_option("--updates", updates, "gradient steps per timed round")->check(CLI::PositiveNumber);
  app.add_option("--rounds", rounds, "timed rounds (after one warm-up round of 20 steps)")->check(CLI::PositiveNumber);
  app.add_option("--batch", o.batch_size, "transitions per gradient step");
  app.add_option("--compute-dtype", o.compute_dtype, "dtype of the networks' matrix products (SacOptions::compute_dtype)")
      ->check(CLI::IsMember({"float32", "bfloat16"}));
  app.add_option("--threads", threads, "LibTorch intra-op threads (torch::set_num_threads)")->check(CLI::PositiveNumber);
  app.add_option("--blas-threads", blas_threads, "OpenBLAS threads (0: as --threads, as lidarad does)");
  app.add_option("--profile", profile, "write a chrome trace of 20 extra gradient steps to this file");
  CLI11_PARSE(app, argc, argv);
  lidarad::model::ProcessSettings process;  // as `lidarad` sets them at program start
  process.threads = threads;
  process.blas_threads = blas_threads;
  lidarad::model::apply_process_settings(process);

  const auto spec = lidarad::ObservationSpec::metadrive(240);
  o.warmup_steps = o.batch_size;
  o.seed = 1;
  lidarad::model::SacAgent agent(spec, o);
  lidarad::bench::RandomStream stream(agent, spec.dim());
  // one step() + update() is one gradient step once the warm-up is over
  auto step = [&] {
    stream.step();
    return agent.update().num_updates;
  };
  for (int64_t k = 0; k < o.batch_size + 20; ++k) step();

  std::printf("env: OMP_NUM_THREADS=%s OPENBLAS_NUM_THREADS=%s OPENBLAS_CORETYPE=%s OMP_WAIT_POLICY=%s; "
              "torch threads %d; --blas-threads %d\n",
              env_or("OMP_NUM_THREADS"), env_or("OPENBLAS_NUM_THREADS"), env_or("OPENBLAS_CORETYPE"),
              env_or("OMP_WAIT_POLICY"), torch::get_num_threads(), blas_threads);
  std::printf("size: hidden %lld x %zu, batch %lld, obs %d, action %d; compute dtype %s\n",
              static_cast<long long>(o.hidden_sizes.front()), o.hidden_sizes.size(),
              static_cast<long long>(o.batch_size), spec.dim(), spec.action_dim, o.compute_dtype.c_str());
  std::vector<double> rates;
  for (int r = 0; r < rounds; ++r) {
    int64_t done = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < updates; ++k) done += step();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(static_cast<double>(done) / s);
    std::printf("round %d: %lld gradient steps in %.3f s = %.1f updates/s (with act and observe)\n", r + 1,
                static_cast<long long>(done), s, rates.back());
  }
  std::printf("median: %.1f updates/s over %d rounds\n", median(rates), rounds);
  if (!profile.empty()) {
    torch::autograd::profiler::RecordProfile guard(profile);
    for (int k = 0; k < 20; ++k) step();
  }
  return 0;
}
