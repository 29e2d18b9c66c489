// Tests model/sac.cpp: loss pieces on hand-computed values, the warm-up/update schedule, target
// networks, checkpoints and learning a 1-D point mass.
#include "model/sac.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "tests/model/toy_envs.h"

namespace lidarad::model {
namespace {

using testing::PointMass1D;

SacOptions small_options() {
  SacOptions o;
  o.hidden_sizes = {32, 32};
  o.batch_size = 16;
  o.warmup_steps = 20;
  o.replay_capacity = 1000;
  o.seed = 3;
  return o;
}

Transition make_transition(const std::vector<float>& obs, const ActOutput& act, double reward,
                           const std::vector<float>& next_obs) {
  Transition t;
  t.obs = obs;
  t.act = act;
  t.reward = reward;
  t.next_obs = next_obs;
  return t;
}

// feeds `n` point-mass steps to the agent, calling update() after each
void feed(SacAgent& agent, int n, uint64_t seed) { testing::train_point_mass(agent, n, seed); }

TEST(SquashedGaussianLogProb, MatchesHandComputedValue) {
  // u = 1 under N(0.5, 2^2): log N = -(0.5^2)/(2*4) - log 2 - 0.5 log(2 pi); then subtract
  // log(1 - tanh(1)^2) for the squash
  const double gauss = -0.25 / 8.0 - std::log(2.0) - 0.5 * std::log(2.0 * M_PI);
  const double t = std::tanh(1.0);
  const double expected = gauss - std::log(1.0 - t * t);
  const auto lp = squashed_gaussian_log_prob(torch::tensor({{0.5}}), torch::tensor({{std::log(2.0)}}),
                                             torch::tensor({{1.0}}));
  ASSERT_EQ(lp.sizes(), torch::IntArrayRef({1}));
  EXPECT_NEAR(lp.item<double>(), expected, 1e-5);
}

TEST(SquashedGaussianLogProb, SumsOverDimensionsAndIncludesScale) {
  // two independent components at their means (log N = -0.5 log 2 pi each), u = 0 (no squash
  // correction besides log(scale)), scale 2: subtract 2 log 2
  const auto lp = squashed_gaussian_log_prob(torch::zeros({1, 2}), torch::zeros({1, 2}), torch::zeros({1, 2}), 2.0);
  EXPECT_NEAR(lp.item<double>(), -std::log(2.0 * M_PI) - 2.0 * std::log(2.0), 1e-5);
}

TEST(SquashedGaussianLogProb, StaysFiniteForSaturatedSamples) {
  // 1 - tanh(20)^2 underflows in float; the stable form must still give a finite, large density
  const auto lp = squashed_gaussian_log_prob(torch::full({1, 1}, 20.0), torch::zeros({1, 1}), torch::full({1, 1}, 20.0));
  ASSERT_TRUE(std::isfinite(lp.item<double>()));
  // log(1 - tanh(u)^2) ~ log 4 - 2u for large u
  EXPECT_NEAR(lp.item<double>(), -0.5 * std::log(2.0 * M_PI) - (std::log(4.0) - 40.0), 1e-3);
}

TEST(SacLosses, CriticTargetBootstrapsOnlyWhenNotTerminated) {
  // y = r + gamma (1 - d) (q - alpha logp) = 1 + 0.9 (2 + 0.5) = 3.25, or 1 when terminated
  const auto y = sac_critic_target(torch::tensor({1.0, 1.0}), torch::tensor({0.0, 1.0}), torch::tensor({2.0, 2.0}),
                                   torch::tensor({-1.0, -1.0}), 0.5, 0.9);
  EXPECT_NEAR(y[0].item<double>(), 3.25, 1e-6);
  EXPECT_NEAR(y[1].item<double>(), 1.0, 1e-6);
}

TEST(SacLosses, CriticAndActorLossesMatchHandComputedValues) {
  // critic: MSE([1,2],[1,1]) + MSE([0,2],[1,1]) = 0.5 + 1
  EXPECT_NEAR(sac_critic_loss(torch::tensor({1.0, 2.0}), torch::tensor({0.0, 2.0}), torch::tensor({1.0, 1.0}))
                  .item<double>(),
              1.5, 1e-6);
  // actor: mean(0.2 * [-1, 0.5] - [2, 1]) = mean(-2.2, -0.9)
  EXPECT_NEAR(sac_actor_loss(torch::tensor({-1.0, 0.5}), torch::tensor({2.0, 1.0}), 0.2).item<double>(), -1.55,
              1e-6);
}

TEST(SacLosses, TemperatureRisesWhenEntropyBelowTarget) {
  // log pi = 3 (entropy -3) below the target -1: d loss / d log_alpha = -mean(3 - 1) = -2, so one
  // Adam step (first step moves by lr * sign(grad)) raises log alpha by lr
  auto log_alpha = torch::zeros({}, torch::requires_grad());
  torch::optim::Adam opt({log_alpha}, torch::optim::AdamOptions(0.1));
  auto loss = sac_alpha_loss(log_alpha, torch::tensor({3.0, 3.0}), -1.0);
  loss.backward();
  EXPECT_NEAR(log_alpha.grad().item<double>(), -2.0, 1e-6);
  opt.step();
  EXPECT_NEAR(log_alpha.item<double>(), 0.1, 1e-5);
}

TEST(SacLosses, TemperatureFallsWhenEntropyAboveTarget) {
  // log pi = [-1, -3] (entropy 2) above the target -1: gradient -mean(-2, -4) = 3
  auto log_alpha = torch::zeros({}, torch::requires_grad());
  torch::optim::Adam opt({log_alpha}, torch::optim::AdamOptions(0.1));
  auto loss = sac_alpha_loss(log_alpha, torch::tensor({-1.0, -3.0}), -1.0);
  loss.backward();
  EXPECT_NEAR(log_alpha.grad().item<double>(), 3.0, 1e-6);
  opt.step();
  EXPECT_NEAR(log_alpha.item<double>(), -0.1, 1e-5);
}

// n-step sums on hand-computed values: a full window, a termination inside it, an episode break,
// the wrap of the ring buffer, n = 1 (SAC's one-step target) and bad arguments.
TEST(SacNStep, SumsRewardsUntilTheEpisodeEndsOrNRows) {
  const std::vector<float> reward{1, 2, 3, 4, 5};
  std::vector<float> term(5, 0.0f);
  const auto always = [](int64_t) { return true; };
  NStepReturn r = n_step_return(reward, term, 5, 0, 3, 0.5, always);
  EXPECT_DOUBLE_EQ(r.reward, 1 + 0.5 * 2 + 0.25 * 3);
  EXPECT_DOUBLE_EQ(r.discount, 0.125);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.last, 2);
  r = n_step_return(reward, term, 5, 0, 1, 0.5, always);
  EXPECT_DOUBLE_EQ(r.reward, 1.0);
  EXPECT_DOUBLE_EQ(r.discount, 0.5);
  EXPECT_EQ(r.last, 0);
  // the ring wraps: row 4 continues into row 0
  r = n_step_return(reward, term, 5, 4, 2, 0.5, always);
  EXPECT_DOUBLE_EQ(r.reward, 5 + 0.5 * 1);
  EXPECT_EQ(r.last, 0);
  // a termination at row 1 ends the sum there, without a bootstrap
  term[1] = 1.0f;
  r = n_step_return(reward, term, 5, 0, 3, 0.5, always);
  EXPECT_DOUBLE_EQ(r.reward, 1 + 0.5 * 2);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.last, 1);
  // an episode that ends by truncation after row 2 (row 3 starts another): bootstrap from row 2
  r = n_step_return(reward, term, 5, 2, 3, 0.5, [](int64_t j) { return j != 2; });
  EXPECT_DOUBLE_EQ(r.reward, 3.0);
  EXPECT_DOUBLE_EQ(r.discount, 0.5);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.last, 2);
  EXPECT_THROW(n_step_return(reward, term, 5, 0, 0, 0.5, always), std::invalid_argument);
  EXPECT_THROW(n_step_return(reward, term, 5, 5, 3, 0.5, always), std::invalid_argument);
  EXPECT_THROW(SacOptions::from_yaml(YAML::Load("n_step: 0")), std::invalid_argument);
  EXPECT_EQ(SacOptions::from_yaml(YAML::Load("n_step: 3")).n_step, 3);
}

// Through the agent, with target networks that hardly move (tau 1e-4), so that a one-step critic
// cannot learn a two-step return through its bootstrap: with n_step 2 Q(o0) learns r0 + gamma r1 of
// an episode whose second step terminates, and a row followed by another episode's first row (a
// reset observation, not its next observation) is not summed into it.
TEST(SacNStep, CriticLearnsTheTwoStepReturnAndStopsAtAnEpisodeBreak) {
  const auto train = [](int64_t n_step) {
    SacOptions o = small_options();
    o.n_step = n_step;
    o.gamma = 0.9;
    o.tau = 1e-4;
    o.warmup_steps = 0;
    o.batch_size = 4;
    o.critic_lr = 3e-3;
    auto agent = std::make_unique<SacAgent>(PointMass1D::spec(), o);
    ActOutput a;
    a.raw = {0.3, 0.0};
    a.action = Action::from_array(a.raw);
    // episode A: o0 -(1)-> o1 -(2, terminated)-> end; episode B: p0 -(1)-> p1, cut off (truncated);
    // episode C: its reset observation r0 -(5, terminated)-> end, stored right after B's row
    Transition a0 = make_transition({0.5f, 0.0f}, a, 1.0, {0.25f, 0.1f});
    Transition a1 = make_transition({0.25f, 0.1f}, a, 2.0, {0.0f, 0.2f});
    a1.terminated = true;
    Transition b0 = make_transition({-0.5f, 0.0f}, a, 1.0, {-0.25f, -0.1f});
    b0.truncated = true;
    Transition c0 = make_transition({-0.75f, 0.3f}, a, 5.0, {-0.6f, 0.3f});
    c0.terminated = true;
    for (int k = 0; k < 600; ++k) {
      for (const Transition* t : {&a0, &a1, &b0, &c0}) agent->observe(*t);
      agent->update();
    }
    return agent;
  };
  const auto q = [](SacAgent& agent, float x, float v) {
    torch::NoGradGuard no_grad;
    const torch::Tensor in = torch::tensor({x, v, 0.3f, 0.0f}).reshape({1, 4});
    return torch::min(agent.q1()->forward(in), agent.q2()->forward(in)).item<double>();
  };
  const auto two = train(2);
  std::cout << "[sac n-step] Q(o0) " << q(*two, 0.5f, 0.0f) << ", Q(o1) " << q(*two, 0.25f, 0.1f) << ", Q(r0) "
            << q(*two, -0.75f, 0.3f) << ", Q(p0) " << q(*two, -0.5f, 0.0f) << "\n";
  EXPECT_NEAR(q(*two, 0.5f, 0.0f), 1.0 + 0.9 * 2.0, 0.3);
  EXPECT_NEAR(q(*two, 0.25f, 0.1f), 2.0, 0.3);
  EXPECT_NEAR(q(*two, -0.75f, 0.3f), 5.0, 0.3);
  // B's row bootstraps from its own next observation (near the untrained target's value), not 1 + 0.9 * 5
  EXPECT_LT(q(*two, -0.5f, 0.0f), 3.0);
  // the one-step critic stays far below the two-step return of o0 with these target networks
  const auto one = train(1);
  std::cout << "[sac n-step] one-step Q(o0) " << q(*one, 0.5f, 0.0f) << "\n";
  EXPECT_LT(q(*one, 0.5f, 0.0f), 1.0 + 0.9 * 2.0 - 0.6);
}

TEST(SacOptions, YamlRoundTripAndUnknownKey) {
  SacOptions o = small_options();
  o.target_entropy = -1.5;
  const SacOptions back = SacOptions::from_yaml(YAML::Load(YAML::Dump(o.to_yaml())));
  EXPECT_EQ(back.hidden_sizes, o.hidden_sizes);
  EXPECT_EQ(back.batch_size, 16);
  EXPECT_EQ(back.warmup_steps, 20);
  ASSERT_TRUE(back.target_entropy.has_value());
  EXPECT_DOUBLE_EQ(*back.target_entropy, -1.5);
  EXPECT_EQ(back.seed, 3u);
  EXPECT_FALSE(SacOptions::from_yaml(YAML::Load("target_entropy: auto")).target_entropy.has_value());
  EXPECT_DOUBLE_EQ(SacOptions::from_yaml(YAML::Load("{}")).tau, 0.005);
  try {
    SacOptions::from_yaml(YAML::Load("batch_size: 8\nlearning_rate: 0.1"));
    FAIL() << "unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'learning_rate'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(SacOptions::from_yaml(YAML::Load("tau: 0")), std::invalid_argument);
  EXPECT_THROW(SacOptions::from_yaml(YAML::Load("batch_size: many")), std::invalid_argument);
  EXPECT_FALSE(SacOptions::from_yaml(YAML::Load("{}")).critic_layer_norm);
  EXPECT_TRUE(
      SacOptions::from_yaml(YAML::Load(YAML::Dump(SacOptions::from_yaml(YAML::Load("critic_layer_norm: true")).to_yaml())))
          .critic_layer_norm);
  EXPECT_EQ(SacOptions::from_yaml(YAML::Load("{}")).compute_dtype, "float32");
  EXPECT_EQ(SacOptions::from_yaml(YAML::Load(YAML::Dump(SacOptions::from_yaml(YAML::Load("compute_dtype: bfloat16"))
                                                            .to_yaml())))
                .compute_dtype,
            "bfloat16");
  try {
    SacOptions::from_yaml(YAML::Load("compute_dtype: half")).validate();
    FAIL() << "compute_dtype half accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("compute_dtype"), std::string::npos) << e.what();
  }
}

TEST(SacAgent, ResolvesTargetEntropyAndRejectsBadSpecs) {
  SacAgent agent(PointMass1D::spec(), small_options());
  EXPECT_DOUBLE_EQ(agent.target_entropy(), -2.0);
  EXPECT_NEAR(agent.alpha(), 1.0, 1e-6);
  ObservationSpec bad = PointMass1D::spec();
  bad.action_dim = 3;
  EXPECT_THROW(SacAgent(bad, small_options()), std::invalid_argument);
  EXPECT_THROW(agent.act({1.0f}, true), std::invalid_argument);
}

TEST(SacAgent, WarmupActsUniformlyAndDoesNotUpdate) {
  SacOptions o = small_options();
  o.warmup_steps = 200;
  SacAgent agent(PointMass1D::spec(), o);
  const std::vector<float> obs{0.3f, 0.0f};
  double lo = 1.0, hi = -1.0, sum = 0.0;
  for (int i = 0; i < 199; ++i) {
    const ActOutput a = agent.act(obs, true);
    EXPECT_EQ(a.raw, a.action.as_array());
    EXPECT_EQ(a.residual[0], 0.0);
    lo = std::min(lo, a.action.acc);
    hi = std::max(hi, a.action.acc);
    sum += a.action.acc;
    agent.observe(make_transition(obs, a, 0.0, obs));
    EXPECT_EQ(agent.update().num_updates, 0);
  }
  // uniform on [-1, 1]: spread nearly over the whole interval, mean near 0
  EXPECT_LT(lo, -0.9);
  EXPECT_GT(hi, 0.9);
  EXPECT_NEAR(sum / 199.0, 0.0, 0.15);
  EXPECT_EQ(agent.replay_size(), 199);
  const ActOutput a = agent.act(obs, true);
  agent.observe(make_transition(obs, a, 0.0, obs));
  const UpdateResult r = agent.update();
  EXPECT_EQ(r.num_updates, 1);
  EXPECT_EQ(agent.gradient_steps(), 1);
  bool has_alpha = false;
  for (const auto& m : r.metrics) has_alpha |= m.name == "sac/alpha";
  EXPECT_TRUE(has_alpha);
}

TEST(SacAgent, SaliencyIsTheGradientOfTheDeterministicAction) {
  SacOptions o = small_options();
  SacAgent agent(PointMass1D::spec(), o);
  feed(agent, 60, 5);  // a few updates, so the actor is not at its initialisation
  EXPECT_FALSE(agent.diagnosis_support().latent);
  EXPECT_TRUE(agent.diagnosis_support().saliency);
  const std::vector<float> obs{0.3f, -0.2f};
  const ActDiagnosis d = agent.diagnose(obs);
  EXPECT_TRUE(d.latent.empty());
  ASSERT_EQ(d.saliency.size(), obs.size());
  // central finite differences of both components of the deterministic action, combined as a norm
  const double eps = 1e-3;
  for (size_t i = 0; i < obs.size(); ++i) {
    auto up = obs, down = obs;
    up[i] += static_cast<float>(eps);
    down[i] -= static_cast<float>(eps);
    const auto a_up = agent.act(up, false).raw, a_down = agent.act(down, false).raw;
    const double fd = std::hypot((a_up[0] - a_down[0]) / (2.0 * eps), (a_up[1] - a_down[1]) / (2.0 * eps));
    EXPECT_GT(fd, 0.0);
    EXPECT_NEAR(d.saliency[i], fd, 2e-3 + 0.02 * fd) << "entry " << i;
  }
}

TEST(SacAgent, UpdatesPerStepAndDeterministicAction) {
  SacOptions o = small_options();
  o.updates_per_step = 3;
  SacAgent agent(PointMass1D::spec(), o);
  feed(agent, 30, 1);
  EXPECT_EQ(agent.gradient_steps(), 3 * (30 - 20 + 1));
  // explore = false is tanh of the policy mean, the same every call
  const std::vector<float> obs{0.5f, -0.2f};
  const ActOutput a1 = agent.act(obs, false);
  const ActOutput a2 = agent.act(obs, false);
  EXPECT_EQ(a1.raw, a2.raw);
  torch::NoGradGuard no_grad;
  const auto out = agent.actor()->forward(torch::tensor({{0.5f, -0.2f}}));
  EXPECT_NEAR(a1.action.acc, std::tanh(out[0][0].item<double>()), 1e-6);
  EXPECT_NEAR(a1.action.steer, std::tanh(out[0][1].item<double>()), 1e-6);
}

TEST(SacAgent, TargetNetworksMoveByTau) {
  SacOptions o = small_options();
  o.tau = 0.05;
  SacAgent agent(PointMass1D::spec(), o);
  feed(agent, 25, 2);
  // snapshot target and online Q1 before one more env step (one gradient step)
  std::vector<torch::Tensor> target_before, online_before;
  for (const auto& p : agent.q1_target()->parameters()) target_before.push_back(p.detach().clone());
  for (const auto& p : agent.q1()->parameters()) online_before.push_back(p.detach().clone());
  feed(agent, 1, 99);
  const auto target_after = agent.q1_target()->parameters();
  const auto online_after = agent.q1()->parameters();
  ASSERT_EQ(target_after.size(), target_before.size());
  double moved = 0.0;
  for (size_t i = 0; i < target_after.size(); ++i) {
    // the online net changed, and the target moved a fraction tau towards the new online values
    moved += (online_after[i] - online_before[i]).abs().sum().item<double>();
    const auto expected = (1.0 - o.tau) * target_before[i] + o.tau * online_after[i];
    EXPECT_TRUE(torch::allclose(target_after[i], expected, 1e-5, 1e-6)) << "parameter " << i;
  }
  EXPECT_GT(moved, 0.0);
}

TEST(SacAgent, NonFiniteRewardSkipsUpdate) {
  SacOptions o = small_options();
  o.warmup_steps = 0;
  o.batch_size = 4;
  SacAgent agent(PointMass1D::spec(), o);
  const std::vector<float> obs{0.1f, 0.0f};
  for (int i = 0; i < 4; ++i) {
    const ActOutput a = agent.act(obs, true);
    agent.observe(make_transition(obs, a, std::nan(""), obs));
  }
  std::vector<torch::Tensor> before;
  for (const auto& p : agent.q1()->parameters()) before.push_back(p.detach().clone());
  const UpdateResult r = agent.update();
  EXPECT_EQ(r.num_updates, 0);
  EXPECT_EQ(r.num_skipped_nonfinite, 4);
  const auto after = agent.q1()->parameters();
  for (size_t i = 0; i < after.size(); ++i) EXPECT_TRUE(torch::equal(after[i], before[i]));
}

class SacCheckpoint : public ::testing::TestWithParam<std::string> {};

TEST_P(SacCheckpoint, RestoresActionsAndNextUpdate) {
  const std::string dir = ::testing::TempDir() + "/sac_ckpt_test_" + GetParam();
  std::filesystem::remove_all(dir);
  SacOptions options = small_options();
  options.compute_dtype = GetParam();
  SacAgent a(PointMass1D::spec(), options);
  feed(a, 60, 4);
  a.save(dir);
  SacOptions other = options;
  other.seed = 12345;  // a different initialisation, all of it overwritten by load
  SacAgent b(PointMass1D::spec(), other);
  // acting first makes bfloat16 copies of the initial weights, which load must invalidate
  const ActOutput before_load = b.act({-0.4f, 0.1f}, false);
  b.load(dir);
  EXPECT_NE(before_load.raw, b.act({-0.4f, 0.1f}, false).raw);
  EXPECT_EQ(b.env_steps(), a.env_steps());
  EXPECT_EQ(b.replay_size(), a.replay_size());
  EXPECT_EQ(b.gradient_steps(), a.gradient_steps());
  EXPECT_DOUBLE_EQ(b.alpha(), a.alpha());

  const std::vector<float> obs{-0.4f, 0.1f};
  EXPECT_EQ(a.act(obs, false).raw, b.act(obs, false).raw);
  const ActOutput sa = a.act(obs, true);
  const ActOutput sb = b.act(obs, true);
  EXPECT_EQ(sa.raw, sb.raw);
  a.observe(make_transition(obs, sa, -0.4, obs));
  b.observe(make_transition(obs, sb, -0.4, obs));
  const UpdateResult ra = a.update();
  const UpdateResult rb = b.update();
  ASSERT_EQ(ra.num_updates, 1);
  ASSERT_EQ(ra.metrics.size(), rb.metrics.size());
  for (size_t i = 0; i < ra.metrics.size(); ++i) {
    EXPECT_EQ(ra.metrics[i].name, rb.metrics[i].name);
    EXPECT_EQ(ra.metrics[i].value, rb.metrics[i].value) << ra.metrics[i].name;
  }
  EXPECT_EQ(a.act(obs, true).raw, b.act(obs, true).raw);
  std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(ComputeDtypes, SacCheckpoint, ::testing::Values("float32", "bfloat16"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

// critic_layer_norm puts norms into both Q nets and their targets (moved by the Polyak update), not
// into the actor, and a checkpoint carries them.
TEST(SacAgent, CriticLayerNormNormsTheCriticsOnly) {
  const auto has_norm = [](const Mlp& m) {
    for (const auto& item : m->named_parameters())
      if (item.key().rfind("ln", 0) == 0) return true;
    return false;
  };
  SacOptions o = small_options();
  o.critic_layer_norm = true;
  SacAgent a(PointMass1D::spec(), o);
  EXPECT_FALSE(has_norm(a.actor()));
  for (const Mlp& q : {a.q1(), a.q2(), a.q1_target(), a.q2_target()}) EXPECT_TRUE(has_norm(q));
  EXPECT_FALSE(has_norm(SacAgent(PointMass1D::spec(), small_options()).q1()));
  feed(a, 60, 4);
  // the critics' gains have learned, and the targets follow them by tau
  const torch::Tensor gain = a.q1()->named_parameters()["ln0.weight"];
  EXPECT_GT((gain - 1.0).abs().max().item<double>(), 0.0);
  EXPECT_GT((a.q1_target()->named_parameters()["ln0.weight"] - 1.0).abs().max().item<double>(), 0.0);
  const std::string dir = ::testing::TempDir() + "/sac_ln_ckpt_test";
  std::filesystem::remove_all(dir);
  a.save(dir);
  SacOptions other = o;
  other.seed = 99;
  SacAgent b(PointMass1D::spec(), other);
  b.load(dir);
  EXPECT_TRUE(torch::equal(b.q1()->named_parameters()["ln0.weight"], gain));
  const torch::Tensor x = torch::tensor({-0.4f, 0.1f, 0.3f, -0.2f}).reshape({1, 4});
  EXPECT_TRUE(torch::equal(a.q2()->forward(x), b.q2()->forward(x)));
  // a checkpoint of plain critics does not load into normed ones
  SacAgent plain(PointMass1D::spec(), small_options());
  feed(plain, 30, 5);
  plain.save(dir);
  EXPECT_ANY_THROW(b.load(dir));
  std::filesystem::remove_all(dir);
}

TEST(SacAgent, ReplayIsFifoWithCapacityAndSurvivesCheckpoint) {
  const std::string dir = ::testing::TempDir() + "/sac_replay_test";
  std::filesystem::remove_all(dir);
  SacOptions o = small_options();
  o.replay_capacity = 24;
  SacAgent a(PointMass1D::spec(), o);
  feed(a, 40, 6);
  EXPECT_EQ(a.replay_size(), 24);
  EXPECT_EQ(a.env_steps(), 40);
  a.save(dir);
  SacAgent b(PointMass1D::spec(), o);
  b.load(dir);
  EXPECT_EQ(b.replay_size(), 24);
  // both keep overwriting the oldest rows in the same order: identical updates afterwards
  feed(a, 5, 7);
  feed(b, 5, 7);
  EXPECT_EQ(a.replay_size(), 24);
  EXPECT_EQ(a.act({0.2f, 0.1f}, false).raw, b.act({0.2f, 0.1f}, false).raw);
  // a smaller capacity cannot hold the saved replay
  o.replay_capacity = 16;
  SacAgent c(PointMass1D::spec(), o);
  EXPECT_THROW(c.load(dir), std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(SacAgent, LoadRejectsMissingCheckpoint) {
  SacAgent agent(PointMass1D::spec(), small_options());
  EXPECT_THROW(agent.load(::testing::TempDir() + "/no_such_sac_checkpoint"), std::runtime_error);
}

class SacLearns : public ::testing::TestWithParam<std::string> {};

TEST_P(SacLearns, PointMass) {
  SacOptions o;
  o.compute_dtype = GetParam();
  o.hidden_sizes = {64, 64};
  o.batch_size = 64;
  o.warmup_steps = 500;
  o.replay_capacity = 10000;
  o.actor_lr = 1e-3;
  o.critic_lr = 1e-3;
  o.alpha_lr = 1e-3;
  o.gamma = 0.95;
  o.seed = 7;
  SacAgent agent(PointMass1D::spec(), o);
  const double before = testing::evaluate_point_mass(agent, 20, 1000);
  testing::train_point_mass(agent, 3000, 11);
  const double after = testing::evaluate_point_mass(agent, 20, 1000);
  std::cout << "[sac point mass, " << GetParam() << "] return before " << before << ", after " << after << ", alpha " << agent.alpha()
            << "\n";
  // random actions score about -50, holding still -24, a tuned PD controller -2.6
  EXPECT_GT(after, -8.0);
  const auto first = agent.actor()->parameters().front();
  EXPECT_EQ(first.scalar_type(), torch::kFloat32);
  EXPECT_EQ(agent.actor()->compute_dtype(), parse_compute_dtype(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(ComputeDtypes, SacLearns, ::testing::Values("float32", "bfloat16"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace lidarad::model
