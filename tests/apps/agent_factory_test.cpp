// Tests apps/agent_factory.cpp: every agent name builds with and without a config, options reach
// the agent, and misplaced or unknown options are refused.
#include "apps/agent_factory.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>
#include <gtest/gtest.h>

#include "core/error.h"
#include "support/test_paths.h"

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

// Every recipe and trial file under configs/cpu resolves for the agent its name gives (a recipe is
// named after its agent; a trial starts with dv3_, r2_ or lad_): a key the agent does not have, or
// a value out of range, fails here instead of an hour into a run.
TEST(AgentFactory, EveryCheckedInRecipeAndTrialResolves) {
  const std::vector<std::pair<std::string, std::string>> prefixes = {
      {"dreamerv3", "dreamerv3"}, {"r2dreamer", "r2dreamer"}, {"lidar-ad", "lidar-ad"}, {"sac", "sac"},
      {"ppo", "ppo"},             {"dv3_", "dreamerv3"},      {"r2_", "r2dreamer"},     {"lad_", "lidar-ad"}};
  int files = 0;
  for (const std::string dir : {"configs/cpu", "configs/cpu/trials"}) {
    for (const auto& entry : std::filesystem::directory_iterator(testing::repo_path(dir))) {
      if (entry.path().extension() != ".yaml") continue;
      const std::string stem = entry.path().stem().string();
      SCOPED_TRACE(entry.path().string());
      std::string agent;
      for (const auto& [prefix, name] : prefixes)
        if (stem.rfind(prefix, 0) == 0) agent = name;
      ASSERT_FALSE(agent.empty()) << "no agent for this file name";
      const YAML::Node resolved = resolved_agent_config(agent, load_agent_config(entry.path().string()), 1, "cpu");
      EXPECT_TRUE(resolved.IsMap());
      ++files;
    }
  }
  EXPECT_GE(files, 20);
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

// fuzz_agent_options found: a YAML complex key (`? eps: …`, a map as a key) inside an option map
// let yaml-cpp's BadConversion escape (exit 1, no file named). Every input of
// fuzz/regressions/fuzz_agent_options/ (first byte: the agent, as the harness reads it) and the
// hand-written cases must be InputErrors.
TEST(AgentFactory, ComplexYamlKeysAreInputErrors) {
  namespace fs = std::filesystem;
  const std::string dir = testing::temp_dir("agent_factory_complex_key");
  const auto names = agent_names();
  int files = 0;
  for (const auto& e : fs::directory_iterator(testing::repo_path("fuzz/regressions/fuzz_agent_options"))) {
    std::ifstream in(e.path(), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_FALSE(bytes.empty());
    const std::string yaml = dir + "/input.yaml";
    std::ofstream(yaml, std::ios::binary) << bytes.substr(1);
    const std::string& name = names[static_cast<unsigned char>(bytes[0]) % names.size()];
    EXPECT_THROW(resolved_agent_config(name, load_agent_config(yaml), 0, "cpu"), InputError) << e.path() << " as " << name;
    ++files;
  }
  EXPECT_GE(files, 1);
  for (const std::string& text : {std::string("lidar_ad:\n  rawm:\n    ? eps: 1\n"), std::string("? [a, b]: 1\n")}) {
    const std::string yaml = dir + "/hand.yaml";
    std::ofstream(yaml) << text;
    try {
      resolved_agent_config("lidar-ad", load_agent_config(yaml), 0, "cpu");
      ADD_FAILURE() << text;
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find("a key must be a plain name (line "), std::string::npos) << err.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lidarad::apps
