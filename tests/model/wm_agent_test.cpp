// Tests model/wm_agent.cpp: gradient routing, learning on a fixed batch, the update schedule, the
// replay layout, policy state, checkpoints and the LIDAR-AD hooks, on tiny networks.
#include "model/wm_agent.h"
#include "model/model_free_util.h"
#include "model/process_settings.h"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <random>

#include <gtest/gtest.h>

#include "tests/model/toy_envs.h"
#include "tests/model/wm_test_support.h"

namespace lidarad::model::wm {
namespace {

ObservationSpec tiny_spec() { return ObservationSpec::metadrive(5); }  // 9 + 10 + 5 = 24 values

WorldModelOptions tiny_options(const std::string& method = "dreamerv3") {
  return model::testing::tiny_wm_options(method, 2, 5);
}

using model::testing::random_obs;

// runs `steps` env steps of the fake env with episodes of `episode_len` steps
void drive(WorldModelAgent* agent, int steps, int episode_len, uint32_t seed, bool train = false) {
  model::testing::drive_fake_env(agent, steps, episode_len, seed, 1.0, train);
}

std::vector<torch::Tensor> snapshot(const std::vector<torch::Tensor>& ps) {
  std::vector<torch::Tensor> out;
  for (const auto& p : ps) out.push_back(p.detach().clone());
  return out;
}

bool unchanged(const std::vector<torch::Tensor>& ps, const std::vector<torch::Tensor>& before) {
  for (size_t i = 0; i < ps.size(); ++i)
    if (!torch::equal(ps[i].detach(), before[i])) return false;
  return true;
}

double grad_abs_sum(const std::vector<torch::Tensor>& ps) {
  double s = 0.0;
  for (const auto& p : ps)
    if (p.grad().defined()) s += p.grad().abs().sum().item<double>();
  return s;
}

TEST(WmAgent, NamesAndRepresentationLossPerMethod) {
  WorldModelAgent dv3(tiny_spec(), tiny_options("dreamerv3"));
  WorldModelAgent r2d(tiny_spec(), tiny_options("r2dreamer"));
  EXPECT_EQ(dv3.name(), "dreamerv3");
  EXPECT_EQ(r2d.name(), "r2dreamer");
  drive(&dv3, 40, 13, 1);
  drive(&r2d, 40, 13, 1);
  auto has = [](const WorldModelLosses& l, const std::string& n) {
    for (const auto& m : l.metrics)
      if (m.name == n) return true;
    return false;
  };
  const auto l1 = dv3.compute_losses(dv3.replay().sample(2, 8, torch::kCPU));
  const auto l2 = r2d.compute_losses(r2d.replay().sample(2, 8, torch::kCPU));
  EXPECT_TRUE(has(l1, "wm/rec"));
  EXPECT_FALSE(has(l1, "wm/barlow"));
  EXPECT_TRUE(has(l2, "wm/barlow"));
  EXPECT_FALSE(has(l2, "wm/rec"));
}

TEST(WmAgent, GradientRouting) {
  WorldModelAgent agent(tiny_spec(), tiny_options("r2dreamer"));
  drive(&agent, 40, 11, 2);
  const auto batch = agent.replay().sample(2, 8, torch::kCPU);
  {
    // the critic's output layer starts at zero (outscale 0), which would block every input gradient
    torch::NoGradGuard g;
    for (auto& p : agent.critic_parameters()) p.add_(0.1 * torch::randn_like(p));
  }
  const auto wm = agent.world_model_parameters();
  const auto actor = agent.actor_parameters();
  const auto critic = agent.critic_parameters();

  // actor loss: only the actor gets gradient (advantages, weights and features are detached)
  auto losses = agent.compute_losses(batch);
  agent.optimizer().zero_grad();
  losses.actor.backward({}, true);
  EXPECT_EQ(grad_abs_sum(wm), 0.0);
  EXPECT_EQ(grad_abs_sum(critic), 0.0);
  EXPECT_GT(grad_abs_sum(actor), 0.0);

  // imagination critic loss: only the critic (returns from reward/continue heads are targets)
  agent.optimizer().zero_grad();
  losses.critic.backward({}, true);
  EXPECT_EQ(grad_abs_sum(wm), 0.0);
  EXPECT_EQ(grad_abs_sum(actor), 0.0);
  EXPECT_GT(grad_abs_sum(critic), 0.0);

  // replay value loss: critic and, through the posterior features, the world model
  agent.optimizer().zero_grad();
  losses.repval.backward({}, true);
  EXPECT_GT(grad_abs_sum(critic), 0.0);
  EXPECT_GT(grad_abs_sum(agent.nets()->rssm->parameters()), 0.0);
  EXPECT_EQ(grad_abs_sum(agent.nets()->reward->parameters()), 0.0);
  EXPECT_EQ(grad_abs_sum(actor), 0.0);

  // world-model loss: no actor or critic gradient
  agent.optimizer().zero_grad();
  losses.world_model.backward({}, true);
  EXPECT_GT(grad_abs_sum(wm), 0.0);
  EXPECT_EQ(grad_abs_sum(actor), 0.0);
  EXPECT_EQ(grad_abs_sum(critic), 0.0);

  // the slow critic is never trained by gradient
  for (const auto& p : agent.slow_critic()->parameters()) EXPECT_FALSE(p.requires_grad());

  // an optimiser step on the actor loss alone leaves the world model and critic unchanged
  const auto wm_before = snapshot(wm), critic_before = snapshot(critic), actor_before = snapshot(actor);
  agent.optimizer().zero_grad();
  losses.actor.backward();
  agent.optimizer().step();
  EXPECT_TRUE(unchanged(wm, wm_before));
  EXPECT_TRUE(unchanged(critic, critic_before));
  EXPECT_FALSE(unchanged(actor, actor_before));
}

TEST(WmAgent, LambdaReturnsFollowTheRecursion) {
  // H = 2, N = 1: R_1 = r_1 + c_2 v_2; R_0 = r_0 + c_1 ((1 - l) v_1 + l R_1)
  const auto r = torch::tensor({1.0f, 2.0f}).reshape({2, 1});
  const auto c = torch::tensor({0.9f, 0.8f, 0.5f}).reshape({3, 1});
  const auto v = torch::tensor({10.0f, 20.0f, 40.0f}).reshape({3, 1});
  const auto ret = lambda_returns(r, c, v, 0.25);
  const double r1 = 2.0 + 0.5 * 40.0;
  const double r0 = 1.0 + 0.8 * (0.75 * 20.0 + 0.25 * r1);
  EXPECT_NEAR(ret[1][0].item<double>(), r1, 1e-5);
  EXPECT_NEAR(ret[0][0].item<double>(), r0, 1e-5);
}

TEST(WmAgent, PathwiseActorGradientFlowsThroughTheImaginedDynamics) {
  auto o = tiny_options("r2dreamer");
  o.actor_grad = "dynamics";
  o.entropy = 0.0;  // no entropy term: every actor gradient must come through the imagined returns
  WorldModelAgent agent(tiny_spec(), o);
  drive(&agent, 40, 11, 2);
  {
    torch::NoGradGuard g;  // zero-initialised output layers would block every input gradient
    for (auto& p : agent.critic_parameters()) p.add_(0.1 * torch::randn_like(p));
    for (auto& p : agent.nets()->reward->parameters()) p.add_(0.1 * torch::randn_like(p));
  }
  const auto batch = agent.replay().sample(2, 8, torch::kCPU);
  auto losses = agent.compute_losses(batch);
  agent.optimizer().zero_grad();
  losses.actor.backward({}, true);
  // the loss depends on the actor through the reward head, the critic and the RSSM's prior steps
  EXPECT_GT(grad_abs_sum(agent.actor_parameters()), 0.0);
  EXPECT_GT(grad_abs_sum(agent.nets()->reward->parameters()), 0.0);
  EXPECT_GT(grad_abs_sum(agent.nets()->rssm->parameters()), 0.0);
  EXPECT_GT(grad_abs_sum(agent.critic_parameters()), 0.0);

  // ... yet train_step moves the world model and critic only by their own losses: their gradients
  // equal those of world-model + critic + replay-value losses alone, on the same batch and noise
  agent.optimizer().zero_grad();
  const auto noise = agent.generator().get_state();  // train_step below draws the same noise
  WorldModelLosses ref;
  {
    GeneratorScope own_stream(agent.generator());
    ref = agent.compute_losses(batch);
  }
  (ref.world_model + ref.critic + ref.repval).backward();
  std::vector<torch::Tensor> others = agent.world_model_parameters();
  for (const auto& p : agent.critic_parameters()) others.push_back(p);
  std::vector<torch::Tensor> expected;
  for (const auto& p : others) expected.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
  agent.generator().set_state(noise);
  ASSERT_TRUE(agent.train_step(batch));
  for (size_t i = 0; i < others.size(); ++i) {
    const auto got = others[i].grad().defined() ? others[i].grad() : torch::zeros_like(others[i]);
    EXPECT_TRUE(torch::allclose(got, expected[i], 1e-5, 1e-7)) << "tensor " << i;
  }
  EXPECT_GT(grad_abs_sum(agent.actor_parameters()), 0.0);
}

// explore_hold_steps: the first exploring steps hold one uniform-random action for
// explore_hold_length steps (restarting at an episode start), then the actor samples again
TEST(WmAgent, HeldRandomExplorationHoldsEachSampleThenHandsOverToTheActor) {
  auto o = tiny_options("dreamerv3");
  o.explore_hold_steps = 30;
  o.explore_hold_length = 7;
  WorldModelAgent agent(tiny_spec(), o);
  const auto acts = model::testing::drive_fake_env(&agent, 60, 100, 5, 1.0, false);
  auto same = [&](int i, int j) {
    return acts[i].raw[0] == acts[j].raw[0] && acts[i].raw[1] == acts[j].raw[1];
  };
  for (int i = 0; i < 30; ++i) {
    if (i % 7 == 0) {
      if (i > 0) {
        EXPECT_FALSE(same(i, i - 1)) << "a new sample at step " << i;
      }
    } else {
      EXPECT_TRUE(same(i, i - 1)) << "held at step " << i;
    }
    EXPECT_LE(std::abs(acts[i].raw[0]), 1.0);
    EXPECT_LE(std::abs(acts[i].raw[1]), 1.0);
  }
  int changes = 0;  // the actor's own samples change every step
  for (int i = 31; i < 60; ++i) changes += !same(i, i - 1);
  EXPECT_EQ(changes, 29);
  // the deterministic policy is untouched
  WorldModelAgent fresh(tiny_spec(), o);
  WorldModelAgent plain(tiny_spec(), tiny_options("dreamerv3"));
  std::mt19937 rng(1);
  const auto obs = random_obs(rng, tiny_spec().dim());
  EXPECT_EQ(fresh.act(obs, false).raw, plain.act(obs, false).raw);
}

TEST(WmAgent, ReplayContextStartsSequencesFromTheStoredLatentAndPreviousAction) {
  auto o = tiny_options("r2dreamer");
  ASSERT_EQ(o.replay_context, 1);  // DreamerV3's default
  WorldModelAgent agent(tiny_spec(), o);
  drive(&agent, 60, 25, 4);
  // act() stored its posterior with every step it acted on
  auto batch = agent.replay().sample(2, 8, torch::kCPU, 1);
  ASSERT_TRUE(batch.start_deter.defined());
  // the start latent and the previous action change the posterior of the first step ...
  // every pass below draws the same noise from the agent's own stream
  const auto noise = agent.generator().get_state();
  auto posterior = [&](const ReplayBatch& b) {
    agent.generator().set_state(noise);
    GeneratorScope own_stream(agent.generator());
    return agent.compute_losses(b).posterior;
  };
  const auto with = posterior(batch);
  auto zero = batch;
  zero.start_deter = torch::zeros_like(batch.start_deter);
  zero.start_stoch = torch::zeros_like(batch.start_stoch);
  zero.prev_action = torch::zeros_like(batch.prev_action);
  const auto without = posterior(zero);
  using torch::indexing::Slice;
  for (int i = 0; i < 2; ++i) {
    if (batch.is_first[i][0].item<float>() > 0 || batch.start_valid[i].item<float>() == 0) continue;
    EXPECT_FALSE(torch::allclose(with.deter.index({i, 0}), without.deter.index({i, 0})));
  }
  // ... and a training pass writes its posterior back as the context of later windows
  agent.generator().set_state(noise);  // the same noise as `with`, so the pass computes that posterior again
  ASSERT_TRUE(agent.train_step(batch));
  for (int tries = 0; tries < 200; ++tries) {
    const auto c = agent.replay().sample(1, 2, torch::kCPU, 1);
    const int64_t ctx_slot = c.slot[0][0].item<int64_t>() - 1;
    const auto hit = (batch.slot == ctx_slot).nonzero();
    if (hit.size(0) == 0) continue;
    const auto bi = hit[0][0].item<int64_t>(), ti = hit[0][1].item<int64_t>();
    EXPECT_TRUE(torch::allclose(c.start_deter[0], with.deter.index({bi, ti}), 1e-6, 1e-6));
    return;
  }
  FAIL() << "no window started after a refreshed step";
}

TEST(WmAgent, ReplayContextZeroKeepsTheZeroStart) {
  auto o = tiny_options("r2dreamer");
  o.replay_context = 0;
  o.replay_online = false;
  WorldModelAgent agent(tiny_spec(), o);
  drive(&agent, 40, 13, 4, true);
  EXPECT_GT(agent.num_updates(), 0);
  EXPECT_EQ(agent.replay().online_pending(), 0);
  o.replay_context = 2;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(WmAgent, ActorGradOptionIsChecked) {
  auto o = tiny_options();
  o.actor_grad = "backprop";
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// the value of metric `name` in a loss result
double metric_of(const WorldModelLosses& l, const std::string& name) {
  for (const auto& m : l.metrics)
    if (m.name == name) return m.value;
  ADD_FAILURE() << "no metric " << name;
  return 0.0;
}

TEST(WmAgent, TerminalWeightScalesTheRewardAndContinueLossOfTerminalRowsOnly) {
  // agents made and driven alike (the global torch generator reseeded for each) hold the same
  // weights and generator state; one batch is scored by each
  std::vector<std::unique_ptr<WorldModelAgent>> agents;
  for (double w : {1.0, 2.0, 5.0}) {
    auto o = tiny_options();
    o.terminal_weight = w;
    torch::manual_seed(11);
    agents.push_back(std::make_unique<WorldModelAgent>(tiny_spec(), o));
    drive(agents.back().get(), 60, 7, 3);
  }
  auto batch = agents[0]->replay().sample(4, 8, torch::kCPU);
  ASSERT_GT(batch.is_terminal.sum().item<double>(), 0.0);
  std::vector<double> rew, con, dyn;
  for (auto& a : agents) {
    torch::manual_seed(23);  // compute_losses outside train_step samples from the global generator
    const auto l = a->compute_losses(batch);
    rew.push_back(metric_of(l, "wm/reward"));
    con.push_back(metric_of(l, "wm/continue"));
    dyn.push_back(metric_of(l, "wm/dyn"));
  }
  // the losses are linear in the weight: L(w) = L(1) + (w - 1) * (terminal rows' loss) / rows
  EXPECT_GT(rew[1], rew[0]);
  EXPECT_GT(con[1], con[0]);
  EXPECT_NEAR(rew[2] - rew[0], 4.0 * (rew[1] - rew[0]), 1e-4 * std::abs(rew[2]));
  EXPECT_NEAR(con[2] - con[0], 4.0 * (con[1] - con[0]), 1e-4 * std::abs(con[2]));
  EXPECT_DOUBLE_EQ(dyn[1], dyn[0]);  // the other world-model terms are untouched
  // a batch without terminal rows scores the same under every weight
  batch.is_terminal.zero_();
  torch::manual_seed(23);
  const double heavy = metric_of(agents[2]->compute_losses(batch), "wm/reward");
  torch::manual_seed(23);
  EXPECT_DOUBLE_EQ(heavy, metric_of(agents[0]->compute_losses(batch), "wm/reward"));
  auto bad = tiny_options();
  bad.terminal_weight = 0.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(WmAgent, TerminalShareSequencesTrainOnlyTheWorldModelWhenTheActorIsKeptOffThem) {
  // four agents made and trained alike (their heads start at zero output, which scores every
  // target alike): {share rows reach the actor, they do not} x {batch, the same batch with another
  // sequence 1}. Each scores one batch once (the return percentiles move with every call).
  std::vector<std::unique_ptr<WorldModelAgent>> agents;
  for (bool share_actor : {true, true, false, false}) {
    auto o = tiny_options();
    o.replay_terminal_share_actor = share_actor;
    torch::manual_seed(11);
    agents.push_back(std::make_unique<WorldModelAgent>(tiny_spec(), o));
    drive(agents.back().get(), 80, 7, 3, true);
  }
  ASSERT_GT(agents[0]->num_updates(), 0);
  auto batch = agents[0]->replay().sample(4, 8, torch::kCPU);
  batch.terminal_drawn = torch::tensor({0.f, 1.f, 0.f, 0.f});  // as if the share had drawn sequence 1
  auto other = batch;
  other.obs = batch.obs.clone();
  other.reward = batch.reward.clone();
  other.obs[1] = torch::rand(batch.obs[1].sizes());
  other.reward[1] = -5.0;
  std::vector<WorldModelLosses> l;
  for (size_t i = 0; i < agents.size(); ++i) {
    torch::manual_seed(23);  // compute_losses outside train_step samples from the global generator
    l.push_back(agents[i]->compute_losses(i % 2 == 0 ? batch : other));
  }
  // the world model sees sequence 1 either way
  EXPECT_NE(metric_of(l[0], "wm/reward"), metric_of(l[1], "wm/reward"));
  EXPECT_NE(metric_of(l[2], "wm/reward"), metric_of(l[3], "wm/reward"));
  // the actor and critic see it only when the share rows reach them
  for (const char* name : {"actor/loss", "critic/loss", "critic/repval", "returns/mean"}) {
    EXPECT_NE(metric_of(l[0], name), metric_of(l[1], name)) << name;
    EXPECT_DOUBLE_EQ(metric_of(l[2], name), metric_of(l[3], name)) << name;
  }
  // a batch whose rows all came from the share cannot leave the actor any
  auto bad = tiny_options();
  bad.batch = 2;
  bad.replay_terminal_share = 0.75;
  bad.replay_terminal_share_actor = false;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad.replay_terminal_share = 0.25;
  EXPECT_NO_THROW(bad.validate());
}

TEST(WmAgent, HorizonSurvivalComparesImaginedAndReplayedFuturesOfTheSameStarts) {
  const double g = 0.99;
  // B = 2, T = 5, H = 2: starts t = 0, 1, 2. Sequence 0 ends by termination at t = 3; sequence 1
  // is truncated at t = 2, so none of its starts counts (their futures are cut, not ended).
  auto is_terminal = torch::zeros({2, 5}), is_last = torch::zeros({2, 5});
  is_terminal[0][3] = 1.0;
  is_last[0][3] = 1.0;
  is_last[1][2] = 1.0;
  auto cont = torch::zeros({2, 10});  // column b * T + t
  cont.index_put_({torch::indexing::Slice(), 0}, torch::tensor({g, g}));              // survives: 1
  cont.index_put_({torch::indexing::Slice(), 1}, torch::tensor({0.5 * g, g}));        // 0.5
  cont.index_put_({torch::indexing::Slice(), 2}, torch::tensor({1.2 * g, 0.2 * g}));  // min(1, 1.2) * 0.2
  const auto s = horizon_survival(cont, is_terminal, is_last, g);
  EXPECT_EQ(s.starts, 3);
  EXPECT_NEAR(s.imagined, (1.0 + 0.5 + 0.2) / 3.0, 1e-6);
  EXPECT_NEAR(s.replayed, 1.0 / 3.0, 1e-9);  // only t = 0 sees no terminal in (t, t + 2]
  // no start with a full horizon inside the sequence: nothing counted
  EXPECT_EQ(horizon_survival(torch::ones({5, 10}), is_terminal, is_last, g).starts, 0);
  // the agent logs both for its batches (tiny options: T = 8, H = 3)
  torch::manual_seed(11);
  WorldModelAgent agent(tiny_spec(), tiny_options());
  drive(&agent, 60, 7, 3);
  torch::manual_seed(23);
  const auto l = agent.compute_losses(agent.replay().sample(4, 8, torch::kCPU));
  for (const char* name : {"imagine/alive_h", "replay/alive_h"}) {
    EXPECT_GE(metric_of(l, name), 0.0) << name;
    EXPECT_LE(metric_of(l, name), 1.0) << name;
  }
  EXPECT_LT(metric_of(l, "replay/alive_h"), 1.0);  // episodes of 7 steps: some starts end within 3
}

TEST(WmAgent, TerminalRowMetricsReportTheHeadsOnTerminalRowsOnly) {
  auto o = tiny_options();
  torch::manual_seed(11);
  WorldModelAgent agent(tiny_spec(), o);
  drive(&agent, 60, 7, 3);
  auto batch = agent.replay().sample(4, 8, torch::kCPU);
  const auto terminal = batch.is_terminal > 0.5;
  const int64_t n_terminal = terminal.sum().item<int64_t>();
  ASSERT_GT(n_terminal, 0);
  torch::manual_seed(23);
  const auto l = agent.compute_losses(batch);
  // the heads' predictions recomputed from the returned posterior, on the terminal rows only
  torch::NoGradGuard no_grad;
  auto& n = *agent.nets();
  const auto feat = n.rssm->feat(l.posterior);
  const auto predicted = TwoHot{}.mean(n.reward(feat)).masked_select(terminal);
  const auto target = batch.reward.masked_select(terminal);
  const auto p_cont = torch::sigmoid(n.cont(feat).squeeze(-1)).masked_select(terminal);
  EXPECT_NEAR(metric_of(l, "wm/terminal_reward_pred"), predicted.mean().item<double>(), 1e-5);
  EXPECT_NEAR(metric_of(l, "wm/terminal_reward_abs_err"), (predicted - target).abs().mean().item<double>(), 1e-5);
  EXPECT_NEAR(metric_of(l, "wm/terminal_p_cont"), p_cont.mean().item<double>(), 1e-5);
  EXPECT_DOUBLE_EQ(metric_of(l, "wm/terminal_rows"), static_cast<double>(n_terminal));
  // a batch without terminal rows reports none of them (no zeros to dilute the log's means)
  batch.is_terminal.zero_();
  torch::manual_seed(23);
  for (const auto& m : agent.compute_losses(batch).metrics) EXPECT_EQ(m.name.rfind("wm/terminal_", 0), std::string::npos) << m.name;
}

// the largest |change| of one update over a group of tensors
double max_step(const std::vector<torch::Tensor>& ps, const std::vector<torch::Tensor>& before) {
  double m = 0.0;
  for (size_t i = 0; i < ps.size(); ++i) m = std::max(m, (ps[i].detach() - before[i]).abs().max().item<double>());
  return m;
}

TEST(WmAgent, ActorAndCriticLrScalesApplyToTheirParameters) {
  // LaProp's first step moves every tensor element with a gradient by exactly lr * scale * sign(g)
  auto o = tiny_options();
  o.optimizer.lr = 1e-3;
  o.optimizer.warmup = 0;
  o.optimizer.actor_lr_scale = 0.25;
  o.optimizer.critic_lr_scale = 0.5;
  WorldModelAgent agent(tiny_spec(), o);
  drive(&agent, 40, 11, 4);
  const auto batch = agent.replay().sample(2, 8, torch::kCPU);
  const auto wm = agent.world_model_parameters(), actor = agent.actor_parameters(), critic = agent.critic_parameters();
  const auto wm_before = snapshot(wm), actor_before = snapshot(actor), critic_before = snapshot(critic);
  ASSERT_TRUE(agent.train_step(batch));
  EXPECT_NEAR(max_step(wm, wm_before), 1e-3, 1e-6);
  EXPECT_NEAR(max_step(actor, actor_before), 0.25e-3, 1e-6);
  EXPECT_NEAR(max_step(critic, critic_before), 0.5e-3, 1e-6);
}

TEST(WmAgent, WorldModelLossDecreasesOnFixedBatch) {
  for (const std::string method : {"dreamerv3", "r2dreamer"}) {
    auto o = tiny_options(method);
    o.optimizer.lr = 3e-3;
    o.optimizer.warmup = 0;
    WorldModelAgent agent(tiny_spec(), o);
    drive(&agent, 40, 13, 3);
    const auto batch = agent.replay().sample(2, 8, torch::kCPU);
    const double first = agent.compute_losses(batch).world_model.item<double>();
    for (int i = 0; i < 30; ++i) ASSERT_TRUE(agent.train_step(batch));
    const double last = agent.compute_losses(batch).world_model.item<double>();
    EXPECT_LT(last, first * 0.8) << method << ": " << first << " -> " << last;
    EXPECT_EQ(agent.num_updates(), 30);
  }
}

TEST(WmAgent, ScheduleAccumulatesFractionalCredit) {
  WorldModelAgent agent(tiny_spec(), tiny_options());  // B*T = 16, ratio 4: 0.25 updates per step
  std::mt19937 rng(4);
  int updates = 0;
  agent.begin_episode();
  for (int i = 0; i < 40; ++i) {
    Transition tr;
    tr.obs = random_obs(rng, 24);
    tr.act = agent.act(tr.obs, true);
    tr.next_obs = random_obs(rng, 24);
    agent.observe(tr);
    const auto r = agent.update();
    // training starts once the replay holds B*T = 16 steps
    if (agent.replay().size() < 16) {
      EXPECT_EQ(r.num_updates, 0);
    }
    updates += r.num_updates;
    if (r.num_updates > 0) {
      EXPECT_FALSE(r.metrics.empty());
    }
  }
  // steps 16..40 credit 25 * 0.25 = 6.25 -> 6 updates
  EXPECT_EQ(updates, 6);
  EXPECT_EQ(agent.num_updates(), 6);
}

TEST(WmAgent, ReplayLayoutFollowsDreamerV3) {
  WorldModelAgent agent(tiny_spec(), tiny_options());
  std::mt19937 rng(5);
  agent.begin_episode();
  std::vector<float> first_obs;
  for (int i = 0; i < 3; ++i) {
    Transition tr;
    tr.obs = random_obs(rng, 24);
    if (i == 0) first_obs = tr.obs;
    tr.act = agent.act(tr.obs, true);
    tr.next_obs = random_obs(rng, 24);
    tr.reward = 10.0 + i;
    tr.terminated = i == 2;
    agent.observe(tr);
  }
  ASSERT_EQ(agent.replay().size(), 4);  // 3 decisions + the final observation
  const auto b = agent.replay().sample(1, 4, torch::kCPU);
  EXPECT_FLOAT_EQ(b.obs[0][0][0].item<float>(), first_obs[0]);
  EXPECT_TRUE(torch::equal(b.is_first[0], torch::tensor({1.0f, 0.0f, 0.0f, 0.0f})));
  EXPECT_TRUE(torch::equal(b.reward[0], torch::tensor({0.0f, 10.0f, 11.0f, 12.0f})));
  EXPECT_TRUE(torch::equal(b.is_last[0], torch::tensor({0.0f, 0.0f, 0.0f, 1.0f})));
  EXPECT_TRUE(torch::equal(b.is_terminal[0], torch::tensor({0.0f, 0.0f, 0.0f, 1.0f})));
  EXPECT_EQ(b.action[0][3].abs().sum().item<float>(), 0.0f);
}

TEST(WmAgent, ActCarriesLatentWithinEpisodeAndModeIsDeterministic) {
  WorldModelAgent agent(tiny_spec(), tiny_options());
  std::mt19937 rng(6);
  const auto obs = random_obs(rng, 24);
  agent.begin_episode();
  const auto a1 = agent.act(obs, false);
  const auto h1 = agent.policy_state().deter.clone();
  agent.act(obs, false);
  const auto h2 = agent.policy_state().deter.clone();
  EXPECT_FALSE(torch::equal(h1, h2));  // the second step starts from the carried latent
  agent.begin_episode();
  const auto a3 = agent.act(obs, false);
  EXPECT_TRUE(torch::equal(h1, agent.policy_state().deter));
  EXPECT_EQ(a1.raw, a3.raw);
  // clipped action vs raw sample; residual is zero for absolute actions
  for (int i = 0; i < 20; ++i) {
    const auto a = agent.act(obs, true);
    EXPECT_LE(std::abs(a.action.acc), 1.0);
    EXPECT_LE(std::abs(a.action.steer), 1.0);
    EXPECT_EQ(a.residual[0], 0.0);
  }
}

TEST(WmAgent, DiagnoseGivesTheLatentActReachesAndChangesNoState) {
  WorldModelAgent diagnosed(tiny_spec(), tiny_options()), plain(tiny_spec(), tiny_options());
  const auto support = diagnosed.diagnosis_support();
  EXPECT_TRUE(support.latent);
  EXPECT_TRUE(support.saliency);
  EXPECT_EQ(support.latent_dim, 16);
  std::mt19937 rng(11);
  diagnosed.begin_episode();
  plain.begin_episode();
  std::vector<float> previous_saliency;
  for (int t = 0; t < 6; ++t) {
    const auto obs = random_obs(rng, 24);
    const ActDiagnosis d = diagnosed.diagnose(obs);
    const auto a = diagnosed.act(obs, false);
    // the agent that was never diagnosed acts the same: diagnose() left the policy state alone
    EXPECT_EQ(a.raw, plain.act(obs, false).raw) << "step " << t;
    // the latent is h_t of the posterior act() then carries
    const auto h = diagnosed.policy_state().deter.reshape({-1});
    ASSERT_EQ(d.latent.size(), static_cast<size_t>(h.numel()));
    for (int64_t i = 0; i < h.numel(); ++i) EXPECT_FLOAT_EQ(d.latent[static_cast<size_t>(i)], h[i].item<float>());
    // one saliency per observation entry, finite, >= 0, not all zero, and it moves with the observation
    ASSERT_EQ(d.saliency.size(), 24u);
    double total = 0.0;
    for (const float v : d.saliency) {
      EXPECT_TRUE(std::isfinite(v));
      EXPECT_GE(v, 0.0f);
      total += v;
    }
    EXPECT_GT(total, 0.0);
    EXPECT_NE(d.saliency, previous_saliency);
    previous_saliency = d.saliency;
  }
  // no parameter received a gradient
  for (const auto& p : diagnosed.nets()->parameters()) EXPECT_FALSE(p.grad().defined() && p.grad().abs().sum().item<float>() > 0);
  EXPECT_THROW(diagnosed.diagnose(std::vector<float>(3, 0.5f)), std::invalid_argument);
}

TEST(WmAgent, CheckpointRoundTripGivesIdenticalActions) {
  const auto dir = (std::filesystem::temp_directory_path() / "lidarad_wm_agent_ckpt").string();
  std::filesystem::remove_all(dir);
  auto o = tiny_options("r2dreamer");
  WorldModelAgent a(tiny_spec(), o);
  drive(&a, 30, 9, 7, true);
  ASSERT_GT(a.num_updates(), 0);
  std::mt19937 rng(8);
  a.begin_episode();
  a.act(random_obs(rng, 24), true);  // mid-episode policy state is saved too
  a.save(dir);
  std::vector<std::vector<float>> obs;
  for (int i = 0; i < 6; ++i) obs.push_back(random_obs(rng, 24));
  std::vector<ActOutput> expected;
  for (int i = 0; i < 6; ++i) expected.push_back(a.act(obs[i], i % 2 == 0));

  o.seed = 99;  // different init: everything must come from the checkpoint
  WorldModelAgent b(tiny_spec(), o);
  EXPECT_THROW(b.load(dir), std::runtime_error);  // the seed is part of the options
  o.seed = 5;
  WorldModelAgent c(tiny_spec(), o);
  drive(&c, 3, 9, 123);
  c.load(dir);
  EXPECT_EQ(c.num_updates(), a.num_updates());
  EXPECT_EQ(c.replay().size(), a.replay().size());
  for (int i = 0; i < 6; ++i) {
    const auto got = c.act(obs[i], i % 2 == 0);
    EXPECT_EQ(got.raw, expected[i].raw) << "step " << i;
  }
  EXPECT_THROW(c.load(dir + "_missing"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(WmAgent, AveragedActorIsAMovingAverageOfTheActorAndLeavesTrainingUnchanged) {
  auto o = tiny_options();
  o.actor_average_rate = 0.25;
  WorldModelAgent a(tiny_spec(), o);
  WorldModelAgent plain(tiny_spec(), tiny_options());
  EXPECT_TRUE(a.supports_averaged_actor());
  EXPECT_FALSE(plain.supports_averaged_actor());
  EXPECT_FALSE(plain.averaged_actor());
  // it starts as a copy of the actor, outside the optimiser
  const auto actor0 = a.actor_parameters();
  const auto avg0 = a.averaged_actor()->parameters();
  ASSERT_EQ(avg0.size(), actor0.size());
  for (size_t i = 0; i < avg0.size(); ++i) {
    EXPECT_TRUE(torch::equal(avg0[i], actor0[i].detach()));
    EXPECT_FALSE(avg0[i].requires_grad());
  }

  // training (sampling, updates) is the same draw for draw as without an averaged actor
  drive(&a, 30, 9, 7, true);
  drive(&plain, 30, 9, 7, true);
  ASSERT_GT(a.num_updates(), 0);
  EXPECT_EQ(a.num_updates(), plain.num_updates());
  const auto pa = a.nets()->parameters(), pp = plain.nets()->parameters();
  ASSERT_EQ(pa.size(), pp.size());
  for (size_t i = 0; i < pa.size(); ++i) EXPECT_TRUE(torch::equal(pa[i], pp[i])) << "parameter " << i;

  // one update moves it by the rate toward the updated actor
  const auto before = snapshot(a.averaged_actor()->parameters());
  const auto batch = a.replay().sample(2, 8, torch::kCPU);
  ASSERT_TRUE(a.train_step(batch));
  const auto actor1 = a.actor_parameters();
  const auto avg1 = a.averaged_actor()->parameters();
  for (size_t i = 0; i < avg1.size(); ++i) {
    const auto want = 0.75 * before[i] + 0.25 * actor1[i].detach();
    EXPECT_TRUE(torch::allclose(avg1[i], want, 1e-6, 1e-7)) << "parameter " << i;
  }
  bool differs = false;
  for (size_t i = 0; i < avg1.size(); ++i) differs = differs || !torch::equal(avg1[i], actor1[i].detach());
  ASSERT_TRUE(differs);

  // acting with it: a different mode; switched off, the actor's own mode again
  std::mt19937 rng(3);
  std::vector<std::vector<float>> obs;
  for (int i = 0; i < 4; ++i) obs.push_back(random_obs(rng, 24));
  auto modes = [&](bool averaged) {
    a.use_averaged_actor(averaged);
    a.begin_episode();
    std::vector<std::array<double, 2>> out;
    for (const auto& x : obs) out.push_back(a.act(x, false).raw);
    a.use_averaged_actor(false);
    return out;
  };
  const auto own = modes(false), averaged = modes(true);
  EXPECT_NE(own, averaged);
  EXPECT_EQ(modes(false), own);
  plain.use_averaged_actor(true);  // no averaged actor: no effect
  plain.begin_episode();
  const auto plain_mode = plain.act(obs[0], false).raw;
  plain.use_averaged_actor(false);
  plain.begin_episode();
  EXPECT_EQ(plain.act(obs[0], false).raw, plain_mode);

  // checkpoints hold it; the rate is part of the options
  const auto dir = (std::filesystem::temp_directory_path() / "lidarad_wm_agent_avg_ckpt").string();
  std::filesystem::remove_all(dir);
  a.save(dir);
  WorldModelAgent c(tiny_spec(), o);
  c.load(dir);
  const auto avg_c = c.averaged_actor()->parameters();
  for (size_t i = 0; i < avg_c.size(); ++i) EXPECT_TRUE(torch::equal(avg_c[i], avg1[i]));
  EXPECT_THROW(plain.load(dir), std::runtime_error);
  std::filesystem::remove_all(dir);

  o.actor_average_rate = 1.5;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(WmAgent, ActionChangePenaltyAddsTheModesCommandChangeToTheActorLoss) {
  // agents made and driven alike (the global generator reseeded for each) hold the same weights;
  // one batch is scored by each, so they imagine the same rollout and differ in the penalty alone
  std::vector<std::unique_ptr<WorldModelAgent>> agents;
  for (double penalty : {0.0, 1.0, 3.0}) {
    auto o = tiny_options();
    o.actor_grad = "dynamics";
    o.action_change_penalty = penalty;
    torch::manual_seed(17);
    agents.push_back(std::make_unique<WorldModelAgent>(tiny_spec(), o));
    drive(agents.back().get(), 40, 9, 4);
  }
  const auto batch = agents[0]->replay().sample(2, 8, torch::kCPU);
  std::vector<WorldModelLosses> losses;
  for (auto& a : agents) {
    torch::manual_seed(29);
    losses.push_back(a->compute_losses(batch));
  }
  std::vector<double> change, actor;
  for (const auto& l : losses) {
    change.push_back(metric_of(l, "actor/action_change"));
    actor.push_back(metric_of(l, "actor/loss"));
  }
  // the logged change is the same rollout's under every weight, and the untrained mode does move
  // the command away from the replayed one
  EXPECT_GT(change[0], 0.0);
  EXPECT_DOUBLE_EQ(change[1], change[0]);
  EXPECT_DOUBLE_EQ(change[2], change[0]);
  // the actor loss is linear in the weight, with a positive slope (the weighted mean change)
  const double slope = actor[1] - actor[0];
  EXPECT_GT(slope, 0.0);
  EXPECT_NEAR(actor[2] - actor[0], 3.0 * slope, 1e-5 * (std::abs(actor[2]) + 1.0));
  EXPECT_LE(slope, change[0] + 1e-9);  // continuation weights are <= 1
  // its gradient reaches the actor: the actor's gradient differs from the unpenalised agent's
  auto actor_grads = [](WorldModelAgent* a, const WorldModelLosses& l) {
    a->nets()->zero_grad();
    l.actor.backward();
    std::vector<torch::Tensor> g;
    for (const auto& p : a->actor_parameters()) g.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
    return g;
  };
  const auto g0 = actor_grads(agents[0].get(), losses[0]);
  const auto g1 = actor_grads(agents[1].get(), losses[1]);
  bool differs = false;
  for (size_t i = 0; i < g0.size(); ++i) differs = differs || !torch::allclose(g0[i], g1[i]);
  EXPECT_TRUE(differs);

  for (double bad : {-0.1, std::nan("")}) {
    auto o = tiny_options();
    o.action_change_penalty = bad;
    EXPECT_THROW(o.validate(), std::invalid_argument);
  }
}

// ---- hooks ----------------------------------------------------------------------------------

// latent-tanh residual actions: u = atanh(clip(a_prev)), a = tanh(u + du)
class TestResidualActions : public ActionParametrisation {
 public:
  std::string name() const override { return "test-residual"; }
  int64_t context_dim(int64_t action_dim) const override { return action_dim; }
  torch::Tensor context(const torch::Tensor& prev) const override { return torch::atanh(prev.clamp(-0.9999, 0.9999)); }
  ComposedAction compose(const torch::Tensor& du, const torch::Tensor& prev) const override {
    return {torch::tanh(context(prev) + du), du};
  }
};

// d = Linear([a; du]) with 5 outputs
class TestTransition : public TransitionInputModule {
 public:
  TestTransition() { lin = register_module("lin", torch::nn::Linear(4, 5)); }
  int64_t dim() const override { return 5; }
  torch::Tensor embed(const torch::Tensor& a, const torch::Tensor& du) override { return lin(torch::cat({a, du}, -1)); }
  torch::nn::Linear lin{nullptr};
};

// a one-step prior prediction loss from the posterior sequence (a stand-in for ARC-CL)
class TestExtraLoss : public WorldModelLossModule {
 public:
  explicit TestExtraLoss(bool nan) : nan_(nan) {}
  std::vector<LossTerm> compute(const WorldModelLossInput& in) override {
    using torch::indexing::Slice;
    const auto& post = in.states->post;
    const int64_t b = post.deter.size(0), t = post.deter.size(1);
    RssmState start{post.deter.index({Slice(), 0}), post.stoch.index({Slice(), 0}), post.logits.index({Slice(), 0})};
    const auto next = in.rssm->imagine_step(start, in.transition_inputs.index({Slice(), 0}));
    auto v = (in.rssm->feat(next) - in.rssm->feat(post).index({Slice(), 1}).detach()).pow(2).mean();
    if (nan_) v = v * std::nan("");
    EXPECT_EQ(t, 8);
    EXPECT_EQ(b, 2);
    return {{"wm/test_extra", v, 0.5}};
  }

 private:
  bool nan_;
};

// an encoder that reads the groups of the spec and reports an extra output
class TestGroupEncoder : public EncoderModule {
 public:
  explicit TestGroupEncoder(const ObservationSpec& spec) : lidar_(spec.group("lidar")) {
    lin = register_module("lin", torch::nn::Linear(spec.dim(), 6));
  }
  int64_t embed_dim() const override { return 6; }
  EncoderOutput encode(const torch::Tensor& obs) override {
    return {torch::tanh(lin(obs)), {{"lidar", obs.narrow(1, lidar_.offset, lidar_.size)}}};
  }
  torch::nn::Linear lin{nullptr};

 private:
  ObservationGroup lidar_;
};

// a representation loss that checks it sees the encoder extras
class TestRepLoss : public RepresentationLossModule {
 public:
  std::vector<LossTerm> compute(const RepresentationLossInput& in) override {
    EXPECT_EQ(in.encoder->extras.at("lidar").size(1), 5);
    return {{"wm/test_rep", barlow_loss(in.post_feat.narrow(1, 0, 6), in.encoder->embed, 5e-4), 0.05}};
  }
};

WorldModelHooks test_hooks(bool nan_extra = false) {
  WorldModelHooks h;
  h.name = "hooked";
  h.make_encoder = [](const HookContext& c) { return std::make_shared<TestGroupEncoder>(*c.spec); };
  h.make_representation_loss = [](const HookContext& c) {
    EXPECT_EQ(c.embed_dim, 6);
    EXPECT_EQ(c.feat_dim, 16 + 12);
    return std::make_shared<TestRepLoss>();
  };
  h.action_parametrisation = std::make_shared<TestResidualActions>();
  h.make_transition_input = [](const HookContext&) { return std::make_shared<TestTransition>(); };
  h.make_extra_losses.push_back([nan_extra](const HookContext& c) {
    EXPECT_EQ(c.transition_dim, 5);
    return std::make_shared<TestExtraLoss>(nan_extra);
  });
  return h;
}

TEST(WmAgent, HooksReplaceComponents) {
  WorldModelAgent agent(tiny_spec(), tiny_options(), test_hooks());
  EXPECT_EQ(agent.name(), "hooked");
  std::mt19937 rng(9);
  agent.begin_episode();
  const auto obs = random_obs(rng, 24);
  const auto a0 = agent.act(obs, true);
  const auto a1 = agent.act(obs, true);
  // residual composition: a_1 = tanh(atanh(a_0) + du_1), and the previous action is carried
  for (int i = 0; i < 2; ++i) {
    EXPECT_NE(a1.residual[i], 0.0);
    EXPECT_NEAR(a1.raw[i], std::tanh(std::atanh(a0.raw[i]) + a1.residual[i]), 1e-5);
    EXPECT_NEAR(a0.raw[i], std::tanh(a0.residual[i]), 1e-5);  // a_{-1} = 0 at the start
  }
  drive(&agent, 40, 13, 10);
  const auto batch = agent.replay().sample(2, 8, torch::kCPU);
  EXPECT_GT(batch.residual.abs().sum().item<float>(), 0.0f);  // replay stores du
  auto losses = agent.compute_losses(batch);
  bool extra = false, rep = false;
  for (const auto& m : losses.metrics) {
    extra = extra || m.name == "wm/test_extra";
    rep = rep || m.name == "wm/test_rep";
  }
  EXPECT_TRUE(extra);
  EXPECT_TRUE(rep);
  // the transition-input module is trained with the world model, not by the actor
  auto& tr = *agent.nets()->transition;
  agent.optimizer().zero_grad();
  losses.actor.backward({}, true);
  EXPECT_EQ(grad_abs_sum(tr.parameters()), 0.0);
  agent.optimizer().zero_grad();
  losses.world_model.backward();
  EXPECT_GT(grad_abs_sum(tr.parameters()), 0.0);
  EXPECT_GT(grad_abs_sum(agent.nets()->encoder->parameters()), 0.0);
  EXPECT_TRUE(agent.train_step(batch));
}

// an encoder that keeps what it was given (obs_norm: the standardised and the raw observation)
class RecordingEncoder : public EncoderModule {
 public:
  explicit RecordingEncoder(int64_t dim) { lin = register_module("lin", torch::nn::Linear(dim, 6)); }
  int64_t embed_dim() const override { return 6; }
  EncoderOutput encode(const torch::Tensor& obs) override {
    seen = obs.detach().clone();
    raw = torch::Tensor();
    return {torch::tanh(lin(obs)), {}};
  }
  EncoderOutput encode_standardised(const torch::Tensor& obs, const torch::Tensor& raw_obs) override {
    auto out = encode(obs);
    raw = raw_obs.detach().clone();
    return out;
  }
  torch::nn::Linear lin{nullptr};
  torch::Tensor seen, raw;
};

TEST(WmAgent, ObsNormStandardisesWhatTheEncoderAndDecoderSeeAndIsCheckpointed) {
  auto o = tiny_options("dreamerv3");
  o.obs_norm = true;
  o.obs_norm_steps = 25;
  WorldModelHooks h;
  h.name = "dreamerv3";
  std::shared_ptr<RecordingEncoder> enc;
  h.make_encoder = [&enc](const HookContext& c) { return enc = std::make_shared<RecordingEncoder>(c.spec->dim()); };
  WorldModelAgent agent(tiny_spec(), o, h);
  ASSERT_NE(agent.obs_normaliser(), nullptr);
  drive(&agent, 40, 13, 21);
  // statistics from the first 25 training steps only, then fixed
  EXPECT_EQ(agent.obs_normaliser()->count(), 25);
  EXPECT_TRUE(agent.obs_normaliser()->frozen());
  const auto mean = agent.obs_normaliser()->mean();
  const auto div = agent.obs_normaliser()->divisor();
  std::mt19937 rng(3);
  const auto obs = random_obs(rng, 24);
  agent.act(obs, false);
  ASSERT_TRUE(enc->raw.defined());
  for (int i = 0; i < 24; ++i) {
    EXPECT_FLOAT_EQ(enc->raw[0][i].item<float>(), obs[i]);
    EXPECT_NEAR(enc->seen[0][i].item<float>(), (obs[i] - mean[i]) / div[i], 1e-4) << "entry " << i;
  }
  // training: the encoder and the decoder's target get the standardised batch
  const auto batch = agent.replay().sample(2, 8, torch::kCPU);
  agent.compute_losses(batch);
  const auto flat = batch.obs.reshape({16, 24});
  EXPECT_TRUE(torch::equal(enc->raw, flat));
  EXPECT_TRUE(torch::allclose(enc->seen, (flat - torch::tensor(std::vector<float>(mean.begin(), mean.end()))) /
                                             torch::tensor(std::vector<float>(div.begin(), div.end())),
                              1e-4, 1e-4));
  // the statistics are part of the checkpoint
  const auto dir = (std::filesystem::temp_directory_path() / "lidarad_wm_agent_obsnorm").string();
  std::filesystem::remove_all(dir);
  agent.save(dir);
  WorldModelAgent restored(tiny_spec(), o, h);
  EXPECT_EQ(restored.obs_normaliser()->count(), 0);
  restored.load(dir);
  EXPECT_EQ(restored.obs_normaliser()->count(), 25);
  EXPECT_EQ(restored.obs_normaliser()->mean(), mean);
  EXPECT_EQ(restored.obs_normaliser()->divisor(), div);
  std::filesystem::remove_all(dir);
  // off by default (DreamerV3's raw input): the plain encode() path
  WorldModelAgent plain(tiny_spec(), tiny_options("dreamerv3"), h);
  EXPECT_EQ(plain.obs_normaliser(), nullptr);
  plain.begin_episode();
  plain.act(obs, false);
  EXPECT_FALSE(enc->raw.defined());
  EXPECT_FLOAT_EQ(enc->seen[0][3].item<float>(), obs[3]);
}

TEST(WmAgent, NonFiniteLossSkipsUpdate) {
  WorldModelAgent agent(tiny_spec(), tiny_options(), test_hooks(true));
  drive(&agent, 20, 13, 11);
  const auto before = snapshot(agent.nets()->parameters());
  EXPECT_FALSE(agent.train_step(agent.replay().sample(2, 8, torch::kCPU)));
  EXPECT_EQ(agent.num_skipped_nonfinite(), 1);
  EXPECT_EQ(agent.num_updates(), 0);
  EXPECT_TRUE(unchanged(agent.nets()->parameters(), before));
}

// A short training run on an easy task must beat both reference policies. The task is the 1-D
// point mass of toy_envs.h (drive x to 0 and hold it; 50 steps, reward -|x| per step), where uniform
// random actions score about -50 and the zero action about -24; the untrained deterministic policy
// scores -28 here. Measured with these settings (about 2.5 min on one core): -5.3 after 4,000 steps.
// The same settings trained as 4 x 1,000 steps gave -7.3, -6.4 and -5.7 for seeds 1, 2 and 3, and
// -4.7 for R2-Dreamer (a tuned PD controller scores -2.6). The bound -12 leaves room for other CPUs'
// floating-point rounding, which changes the trajectory but not the outcome.
TEST(WmAgent, LearnsPointMass) {
  apply_process_settings(ProcessSettings{});  // as `lidarad` (one thread, denormals flushed)
  // one update every 2 env steps (train ratio 64 over 8 x 16 replayed steps)
  const WorldModelOptions o = WorldModelOptions::from_yaml_string(R"(
method: dreamerv3
deter: 64
hidden: 32
units: 64
stoch: 16
classes: 4
blocks: 4
encoder_layers: 2
decoder_layers: 2
actor_layers: 2
critic_layers: 2
batch: 8
length: 16
train_ratio: 64
replay_capacity: 20000
seed: 1
optimizer: {lr: 3.0e-4, warmup: 50}
)");
  WorldModelAgent agent(model::testing::PointMass1D::spec(), o);
  const double before = model::testing::evaluate_point_mass(agent, 20, 1000);
  model::testing::train_point_mass(agent, 4000, 12);
  const double after = model::testing::evaluate_point_mass(agent, 20, 1000);
  std::cout << "[dreamerv3 point mass] return before " << before << ", after " << after << " ("
            << agent.num_updates() << " updates)\n";
  EXPECT_EQ(agent.num_skipped_nonfinite(), 0);
  EXPECT_GT(after, -12.0);
}

}  // namespace
}  // namespace lidarad::model::wm
