// Helpers shared by the world-model agent tests (wm_agent_test.cpp, lidar_ad_agent_test.cpp): tiny
// network sizes and a fake environment with random observations.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "model/wm_agent.h"

namespace lidarad::model::testing {

/// Options for networks small enough that an update takes milliseconds. `batch` x 8-step
/// sequences, imagination horizon 3, one update every 4 policy steps.
inline wm::WorldModelOptions tiny_wm_options(const std::string& method, int64_t batch, uint64_t seed) {
  wm::WorldModelOptions o;
  o.method = method;
  o.size = "tiny";
  o.deter = 16;
  o.hidden = 8;
  o.units = 16;
  o.stoch = 4;
  o.classes = 3;
  o.blocks = 8;
  o.encoder_layers = 2;
  o.decoder_layers = 1;
  o.actor_layers = 1;
  o.critic_layers = 1;
  o.batch = batch;
  o.length = 8;
  o.horizon = 3;
  o.train_ratio = 4;
  o.replay_capacity = 1000;
  o.seed = seed;
  return o;
}

/// `dim` values drawn uniformly from [0, 1] (plausible normalised observations).
inline std::vector<float> random_obs(std::mt19937& rng, int dim) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> o(static_cast<size_t>(dim));
  for (auto& x : o) x = u(rng);
  return o;
}

/// Runs `steps` steps of a fake environment: random observations, reward `reward_scale` times the
/// executed throttle, an episode terminated every `episode_len` steps. Calls update() after every
/// step when `train`. Returns the agent's outputs in order.
inline std::vector<ActOutput> drive_fake_env(wm::WorldModelAgent* agent, int steps, int episode_len, uint32_t seed,
                                             double reward_scale, bool train) {
  std::mt19937 rng(seed);
  const int dim = agent->spec().dim();
  std::vector<ActOutput> acts;
  auto obs = random_obs(rng, dim);
  agent->begin_episode();
  for (int i = 0; i < steps; ++i) {
    Transition tr;
    // swap, not copy-assign: GCC 12 at -O3 reports a false -Wnonnull on the inlined copy into the
    // empty vector (obs is replaced below anyway)
    tr.obs.swap(obs);
    tr.act = agent->act(tr.obs, true);
    acts.push_back(tr.act);
    tr.next_obs = random_obs(rng, dim);
    tr.reward = reward_scale * tr.act.action.acc;
    tr.terminated = (i + 1) % episode_len == 0;
    agent->observe(tr);
    if (train) agent->update();
    obs = std::vector<float>(tr.next_obs);
    if (tr.terminated) {
      agent->begin_episode();
      obs = random_obs(rng, dim);
    }
  }
  return acts;
}

}  // namespace lidarad::model::testing
