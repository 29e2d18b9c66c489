// Tests model/ppo.cpp: GAE and clipped-loss formulas on hand-computed values, the rollout
// schedule, unclipped action storage, checkpoints and learning a 1-D point mass.
#include "model/ppo.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>

#include "tests/model/toy_envs.h"

namespace lidarad::model {
namespace {

using testing::PointMass1D;

PpoOptions small_options() {
  PpoOptions o;
  o.hidden_sizes = {16, 16};
  o.rollout_length = 32;
  o.num_epochs = 2;
  o.minibatch_size = 8;
  o.seed = 5;
  return o;
}

TEST(ComputeGae, MatchesHandComputedRecursion) {
  // gamma 0.9, lambda 0.8: deltas 1 + 0.9 v' - v = 0.86, 0.87, 0.88;
  // A2 = 0.88, A1 = 0.87 + 0.72 * 0.88 = 1.5036, A0 = 0.86 + 0.72 * 1.5036 = 1.942592
  const GaeResult g = compute_gae({1, 1, 1}, {0.5, 0.4, 0.3}, {0.4, 0.3, 0.2}, {false, false, false},
                                  {false, false, false}, 0.9, 0.8);
  ASSERT_EQ(g.advantages.size(), 3u);
  EXPECT_NEAR(g.advantages[2], 0.88, 1e-12);
  EXPECT_NEAR(g.advantages[1], 1.5036, 1e-12);
  EXPECT_NEAR(g.advantages[0], 1.942592, 1e-12);
  EXPECT_NEAR(g.returns[0], 1.942592 + 0.5, 1e-12);
  EXPECT_NEAR(g.returns[2], 0.88 + 0.3, 1e-12);
}

TEST(ComputeGae, TerminationStopsBootstrapTruncationBootstrapsFromNextObs) {
  // step 1 ends an episode; step 2 belongs to the next one
  const std::vector<double> r{1, 1, 1}, v{0.5, 0.4, 0.3}, nv{0.4, 0.3, 0.2};
  const GaeResult term = compute_gae(r, v, nv, {false, true, false}, {false, false, false}, 0.9, 0.8);
  // terminated: delta1 = 1 - 0.4 = 0.6, no recursion into step 2
  EXPECT_NEAR(term.advantages[1], 0.6, 1e-12);
  EXPECT_NEAR(term.advantages[0], 0.86 + 0.72 * 0.6, 1e-12);
  EXPECT_NEAR(term.advantages[2], 0.88, 1e-12);
  const GaeResult trunc = compute_gae(r, v, nv, {false, false, false}, {false, true, false}, 0.9, 0.8);
  // truncated: delta1 = 1 + 0.9 * 0.3 - 0.4 = 0.87 (bootstrapped), still no recursion into step 2
  EXPECT_NEAR(trunc.advantages[1], 0.87, 1e-12);
  EXPECT_NEAR(trunc.advantages[0], 0.86 + 0.72 * 0.87, 1e-12);
  EXPECT_THROW(compute_gae(r, v, {0.1}, {false, false, false}, {false, false, false}, 0.9, 0.8),
               std::invalid_argument);
}

TEST(PpoClipLoss, MatchesHandComputedValuesAndBlocksClippedGradients) {
  // ratios 1.5, 0.5, 1.5, 0.5, 1.1 with advantages +1, +1, -1, -1, +2 and eps 0.2:
  // min terms 1.2, 0.5, -1.5, -0.8, 2.2 -> loss -mean = -0.32
  const auto old_lp = torch::zeros({5});
  auto lp = torch::log(torch::tensor({1.5, 0.5, 1.5, 0.5, 1.1})).set_requires_grad(true);
  const auto adv = torch::tensor({1.0, 1.0, -1.0, -1.0, 2.0});
  const auto loss = ppo_clip_loss(lp, old_lp, adv, 0.2);
  EXPECT_NEAR(loss.item<double>(), -0.32, 1e-6);
  loss.backward();
  // clipped branch active (ratio above 1+eps with A > 0, below 1-eps with A < 0): zero gradient
  EXPECT_EQ(lp.grad()[0].item<double>(), 0.0);
  EXPECT_EQ(lp.grad()[3].item<double>(), 0.0);
  // unclipped branch: d(-rho A / 5) / d logp = -rho A / 5
  EXPECT_NEAR(lp.grad()[1].item<double>(), -0.5 / 5.0, 1e-6);
  EXPECT_NEAR(lp.grad()[2].item<double>(), 1.5 / 5.0, 1e-6);
  EXPECT_NEAR(lp.grad()[4].item<double>(), -2.2 / 5.0, 1e-6);
  EXPECT_NEAR(ppo_clip_fraction(lp, old_lp, 0.2), 0.8, 1e-9);
}

TEST(PpoClipLoss, ApproxKlAndGaussianPieces) {
  // k3 estimator for rho = 2: (2 - 1) - log 2
  EXPECT_NEAR(ppo_approx_kl(torch::tensor({std::log(2.0)}), torch::zeros({1})), 1.0 - std::log(2.0), 1e-6);
  // N(1; 0, e^2) per component: -0.5 / e^2 - 1 - 0.5 log 2 pi; two components
  const double comp = -0.5 / std::exp(2.0) - 1.0 - 0.5 * std::log(2.0 * M_PI);
  EXPECT_NEAR(gaussian_log_prob(torch::zeros({1, 2}), torch::ones({2}), torch::ones({1, 2})).item<double>(), 2 * comp,
              1e-5);
  EXPECT_NEAR(gaussian_entropy(torch::zeros({2})).item<double>(), 2 * (0.5 + 0.5 * std::log(2 * M_PI)), 1e-6);
  const auto n = normalize_advantages(torch::tensor({1.0, 2.0, 3.0}));
  EXPECT_NEAR(n[0].item<double>(), -1.0, 1e-6);
  EXPECT_NEAR(n[2].item<double>(), 1.0, 1e-6);
}

TEST(PpoOptions, YamlRoundTripAndUnknownKey) {
  PpoOptions o = small_options();
  o.entropy_coef = 0.01;
  const PpoOptions back = PpoOptions::from_yaml(YAML::Load(YAML::Dump(o.to_yaml())));
  EXPECT_EQ(back.hidden_sizes, o.hidden_sizes);
  EXPECT_EQ(back.rollout_length, 32);
  EXPECT_EQ(back.minibatch_size, 8);
  EXPECT_DOUBLE_EQ(back.entropy_coef, 0.01);
  EXPECT_EQ(back.seed, 5u);
  const PpoOptions d = PpoOptions::from_yaml(YAML::Node());
  EXPECT_EQ(d.rollout_length, 2048);
  EXPECT_DOUBLE_EQ(d.clip_range, 0.2);
  try {
    PpoOptions::from_yaml(YAML::Load("clip: 0.3"));
    FAIL() << "unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'clip'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(PpoOptions::from_yaml(YAML::Load("minibatch_size: 1")), std::invalid_argument);
}

TEST(PpoAgent, StoresUnclippedSampleAndClipsAction) {
  PpoOptions o = small_options();
  o.init_log_std = 1.0;  // sigma e: many samples fall outside [-1, 1]
  PpoAgent agent(PointMass1D::spec(), o);
  const std::vector<float> obs{0.2f, 0.0f};
  int outside = 0;
  for (int i = 0; i < 50; ++i) {
    const ActOutput a = agent.act(obs, true);
    EXPECT_EQ(a.action.acc, std::clamp(a.raw[0], -1.0, 1.0));
    EXPECT_EQ(a.action.steer, std::clamp(a.raw[1], -1.0, 1.0));
    EXPECT_EQ(a.residual[0], 0.0);
    outside += std::abs(a.raw[0]) > 1.0;
  }
  EXPECT_GT(outside, 5);
  // the deterministic action is the mean, which orthogonal init (gain 0.01) keeps near zero
  const ActOutput m1 = agent.act(obs, false);
  EXPECT_EQ(m1.raw, agent.act(obs, false).raw);
  EXPECT_LT(std::abs(m1.raw[0]), 0.1);
}

TEST(PpoAgent, UpdatesOnlyWhenRolloutIsFull) {
  PpoOptions o = small_options();
  o.minibatch_size = 10;  // 32 = 10 + 10 + 10 + 2: four minibatches per epoch
  PpoAgent agent(PointMass1D::spec(), o);
  PointMass1D env;
  std::mt19937_64 rng(1);
  std::vector<float> obs = env.reset(rng);
  for (int i = 0; i < 31; ++i) {
    const ActOutput a = agent.act(obs, true);
    const auto s = env.step(a.action);
    agent.observe({obs, a, s.reward, s.obs, s.terminated, s.truncated});
    EXPECT_EQ(agent.update().num_updates, 0);
    obs = s.obs;
  }
  EXPECT_EQ(agent.rollout_size(), 31);
  // the normaliser has seen every observed o_t
  EXPECT_NEAR(agent.obs_stats().count(), 31.0, 1e-3);
  const ActOutput a = agent.act(obs, true);
  const auto s = env.step(a.action);
  agent.observe({obs, a, s.reward, s.obs, s.terminated, s.truncated});
  const UpdateResult r = agent.update();
  EXPECT_EQ(r.num_updates, 2 * 4);
  EXPECT_EQ(agent.rollout_size(), 0);
  std::map<std::string, double> m;
  for (const auto& d : r.metrics) m[d.name] = d.value;
  for (const char* key : {"ppo/policy_loss", "ppo/value_loss", "ppo/entropy", "ppo/approx_kl", "ppo/clip_fraction",
                          "ppo/grad_norm", "ppo/explained_variance", "ppo/std"})
    EXPECT_TRUE(m.count(key)) << key;
  EXPECT_GE(m["ppo/clip_fraction"], 0.0);
  EXPECT_LE(m["ppo/clip_fraction"], 1.0);
  // entropy of the initial sigma = 1 policy, 2 components
  EXPECT_NEAR(m["ppo/entropy"], 2 * (0.5 + 0.5 * std::log(2 * M_PI)), 0.05);
}

TEST(PpoAgent, NonFiniteRewardSkipsEveryStep) {
  PpoAgent agent(PointMass1D::spec(), small_options());
  const std::vector<float> obs{0.1f, 0.0f};
  for (int i = 0; i < 32; ++i) agent.observe({obs, agent.act(obs, true), std::nan(""), obs, false, false});
  const auto before = agent.log_std().detach().clone();
  const UpdateResult r = agent.update();
  EXPECT_EQ(r.num_updates, 0);
  EXPECT_EQ(r.num_skipped_nonfinite, 2 * 4);
  EXPECT_TRUE(torch::equal(agent.log_std().detach(), before));
}

TEST(PpoAgent, CheckpointRestoresActionsStatisticsAndNextUpdate) {
  const std::string dir = ::testing::TempDir() + "/ppo_ckpt_test";
  std::filesystem::remove_all(dir);
  PpoAgent a(PointMass1D::spec(), small_options());
  testing::train_point_mass(a, 32 * 3 + 20, 4);  // three updates and a partial rollout of 20
  ASSERT_EQ(a.rollout_size(), 20);
  a.save(dir);
  PpoOptions other = small_options();
  other.seed = 999;
  PpoAgent b(PointMass1D::spec(), other);
  b.load(dir);
  EXPECT_EQ(b.rollout_size(), 20);
  EXPECT_EQ(b.env_steps(), a.env_steps());
  EXPECT_EQ(b.gradient_steps(), a.gradient_steps());
  EXPECT_EQ(b.obs_stats().mean(), a.obs_stats().mean());
  EXPECT_EQ(b.obs_stats().var(), a.obs_stats().var());

  const std::vector<float> obs{0.3f, -0.1f};
  EXPECT_EQ(a.act(obs, false).raw, b.act(obs, false).raw);
  // complete the rollout identically in both, then compare the update
  PointMass1D env_a, env_b;
  std::mt19937_64 rng_a(8), rng_b(8);
  std::vector<float> oa = env_a.reset(rng_a), ob = env_b.reset(rng_b);
  for (int i = 0; i < 12; ++i) {
    const ActOutput xa = a.act(oa, true);
    const ActOutput xb = b.act(ob, true);
    ASSERT_EQ(xa.raw, xb.raw) << "step " << i;
    const auto sa = env_a.step(xa.action);
    const auto sb = env_b.step(xb.action);
    a.observe({oa, xa, sa.reward, sa.obs, sa.terminated, sa.truncated});
    b.observe({ob, xb, sb.reward, sb.obs, sb.terminated, sb.truncated});
    oa = sa.obs;
    ob = sb.obs;
  }
  const UpdateResult ra = a.update();
  const UpdateResult rb = b.update();
  ASSERT_GT(ra.num_updates, 0);
  EXPECT_EQ(ra.num_updates, rb.num_updates);
  ASSERT_EQ(ra.metrics.size(), rb.metrics.size());
  for (size_t i = 0; i < ra.metrics.size(); ++i)
    EXPECT_EQ(ra.metrics[i].value, rb.metrics[i].value) << ra.metrics[i].name;
  EXPECT_EQ(a.act(obs, false).raw, b.act(obs, false).raw);
  std::filesystem::remove_all(dir);
}

TEST(PpoAgent, LoadRejectsCorruptCheckpoint) {
  const std::string dir = ::testing::TempDir() + "/ppo_corrupt_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir + "/ppo.pt");
    f << "not a checkpoint";
  }
  PpoAgent agent(PointMass1D::spec(), small_options());
  EXPECT_THROW(agent.load(dir), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(PpoAgent, LearnsPointMass) {
  PpoOptions o;
  o.rollout_length = 512;
  o.num_epochs = 10;
  o.minibatch_size = 64;
  o.gamma = 0.95;
  o.seed = 7;
  PpoAgent agent(PointMass1D::spec(), o);
  const double before = testing::evaluate_point_mass(agent, 20, 1000);
  testing::train_point_mass(agent, 512 * 25, 11);
  const double after = testing::evaluate_point_mass(agent, 20, 1000);
  std::cout << "[ppo point mass] return before " << before << ", after " << after << "\n";
  // random actions score about -50, holding still -24, a tuned PD controller -2.6
  EXPECT_GT(after, -8.0);
}

}  // namespace
}  // namespace lidarad::model
