// Tests apps/agent_factory.cpp: every agent name builds with and without a config, options reach
// the agent, and misplaced or unknown options are refused.
#include "apps/agent_factory.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace lidarad::apps {
namespace {

const ObservationSpec kSpec = ObservationSpec::metadrive(240);

TEST(AgentFactory, EveryNameBuildsWithoutAConfig) {
  for (const auto& name : agent_names()) {
    SCOPED_TRACE(name);
    auto agent = make_agent(name, kSpec, YAML::Node(), 1, "cpu");
    ASSERT_NE(agent, nullptr);
    EXPECT_EQ(agent->name(), name);
  }
}

TEST(AgentFactory, WorldModelOptionsReachTheResolvedConfig) {
  // a plain world-model key for the two baselines (a regression: these were refused as if they
  // carried a lidar_ad mapping)
  for (const std::string name : {"dreamerv3", "r2dreamer", "lidar-ad"}) {
    SCOPED_TRACE(name);
    const auto cfg = YAML::Load("train_ratio: 32\nsize: cpu\n");
    EXPECT_NE(make_agent(name, kSpec, cfg, 2, "cpu"), nullptr);
    const auto resolved = resolved_agent_config(name, cfg, 2, "cpu");
    EXPECT_DOUBLE_EQ(resolved["train_ratio"].as<double>(), 32.0);
    EXPECT_EQ(resolved["seed"].as<uint64_t>(), 2u);
    EXPECT_EQ(resolved["lidar_ad"].IsDefined(), name == "lidar-ad");
  }
}

TEST(AgentFactory, LidarAdOptionsOnlyForLidarAdMethods) {
  const auto cfg = YAML::Load("lidar_ad:\n  arc:\n    horizon: 4\n");
  EXPECT_THROW(make_agent("dreamerv3", kSpec, cfg, 0, "cpu"), InputError);
  EXPECT_THROW(make_agent("r2dreamer", kSpec, cfg, 0, "cpu"), InputError);
  const auto resolved = resolved_agent_config("lidar-ad", cfg, 0, "cpu");
  EXPECT_EQ(resolved["lidar_ad"]["arc"]["horizon"].as<int>(), 4);
}

TEST(AgentFactory, UnknownNamesAndKeysAreInputErrors) {
  EXPECT_THROW(make_agent("dreamerv4", kSpec, YAML::Node(), 0, "cpu"), InputError);
  EXPECT_THROW(make_agent("dreamerv3", kSpec, YAML::Load("trian_ratio: 32\n"), 0, "cpu"), InputError);
  EXPECT_THROW(make_agent("sac", kSpec, YAML::Load("trian_ratio: 32\n"), 0, "cpu"), InputError);
}

}  // namespace
}  // namespace lidarad::apps
