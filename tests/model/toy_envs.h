// Tiny continuous-control problems for the model-free agent tests (no SUMO, no LiDAR).
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "core/action.h"
#include "core/observation_spec.h"
#include "model/agent.h"

namespace lidarad::model::testing {

/// A 1-D point mass that should be driven to x = 0 and held there.
///
/// State: position x (m) and velocity v (m/s); observation [x, v]. Action.acc in [-1, 1] is the
/// acceleration in units of `accel` (m/s^2); Action.steer is ignored. Semi-implicit Euler with
/// step dt (s). Reward per step -|x| after the step; episodes start at x ~ U[-1, 1], v = 0 and are
/// truncated after `horizon` steps (never terminated). Reference returns (50 steps, 200 episodes,
/// python simulation): uniform random actions about -50, zero action about -24, a tuned PD
/// controller about -2.6.
struct PointMass1D {
  double dt = 0.1;      ///< s
  double accel = 2.0;   ///< m/s^2 at |acc| = 1
  int horizon = 50;     ///< steps per episode

  double x = 0.0;  ///< m
  double v = 0.0;  ///< m/s
  int t = 0;       ///< steps taken in this episode

  struct StepResult {
    std::vector<float> obs;
    double reward = 0.0;
    bool terminated = false;
    bool truncated = false;
  };

  /// The observation layout: one group "state" of 2 values, the default 2-D action.
  static ObservationSpec spec() {
    ObservationSpec s;
    s.groups = {{"state", 0, 2}};
    return s;
  }

  std::vector<float> observation() const { return {static_cast<float>(x), static_cast<float>(v)}; }

  std::vector<float> reset(std::mt19937_64& rng) {
    x = std::uniform_real_distribution<double>(-1.0, 1.0)(rng);
    v = 0.0;
    t = 0;
    return observation();
  }

  StepResult step(const Action& a) {
    const double u = std::clamp(a.acc, -1.0, 1.0);
    v += accel * u * dt;
    x += v * dt;
    ++t;
    StepResult r;
    r.obs = observation();
    r.reward = -std::abs(x);
    r.truncated = t >= horizon;
    return r;
  }
};

/// Runs `env_steps` training steps of `agent` on the point mass (act -> step -> observe -> update).
inline void train_point_mass(Agent& agent, int env_steps, uint64_t env_seed) {
  PointMass1D env;
  std::mt19937_64 rng(env_seed);
  std::vector<float> obs = env.reset(rng);
  agent.begin_episode();
  for (int i = 0; i < env_steps; ++i) {
    const ActOutput out = agent.act(obs, true);
    PointMass1D::StepResult s = env.step(out.action);
    Transition tr;
    tr.obs = std::move(obs);
    tr.act = out;
    tr.reward = s.reward;
    tr.next_obs = std::move(s.obs);
    tr.terminated = s.terminated;
    tr.truncated = s.truncated;
    agent.observe(tr);
    agent.update();
    if (s.terminated || s.truncated) {
      obs = env.reset(rng);
      agent.begin_episode();
    } else {
      obs = tr.next_obs;
    }
  }
}

/// Mean undiscounted return of the deterministic policy (explore = false) over `episodes` episodes.
inline double evaluate_point_mass(Agent& agent, int episodes, uint64_t env_seed) {
  PointMass1D env;
  std::mt19937_64 rng(env_seed);
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    std::vector<float> obs = env.reset(rng);
    agent.begin_episode();
    for (;;) {
      PointMass1D::StepResult s = env.step(agent.act(obs, false).action);
      total += s.reward;
      if (s.terminated || s.truncated) break;
      obs = std::move(s.obs);
    }
  }
  return total / episodes;
}

}  // namespace lidarad::model::testing
