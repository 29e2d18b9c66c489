// Tests model/lidar_ad_agent.cpp: every LIDAR-AD method builds, acts and performs one update on a
// tiny size without NaN; the action parametrisations follow RAWM; the hooks route the right losses.
#include "model/lidar_ad_agent.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "tests/model/wm_test_support.h"

namespace lidarad::model {
namespace {

ObservationSpec tiny_spec() { return ObservationSpec::metadrive(8); }  // 9 + 10 + 8 = 27 values

wm::WorldModelOptions tiny_wm_options() { return testing::tiny_wm_options("r2dreamer", 3, 3); }

LidarAdOptions tiny_options() {
  LidarAdOptions o;
  o.arc.horizon = 3;
  o.rawm.act_embed_units = 8;
  return o;
}

using testing::random_obs;

// drives `steps` steps of the fake environment with episodes of `episode_len` steps, no updates
std::vector<ActOutput> drive(wm::WorldModelAgent* agent, int steps, int episode_len, uint32_t seed) {
  return testing::drive_fake_env(agent, steps, episode_len, seed, 0.1, false);
}

bool has_metric(const std::vector<UpdateDatum>& metrics, const std::string& name) {
  for (const auto& m : metrics)
    if (m.name == name) return true;
  return false;
}

class LidarAdAgentMethods : public ::testing::TestWithParam<std::string> {};

TEST_P(LidarAdAgentMethods, BuildsActsAndUpdatesWithoutNan) {
  const std::string method = GetParam();
  torch::manual_seed(0);
  auto agent = make_lidar_ad_agent(method, tiny_spec(), tiny_wm_options(), tiny_options());
  EXPECT_EQ(agent->name(), method);
  const auto acts = drive(agent.get(), 40, 13, 7);
  for (const auto& a : acts) {
    ASSERT_TRUE(a.action.is_finite());
    EXPECT_LE(std::abs(a.action.acc), 1.0);
    EXPECT_LE(std::abs(a.action.steer), 1.0);
    EXPECT_TRUE(std::isfinite(a.residual[0]) && std::isfinite(a.residual[1]));
  }
  const auto batch = agent->replay().sample(3, 8, agent->device());
  std::vector<UpdateDatum> metrics;
  ASSERT_TRUE(agent->train_step(batch, &metrics)) << method << ": the update was skipped (non-finite)";
  EXPECT_EQ(agent->num_updates(), 1);
  for (const auto& m : metrics) EXPECT_TRUE(std::isfinite(m.value)) << method << ": " << m.name;

  const auto& c = lidar_ad_method(method).components;
  EXPECT_EQ(has_metric(metrics, "wm/dlir"), c.representation == RepresentationKind::kDlir) << method;
  EXPECT_EQ(has_metric(metrics, "wm/barlow"), c.representation == RepresentationKind::kBarlow) << method;
  EXPECT_EQ(has_metric(metrics, "wm/arc"), c.arc) << method;
  EXPECT_FALSE(has_metric(metrics, "wm/rec")) << method << ": LIDAR-AD has no decoder";
  const int64_t expected_dim = c.transition_input == TransitionInputKind::kActionEmbedding ? 8 : 2;
  EXPECT_EQ(agent->nets()->transition->dim(), expected_dim) << method;

  // the agent keeps acting after the update
  std::mt19937 rng(1);
  EXPECT_TRUE(agent->act(random_obs(rng, tiny_spec().dim()), false).action.is_finite());
}

INSTANTIATE_TEST_SUITE_P(AllMethods, LidarAdAgentMethods,
                         ::testing::Values("lidar-ad", "lidar-ad-no-dlir", "lidar-ad-no-resact", "lidar-ad-no-rawm-emb",
                                           "lidar-ad-no-arc"),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param;
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

TEST(LidarAdAgent, ResidualActionsFollowTheLatentTanhRecursion) {
  torch::manual_seed(1);
  auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), tiny_options());
  const auto acts = drive(agent.get(), 12, 100, 3);
  // first step of an episode: a_{-1} = 0, so a_0 = tanh(du_0)
  EXPECT_NEAR(acts[0].raw[0], std::tanh(acts[0].residual[0]), 1e-6);
  for (size_t t = 1; t < acts.size(); ++t) {
    for (int i = 0; i < 2; ++i) {
      const double u_prev = std::atanh(std::clamp(acts[t - 1].raw[i], -1.0 + 1e-4, 1.0 - 1e-4));
      const double bound = std::atanh(1.0 - 1e-4);
      EXPECT_NEAR(acts[t].raw[i], std::tanh(std::clamp(u_prev + acts[t].residual[i], -bound, bound)), 1e-5)
          << "step " << t << " component " << i;
    }
  }
}

TEST(LidarAdAgent, NoResactDerivesTheResidualFromAbsoluteActions) {
  torch::manual_seed(2);
  auto agent = make_lidar_ad_agent("lidar-ad-no-resact", tiny_spec(), tiny_wm_options(), tiny_options());
  const auto acts = drive(agent.get(), 10, 100, 4);
  auto inv = [](double a) { return std::atanh(std::clamp(a, -1.0 + 1e-4, 1.0 - 1e-4)); };
  for (size_t t = 1; t < acts.size(); ++t)
    for (int i = 0; i < 2; ++i)
      // float32 atanh near the clip bound (|u| ~ 4.95) carries ~1e-4 of rounding
      EXPECT_NEAR(acts[t].residual[i], inv(acts[t].raw[i]) - inv(acts[t - 1].raw[i]), 1e-3) << "step " << t;
}

TEST(LidarAdAgent, ParametrisationsComposeAsRawm) {
  RawmOptions o;
  o.max_residual = 0.5;
  const LatentTanhResidualActions residual(o);
  const auto prev = torch::tensor({{0.3f, -0.7f}});
  const auto x = torch::tensor({{0.4f, 0.0f}});
  const auto c = residual.compose(x, prev);
  EXPECT_TRUE(torch::allclose(c.residual, 0.5 * x));
  EXPECT_TRUE(torch::allclose(c.action, torch::tanh(torch::atanh(prev) + 0.5 * x), 1e-5, 1e-6));
  EXPECT_NEAR(c.action[0][1].item<float>(), -0.7f, 1e-6);  // zero residual keeps the command
  EXPECT_EQ(residual.context_dim(2), 2);
  const DerivedResidualActions absolute(o);
  EXPECT_EQ(absolute.context_dim(2), 0);
  const auto d = absolute.compose(x, prev);
  EXPECT_TRUE(torch::allclose(d.action, x));
  EXPECT_TRUE(torch::allclose(d.residual, torch::atanh(x) - torch::atanh(prev), 1e-5, 1e-6));
}

// Prop. 2's bound: an exploring sample beyond [-1, 1] (mean in (-1, 1) plus noise) still gives
// |du| <= delta, and the gradient passes the clamp (the pathwise actor gradient needs it)
TEST(LidarAdAgent, ExploredResidualIsBoundedByDelta) {
  RawmOptions o;
  o.max_residual = 0.25;
  const LatentTanhResidualActions residual(o);
  const auto prev = torch::tensor({{0.1f, -0.2f, 0.0f}});
  auto x = torch::tensor({{3.0f, -2.5f, 0.4f}}).requires_grad_(true);
  const auto c = residual.compose(x, prev);
  EXPECT_NEAR(c.residual[0][0].item<float>(), 0.25f, 1e-6);
  EXPECT_NEAR(c.residual[0][1].item<float>(), -0.25f, 1e-6);
  EXPECT_NEAR(c.residual[0][2].item<float>(), 0.1f, 1e-6);
  EXPECT_TRUE(torch::allclose(c.action, torch::tanh(torch::atanh(prev) + c.residual.detach()), 1e-5, 1e-6));
  c.residual.sum().backward();
  EXPECT_TRUE(torch::allclose(x.grad(), torch::full_like(x, 0.25)));
}

// the explored sample's clamp follows rawm.clamp_gradient: inward, a sample past +1 gets no gradient
// that would push it further out
TEST(LidarAdAgent, ExploredResidualClampFollowsTheClampGradientOption) {
  RawmOptions o;
  o.max_residual = 0.25;
  o.clamp_gradient = ClampGradient::kInward;
  const LatentTanhResidualActions residual(o);
  const auto prev = torch::tensor({{0.1f, -0.2f, 0.0f}});
  auto x = torch::tensor({{3.0f, -2.5f, 0.4f}}).requires_grad_(true);
  const auto c = residual.compose(x, prev);
  EXPECT_NEAR(c.residual[0][0].item<float>(), 0.25f, 1e-6);
  // loss -sum(du): descent raises every du; that is outward only for the sample past +1 (blocked),
  // inward for the one past -1 and free for the one inside
  (-c.residual.sum()).backward();
  EXPECT_EQ(x.grad()[0][0].item<float>(), 0.0f);
  EXPECT_NEAR(x.grad()[0][1].item<float>(), -0.25f, 1e-6);
  EXPECT_NEAR(x.grad()[0][2].item<float>(), -0.25f, 1e-6);
}

// transition_residual: applied hands on the increment of u that the clamp let through: at the
// throttle's bound an outward residual becomes 0 (sampled keeps it), inside the bound they agree
TEST(LidarAdAgent, AppliedTransitionResidualIsTheIncrementOfU) {
  RawmOptions o;
  o.max_residual = 0.5;
  o.eps = 0.02;
  o.clamp_gradient = ClampGradient::kInward;
  const auto at_bound = static_cast<float>(1.0 - o.eps);
  const auto prev = torch::tensor({{at_bound, 0.2f}});
  const auto x = torch::tensor({{0.9f, -0.4f}});
  const LatentTanhResidualActions sampled(o);
  EXPECT_NEAR(sampled.compose(x, prev).residual[0][0].item<float>(), 0.45f, 1e-6);
  o.transition_residual = TransitionResidual::kApplied;
  const LatentTanhResidualActions applied(o);
  auto xg = x.clone().requires_grad_(true);
  const auto c = applied.compose(xg, prev);
  EXPECT_NEAR(c.residual[0][0].item<float>(), 0.0f, 1e-5);
  EXPECT_NEAR(c.residual[0][1].item<float>(), -0.2f, 1e-6);
  EXPECT_TRUE(torch::allclose(c.action, sampled.compose(x, prev).action));
  // more residual wanted everywhere: blocked at the bound, passed (x 0.5) inside
  (-c.residual.sum()).backward();
  EXPECT_EQ(xg.grad()[0][0].item<float>(), 0.0f);
  EXPECT_NEAR(xg.grad()[0][1].item<float>(), -0.5f, 1e-6);
  EXPECT_EQ(transition_residual_from_string(to_string(TransitionResidual::kApplied)), TransitionResidual::kApplied);
  EXPECT_THROW(transition_residual_from_string("effective"), std::invalid_argument);
}

// held random exploration with residual actions: each held target is reached in steps of
// |du| <= delta (at most ceil(atanh(1 - eps) / delta) = 10 steps here) and then held, instead of a
// held residual that ramps u into saturation
TEST(LidarAdAgent, HeldExplorationStepsTowardTheTargetAndHoldsIt) {
  torch::manual_seed(4);
  auto wm = tiny_wm_options();
  wm.explore_hold_steps = 40;
  wm.explore_hold_length = 20;
  auto o = tiny_options();
  o.rawm.max_residual = 0.25;
  o.rawm.eps = 0.02;
  auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), wm, o);
  const auto acts = drive(agent.get(), 40, 100, 3);
  for (size_t t = 0; t < acts.size(); ++t)
    for (int i = 0; i < 2; ++i) EXPECT_LE(std::abs(acts[t].residual[i]), 0.25 + 1e-6) << "step " << t;
  for (int start : {0, 20}) {
    const auto& held = acts[start + 19].raw;
    for (int t = start + 10; t < start + 20; ++t) {
      for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(acts[t].raw[i], held[i], 1e-5) << "step " << t << ": the target is reached and held";
        EXPECT_NEAR(acts[t].residual[i], 0.0, 1e-5) << "step " << t;
      }
    }
    for (int t = start + 1; t < start + 20; ++t)  // the gap to the target never grows
      for (int i = 0; i < 2; ++i)
        EXPECT_LE(std::abs(acts[t].raw[i] - held[i]), std::abs(acts[t - 1].raw[i] - held[i]) + 1e-6) << t;
  }
  EXPECT_GT(std::abs(acts[19].raw[0] - acts[39].raw[0]) + std::abs(acts[19].raw[1] - acts[39].raw[1]), 1e-3)
      << "a new target for the second hold";
}

// the input width of a head: the second size of its first weight matrix
int64_t head_input_width(const torch::nn::Module& head) {
  for (const auto& p : head.parameters())
    if (p.dim() == 2) return p.size(1);
  return -1;
}

TEST(LidarAdAgent, CriticContextFeedsThePreviousLatentActionToTheCritic) {
  auto with = tiny_wm_options();
  with.critic_context = true;
  auto without = tiny_wm_options();
  auto a = make_lidar_ad_agent("lidar-ad", tiny_spec(), with, tiny_options());
  auto b = make_lidar_ad_agent("lidar-ad", tiny_spec(), without, tiny_options());
  const int64_t feat = with.deter + with.stoch * with.classes;
  EXPECT_EQ(head_input_width(*a->nets()->critic), feat + 2);  // [feat; u_{t-1}]
  EXPECT_EQ(head_input_width(*a->slow_critic()), feat + 2);
  EXPECT_EQ(head_input_width(*b->nets()->critic), feat);
  // the critic's losses train with the context and stay finite, also with the pathwise actor
  with.actor_grad = "dynamics";
  auto c = make_lidar_ad_agent("lidar-ad", tiny_spec(), with, tiny_options());
  drive(c.get(), 40, 13, 3);
  std::vector<UpdateDatum> metrics;
  ASSERT_TRUE(c->train_step(c->replay().sample(3, 8, c->device()), &metrics));
  for (const auto& m : metrics) EXPECT_TRUE(std::isfinite(m.value)) << m.name;
}

TEST(LidarAdAgent, ArcHorizonIsAnOptionAndMustFitTheSequence) {
  auto o = tiny_options();
  o.arc.horizon = 5;
  auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), o);
  drive(agent.get(), 30, 30, 5);
  std::vector<UpdateDatum> metrics;
  EXPECT_TRUE(agent->train_step(agent->replay().sample(3, 8, agent->device()), &metrics));
  o.arc.horizon = 8;  // = T
  EXPECT_THROW(make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), o), std::invalid_argument);
  // without ARC-CL the horizon does not matter
  EXPECT_NO_THROW(make_lidar_ad_agent("lidar-ad-no-arc", tiny_spec(), tiny_wm_options(), o));
}

TEST(LidarAdAgent, CheckpointRecordsLidarAdOptions) {
  const std::string dir = ::testing::TempDir() + "/lidar_ad_ckpt_options";
  std::filesystem::remove_all(dir);
  auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), tiny_options());
  drive(agent.get(), 30, 30, 6);
  agent->save(dir);
  // the same options load and act identically; an ARC-CL horizon that changes no tensor shape is refused
  auto same = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), tiny_options());
  EXPECT_NO_THROW(same->load(dir));
  auto other_options = tiny_options();
  other_options.arc.horizon = 2;
  auto other = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), other_options);
  EXPECT_THROW(other->load(dir), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// a checkpoint written before a hook option existed (its options text lacks the key) loads into an
// agent whose option is at the default, and is refused where the option differs
TEST(LidarAdAgent, CheckpointWithoutANewerHookOptionLoadsAtItsDefault) {
  const std::string dir = ::testing::TempDir() + "/lidar_ad_ckpt_older_options";
  std::filesystem::remove_all(dir);
  auto wm = tiny_wm_options();
  wm.method = "r2dreamer";
  auto hooks = lidar_ad_hooks("lidar-ad", tiny_options());
  auto& text = hooks.options_yaml;
  const auto at = text.find("clamp_gradient: straight\n");
  ASSERT_NE(at, std::string::npos) << text;
  const auto line = text.rfind('\n', at) + 1;
  text.erase(line, text.find('\n', at) + 1 - line);
  ASSERT_EQ(text.find("clamp_gradient"), std::string::npos);
  wm::WorldModelAgent older(tiny_spec(), wm, std::move(hooks));
  drive(&older, 30, 30, 6);
  older.save(dir);
  auto current = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), tiny_options());
  EXPECT_NO_THROW(current->load(dir));
  auto inward_options = tiny_options();
  inward_options.rawm.clamp_gradient = ClampGradient::kInward;
  auto inward = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), inward_options);
  EXPECT_THROW(inward->load(dir), std::runtime_error);
  std::filesystem::remove_all(dir);
}

// action_change_penalty scores the command change the mode composes, not the command: a residual
// head near zero (its init) keeps the executed command, so it pays almost nothing where an
// absolute head's mode (~0) pays for every replayed command it would leave (wm_agent_test.cpp)
TEST(LidarAdAgent, ActionChangePenaltyScoresTheResidualsCommandChange) {
  double change[2], actor[2];
  for (int i = 0; i < 2; ++i) {
    auto wm = tiny_wm_options();
    wm.actor_grad = "dynamics";
    wm.action_change_penalty = i == 0 ? 0.0 : 1.0;
    torch::manual_seed(8);
    auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), wm, tiny_options());
    drive(agent.get(), 30, 30, 6);
    torch::manual_seed(9);
    const auto batch = agent->replay().sample(3, 8, agent->device());
    std::vector<UpdateDatum> metrics = agent->compute_losses(batch).metrics;
    for (const auto& m : metrics) {
      if (m.name == "actor/action_change") change[i] = m.value;
      if (m.name == "actor/loss") actor[i] = m.value;
    }
    ASSERT_TRUE(has_metric(metrics, "actor/action_change"));
  }
  EXPECT_DOUBLE_EQ(change[1], change[0]);
  EXPECT_GT(change[0], 0.0);
  EXPECT_LT(change[0], 1e-3);
  // continuation weights in (0, 1]: the penalty's share of the loss is in (0, change]
  EXPECT_GT(actor[1], actor[0]);
  EXPECT_LE(actor[1] - actor[0], change[0] + 1e-6);
}

TEST(LidarAdAgent, UnknownMethodThrows) {
  EXPECT_THROW(make_lidar_ad_agent("lidar-ad-xl", tiny_spec(), tiny_wm_options()), std::invalid_argument);
  EXPECT_THROW(lidar_ad_hooks("dreamerv3", LidarAdOptions{}), std::invalid_argument);
}

TEST(LidarAdAgent, DlirEncoderFeedsThePosteriorAndItsLossTrainsIt) {
  torch::manual_seed(4);
  auto agent = make_lidar_ad_agent("lidar-ad", tiny_spec(), tiny_wm_options(), tiny_options());
  drive(agent.get(), 30, 30, 6);
  const auto batch = agent->replay().sample(3, 8, agent->device());
  agent->optimizer().zero_grad();
  agent->compute_losses(batch).total.backward();
  // every parameter of the DLIR encoder (group encoders, interactions, gates, fusion) gets a gradient
  int without = 0;
  for (const auto& p : agent->nets()->encoder->parameters())
    without += !(p.grad().defined() && p.grad().abs().sum().item<float>() > 0.0f);
  EXPECT_EQ(without, 0);
  for (const auto& p : agent->nets()->transition->parameters()) {
    ASSERT_TRUE(p.grad().defined());
    EXPECT_GT(p.grad().abs().sum().item<float>(), 0.0f);
  }
}

}  // namespace
}  // namespace lidarad::model
