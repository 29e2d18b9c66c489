// Helpers shared by the benchmark programs: the median of timings, the environment variables a
// figure depends on, and a random-transition stream that fills an agent's replay.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include "model/agent.h"

namespace lidarad::bench {

/// Median of `v` (the mean of the two middle values for an even count); `v` must not be empty.
inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The value of environment variable `name`, or "(unset)".
inline const char* env_or(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "(unset)";
}

/// Feeds an agent transitions of uniform [0, 1) observations and rewards with its own (explored)
/// actions; an episode ends every 500 steps. Not a task: a replay of the right shapes for timing.
class RandomStream {
 public:
  RandomStream(model::Agent& agent, int obs_dim, uint32_t seed = 1) : agent_(agent), dim_(obs_dim), rng_(seed) {
    obs_ = random_obs();
  }

  /// One act() + observe() step (begin_episode() after a terminal one).
  void step() {
    model::Transition tr;
    tr.obs = obs_;
    tr.act = agent_.act(obs_, true);
    tr.next_obs = random_obs();
    tr.reward = u_(rng_);
    tr.terminated = (++steps_) % 500 == 0;
    agent_.observe(tr);
    obs_ = tr.next_obs;
    if (tr.terminated) agent_.begin_episode();
  }

  /// A fresh uniform [0, 1) observation, [obs_dim].
  std::vector<float> random_obs() {
    std::vector<float> v(static_cast<size_t>(dim_));
    for (auto& x : v) x = u_(rng_);
    return v;
  }

 private:
  model::Agent& agent_;
  int dim_;
  std::mt19937 rng_;
  std::uniform_real_distribution<float> u_{0.0f, 1.0f};
  std::vector<float> obs_;
  int64_t steps_ = 0;
};

}  // namespace lidarad::bench
