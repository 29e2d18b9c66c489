// Tests apps/scenario_loader.cpp: every scenario file of scenarios/ loads, compiles (procedural
// nets generated and cached, logs imported) and runs an IDM+MOBIL episode; --density overrides.
#include "apps/scenario_loader.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "core/error.h"
#include "cosim/idm_mobil_driver.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

TEST(ScenarioLoader, EveryScenarioFileRunsAnIdmMobilEpisode) {
  for (const auto& entry : std::filesystem::directory_iterator(testing::repo_path("scenarios"))) {
    if (entry.path().extension() != ".yaml") continue;
    auto spec = load_spec(entry.path().string(), std::nullopt);
    if (!spec.map.scenarionet.empty() && testing::shared_data_dir().empty()) {
      const char* ci = std::getenv("CI");
      if (ci && std::string(ci) == "true") FAIL() << "../shared/data is missing (required in CI)";
      continue;
    }
    spec.horizon = 150;  // keep the suite short: the episode must run, not finish
    cosim::DrivingEnv env(make_provider(spec), cosim::EnvOptions{});
    cosim::IdmMobilDriver driver;
    env.reset(spec.eval_seeds.front());
    driver.begin_episode(env);
    int steps = 0;
    for (;; ++steps) {
      auto r = env.step(driver.act(env));
      if (r.terminated || r.truncated) break;
    }
    EXPECT_GT(steps, 10) << spec.name << " ended almost at once";
    EXPECT_GT(env.route().route_completion(), 0.05) << spec.name;
  }
}

TEST(ScenarioLoader, DensityOverride) {
  EXPECT_NEAR(load_spec(testing::scenario_path("mixed"), 0.3).density, 0.3, 1e-12);
  EXPECT_THROW(load_spec(testing::scenario_path("mixed"), 1.2), InputError);
  EXPECT_THROW(load_spec(testing::scenario_path("mixed"), -0.1), InputError);
}

TEST(ScenarioLoader, ProceduralMapsDifferPerSeedAndAreCompiledOnce) {
  const auto spec = load_spec(testing::scenario_path("mixed"), std::nullopt);
  auto provider = make_provider(spec);
  const auto a = provider(1);
  const auto b = provider(2);
  EXPECT_NE(a->net_file, b->net_file);
  EXPECT_EQ(provider(1).get(), a.get());
}

TEST(ScenarioLoader, MapCacheKeepsAtMostItsCapacityAndZeroKeepsNone) {
  const auto spec = load_spec(testing::scenario_path("mixed"), std::nullopt);
  auto none = make_provider(spec, 0);
  const auto a = none(1);
  const auto again = none(1);
  EXPECT_NE(again.get(), a.get());  // compiled anew: nothing was kept
  EXPECT_EQ(again->net_file, a->net_file);
  auto two = make_provider(spec, 2);
  const auto s1 = two(1);
  const auto s2 = two(2);
  EXPECT_EQ(two(1).get(), s1.get());
  EXPECT_EQ(two(2).get(), s2.get());
  (void)two(3);  // the cache is full: it is emptied, then holds seed 3
  EXPECT_NE(two(1).get(), s1.get());
}

}  // namespace
}  // namespace lidarad::apps
