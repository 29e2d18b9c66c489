// Tests cosim/driving_env.cpp: observation layout and ranges, reward, every termination reason on
// constructed situations, determinism, both backends, traffic density, bad actions.
#include "cosim/driving_env.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/error.h"
#include "cosim/idm_mobil_driver.h"
#include "networks/block_generator.h"
#include "networks/net_cache.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

ScenarioSpec spec_of(const std::string& name, double density) {
  auto spec = load_scenario_spec(testing::scenario_path(name));
  spec.density = density;
  return spec;
}

std::unique_ptr<DrivingEnv> make_env(const ScenarioSpec& spec, BackendKind kind = BackendKind::kLibsumo) {
  EnvOptions o;
  o.backend = kind;
  return std::make_unique<DrivingEnv>(fixed_net_provider(spec), o);
}

// MetaDrive's navigation on generated maps with every block type (S C X T O r R y Y): the two
// checkpoints of the observation (entries 9-13 and 14-18: forward and left offset over 50 m)
// are the ends of the current and the next real road. Driven by IDM+MOBIL without traffic, at
// every step where both lie within 50 m (not clipped), checkpoint 1 is the current road's end
// and checkpoint 2 lies at least 4 m beyond it.
TEST(DrivingEnv, NavigationCheckpointsAreTheEndsOfTheCurrentAndTheNextRealRoad) {
  static const std::string cache = testing::temp_dir("driving_env_nets");
  for (const std::string blocks : {"SCX", "TOr", "RyY"}) {
    const auto g = networks::generate_map(blocks, 3);
    ScenarioSpec spec = spec_of("mixed", 0.0);
    spec.route_edges = g.route_edges;
    const auto sc = Scenario::compile(spec, networks::build_net(g, cache).net_path, networks::block_traffic(g));
    DrivingEnv env([sc](uint64_t) { return sc; }, EnvOptions{});
    env.reset(3);
    IdmMobilDriver driver;
    driver.begin_episode(env);
    int checked = 0;
    int roads_seen = 0;
    int last_road = -1;
    StepResult r;
    do {
      r = env.step(driver.act(env));
      const Pose2& p = env.state().ego_pose;
      const Eigen::Vector2d c(p.x, p.y), fwd(std::cos(p.heading), std::sin(p.heading)), left(-fwd.y(), fwd.x());
      auto checkpoint = [&](int i) {
        const float* nav = r.obs.data() + ObservationSpec::kEgoDim + 5 * i;
        return Eigen::Vector2d(c + (2.0 * nav[0] - 1.0) * 50.0 * fwd + (2.0 * nav[1] - 1.0) * 50.0 * left);
      };
      const auto& route = env.route();
      const int k = route.current_segment();
      if (k != last_road) ++roads_seen;
      last_road = k;
      if (k + 1 >= static_cast<int>(route.segments().size())) continue;
      const Eigen::Vector2d end1 = route.segment(k).end_point, end2 = route.segment(k + 1).end_point;
      if ((end1 - c).norm() > 49.0 || (end2 - c).norm() > 49.0) continue;
      EXPECT_NEAR((checkpoint(0) - end1).norm(), 0.0, 0.01) << blocks << " road " << k;
      EXPECT_NEAR((checkpoint(1) - end2).norm(), 0.0, 0.01) << blocks << " road " << k;
      EXPECT_GE((checkpoint(1) - checkpoint(0)).norm(), 4.0) << blocks << " road " << k;
      ++checked;
    } while (!r.terminated && !r.truncated);
    EXPECT_TRUE(r.info.success) << blocks;
    EXPECT_GT(checked, 50) << blocks;
    EXPECT_EQ(roads_seen, static_cast<int>(env.route().segments().size())) << blocks << ": every road in turn";
  }
}

TEST(DrivingEnv, ObservationLayoutAndRanges) {
  auto spec = spec_of("straight_net", 0.2);
  spec.spawn_lane = 1;
  auto env = make_env(spec);
  const auto obs = env->reset(3);
  const auto& os = env->observation_spec();
  ASSERT_EQ(obs.size(), 259u);
  EXPECT_EQ(os.group("ego").offset, 0);
  EXPECT_EQ(os.group("ego").size, 9);
  EXPECT_EQ(os.group("navigation").offset, 9);
  EXPECT_EQ(os.group("navigation").size, 10);
  EXPECT_EQ(os.group("lidar").offset, 19);
  EXPECT_EQ(os.group("lidar").size, 240);
  for (float v : obs) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  // spawned centred on the middle of three 3.5 m lanes, aligned, at rest
  EXPECT_NEAR(obs[0], 5.25 / 18.0, 1e-3);          // to the left road edge
  EXPECT_NEAR(obs[1], (10.5 - 5.25) / 18.0, 1e-3); // to the right road edge
  EXPECT_NEAR(obs[2], 0.5, 1e-3);                  // heading aligned
  EXPECT_NEAR(obs[3], 1.0 / 81.0, 1e-3);           // speed 0
  EXPECT_NEAR(obs[5], 0.5, 1e-9);                  // no steering applied yet
  EXPECT_NEAR(obs[8], 0.5, 1e-3);                  // lane centre
  // checkpoint straight ahead beyond 50 m: forward 1, side 0.5, straight road 0 / 0.5 / 0.5
  EXPECT_NEAR(obs[9], 1.0, 1e-3);
  EXPECT_NEAR(obs[10], 0.5, 1e-3);
  EXPECT_NEAR(obs[11], 0.0, 1e-9);
  EXPECT_NEAR(obs[12], 0.5, 1e-9);
  EXPECT_NEAR(obs[13], 0.5, 1e-9);
}

TEST(DrivingEnv, LidarSeesTheTrafficAroundTheEgo) {
  auto env = make_env(spec_of("straight_net", 0.5));
  env->reset(5);
  StepResult r;
  for (int k = 0; k < 30; ++k) r = env->step(Action{0.3, 0.0});
  ASSERT_FALSE(env->state().vehicles.empty());
  // every beam that hits must be explained by a vehicle within range; the closest vehicle ahead or
  // behind shows up as a reading below 1
  int hits = 0;
  for (int i = 19; i < 259; ++i) hits += r.obs[static_cast<size_t>(i)] < 1.0f;
  double nearest = 1e9;
  const Eigen::Vector2d c(env->state().ego_pose.x, env->state().ego_pose.y);
  for (const auto& v : env->state().vehicles) nearest = std::min(nearest, (v.box.center - c).norm());
  if (nearest < 40.0) {
    EXPECT_GT(hits, 0);
  }
  float min_reading = 1.0f;
  for (int i = 19; i < 259; ++i) min_reading = std::min(min_reading, r.obs[static_cast<size_t>(i)]);
  if (hits > 0) {
    EXPECT_LE(min_reading * 50.0, nearest + 1e-3);
  }
}

TEST(DrivingEnv, DenseRewardIsProgressPlusSpeed) {
  auto spec = spec_of("straight_net", 0.0);
  spec.spawn_lane = 1;
  auto env = make_env(spec);
  env->reset(1);
  double x_prev = env->state().ego_pose.x;
  for (int k = 0; k < 40; ++k) {
    const auto r = env->step(Action{1.0, 0.0});
    ASSERT_FALSE(r.terminated);
    const double dx = env->state().ego_pose.x - x_prev;  // straight eastbound lane: progress = dx
    x_prev = env->state().ego_pose.x;
    const double expected = dx + 0.1 * (r.info.speed_kmh / 80.0);
    EXPECT_NEAR(r.reward, expected, 1e-3) << "step " << k;
  }
  EXPECT_GT(env->route().route_completion(), 0.0);
}

TEST(DrivingEnv, SuccessAtTheEndOfTheRoute) {
  auto env = make_env(spec_of("straight_net", 0.0));
  env->reset(1);
  const auto& map = *env->scenario().map;
  const int lane = map.edge(map.find_edge("east")).lanes[0];
  const Eigen::Vector2d p = map.point_at(lane, map.lane(lane).length - 3.0);
  env->teleport_ego(Pose2{p.x(), p.y(), 0.0}, 10.0);
  const auto r = env->step(Action{0.0, 0.0});
  EXPECT_TRUE(r.terminated);
  EXPECT_TRUE(r.info.success);
  EXPECT_EQ(r.info.reason, TerminationReason::kSuccess);
  EXPECT_DOUBLE_EQ(r.reward, 10.0);
  EXPECT_THROW(env->step(Action{}), std::logic_error);
}

TEST(DrivingEnv, OutOfRoadOffTheRoadSurface) {
  auto env = make_env(spec_of("straight_net", 0.0));
  env->reset(1);
  env->teleport_ego(Pose2{100.0, -14.0, 0.0}, 5.0);  // south of the eastbound lanes (edge at -10.5)
  const auto r = env->step(Action{0.0, 0.0});
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.info.reason, TerminationReason::kOutOfRoad);
  EXPECT_DOUBLE_EQ(r.reward, -5.0);
}

TEST(DrivingEnv, OutOfRoadOverTheOuterEdgeWithTheCentreStillOnTheRoad) {
  auto env = make_env(spec_of("straight_net", 0.0));
  env->reset(1);
  env->teleport_ego(Pose2{100.0, -10.0, 0.0}, 5.0);  // centre 0.5 m inside, right side 0.43 m outside
  const auto r = env->step(Action{0.0, 0.0});
  EXPECT_EQ(r.info.reason, TerminationReason::kOutOfRoad);
}

TEST(DrivingEnv, OutOfRoadOverTheCentreLine) {
  auto env = make_env(spec_of("straight_net", 0.0));
  env->reset(1);
  env->teleport_ego(Pose2{100.0, -0.6, 0.0}, 5.0);  // left side 0.33 m into the westbound lanes
  const auto r = env->step(Action{0.0, 0.0});
  EXPECT_EQ(r.info.reason, TerminationReason::kOutOfRoad);
  // the same but fully inside the leftmost eastbound lane is fine
  env->reset(1);
  env->teleport_ego(Pose2{100.0, -1.75, 0.0}, 5.0);
  EXPECT_EQ(env->step(Action{0.0, 0.0}).info.reason, TerminationReason::kNone);
}

TEST(DrivingEnv, CrashWhenTheBoxesOverlap) {
  auto env = make_env(spec_of("straight_net", 0.6));
  env->reset(2);
  env->step(Action{0.0, 0.0});
  ASSERT_FALSE(env->state().vehicles.empty());
  // put the ego right behind the nearest vehicle, overlapping its rear by a metre
  const auto v = env->state().vehicles.front();
  const Eigen::Vector2d dir(std::cos(v.box.heading), std::sin(v.box.heading));
  const Eigen::Vector2d p = v.box.center - (0.5 * v.box.length + 4.515 / 2 - 1.0) * dir;  // both move on together
  env->teleport_ego(Pose2{p.x(), p.y(), v.box.heading}, v.speed);
  const auto r = env->step(Action{0.0, 0.0});
  EXPECT_TRUE(r.info.crash_vehicle);
  if (!r.info.out_of_road) {  // out of road takes priority (a westbound car puts us over the line)
    EXPECT_EQ(r.info.reason, TerminationReason::kCrashVehicle);
    EXPECT_DOUBLE_EQ(r.reward, -5.0);
  }
}

TEST(DrivingEnv, TruncatedAtTheHorizon) {
  auto spec = spec_of("straight_net", 0.0);
  spec.horizon = 5;
  auto env = make_env(spec);
  env->reset(1);
  StepResult r;
  for (int k = 0; k < 5; ++k) {
    r = env->step(Action{0.2, 0.0});
    if (k < 4) {
      EXPECT_FALSE(r.truncated);
    }
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.info.reason, TerminationReason::kHorizon);
}

TEST(DrivingEnv, NonFiniteActionIsRejectedBeforeAnythingMoves) {
  auto env = make_env(spec_of("straight_net", 0.1));
  env->reset(1);
  const Pose2 before = env->state().ego_pose;
  try {
    env->step(Action{std::nan(""), 0.0});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite action"), std::string::npos);
  }
  EXPECT_THROW(env->step(Action{0.0, INFINITY}), std::invalid_argument);
  EXPECT_EQ(env->state().ego_pose.x, before.x);
  EXPECT_FALSE(env->step(Action{0.0, 0.0}).terminated);  // the env is still usable
}

std::vector<uint64_t> episode_hashes(DrivingEnv& env, uint64_t seed, int steps) {
  IdmMobilDriver driver;
  std::vector<uint64_t> hashes;
  auto obs = env.reset(seed);
  driver.begin_episode(env);
  hashes.push_back(hash_observation(obs));
  for (int k = 0; k < steps; ++k) {
    auto r = env.step(driver.act(env));
    hashes.push_back(hash_observation(r.obs));
    if (r.terminated || r.truncated) break;
  }
  return hashes;
}

TEST(DrivingEnv, SameSeedSameEpisode) {
  auto env = make_env(spec_of("roundabout_net", 0.2));
  const auto a = episode_hashes(*env, 7, 150);
  const auto other = episode_hashes(*env, 8, 150);
  const auto b = episode_hashes(*env, 7, 150);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, other);
}

TEST(DrivingEnv, BothBackendsGiveTheSameEpisode) {
  auto spec = spec_of("t_intersection_net", 0.2);
  auto lib = make_env(spec, BackendKind::kLibsumo);
  const auto a = episode_hashes(*lib, 11, 120);
  lib.reset();
  auto traci = make_env(spec, BackendKind::kTraci);
  const auto b = episode_hashes(*traci, 11, 120);
  EXPECT_EQ(a.size(), b.size());
  EXPECT_EQ(a, b);
}

TEST(DrivingEnv, DensityFillsTheTenMetreSlots) {
  // straight net: 6 lanes x 40 slots; the ego's spawn edge loses the slots around the ego
  for (double density : {0.1, 0.3}) {
    auto spec = spec_of("straight_net", density);
    auto env = make_env(spec);
    env->reset(4);
    const int count = env->traffic().background_count();
    const double expected = density * 240.0;
    EXPECT_NEAR(count, expected, 0.15 * expected + 4) << "density " << density;
    // respawn keeps it roughly steady
    for (int k = 0; k < 300; ++k) {
      auto r = env->step(Action{0.0, 0.0});
      if (r.terminated || r.truncated) break;
    }
    EXPECT_NEAR(env->traffic().background_count(), count, 0.35 * count + 3) << "density " << density;
  }
  auto env = make_env(spec_of("straight_net", 0.0));
  env->reset(4);
  EXPECT_EQ(env->traffic().background_count(), 0);
}

}  // namespace
}  // namespace lidarad::cosim
