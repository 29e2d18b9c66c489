// Policies the evaluation loop can drive the env with: the rule-based driver, uniform random
// actions, or a trained agent (apps/agent_policy.h).
#pragma once

#include <array>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/action.h"
#include "cosim/driving_env.h"
#include "cosim/idm_mobil_driver.h"

namespace lidarad::model {
class Agent;
}

namespace lidarad::apps {

/// Chooses an action per env step. Rule-based policies may read the env's privileged state.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  /// Called after every env.reset().
  virtual void begin_episode(const cosim::DrivingEnv& env) = 0;
  /// The action for the current step given the observation `obs` ([259]).
  virtual Action act(const cosim::DrivingEnv& env, const std::vector<float>& obs) = 0;
  /// The learned agent behind the policy (for its diagnostics, model::Agent::diagnose), or
  /// nullptr for a rule-based one.
  virtual model::Agent* agent() { return nullptr; }
  /// The latent residual du of the latest act(), [acc, steer] (LIDAR-AD's RAWM,
  /// model::ActOutput::residual); zeros for policies without one.
  virtual std::array<double, 2> residual() const { return {0.0, 0.0}; }
};

/// IDM + MOBIL + Stanley (cosim::IdmMobilDriver).
class IdmMobilPolicy final : public Policy {
 public:
  explicit IdmMobilPolicy(const cosim::IdmMobilOptions& options = {}) : driver_(options) {}
  std::string name() const override { return "idm-mobil"; }
  void begin_episode(const cosim::DrivingEnv& env) override { driver_.begin_episode(env); }
  Action act(const cosim::DrivingEnv& env, const std::vector<float>&) override { return driver_.act(env); }

 private:
  cosim::IdmMobilDriver driver_;
};

/// Uniform random actions in [-1, 1]^2 from its own seeded generator.
class RandomPolicy final : public Policy {
 public:
  explicit RandomPolicy(uint64_t seed) : rng_(seed) {}
  std::string name() const override { return "random"; }
  void begin_episode(const cosim::DrivingEnv&) override {}
  Action act(const cosim::DrivingEnv&, const std::vector<float>&) override {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double acc = u(rng_);
    return Action{acc, u(rng_)};
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace lidarad::apps
