// Tests apps/agent_policy.cpp: a checkpoint loads through its checksums, and a crafted archive
// that crashes LibTorch's reader (found by fuzz_checkpoint) is an InputError, not a crash.
#include "apps/agent_policy.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "apps/run_dir.h"
#include "core/error.h"
#include "model/ppo.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

// the agent of fuzz/fuzz_checkpoint.cpp (its regression inputs are archives of this agent)
std::unique_ptr<model::PpoAgent> fuzz_agent() {
  model::PpoOptions o;
  o.hidden_sizes = {8, 8};
  o.rollout_length = 64;
  return std::make_unique<model::PpoAgent>(ObservationSpec::metadrive(), o);
}

TEST(AgentPolicy, CraftedArchivesThatCrashLibTorchAreInputErrors) {
  const fs::path ck = testing::temp_dir("agent_policy_crafted") + "/step_1";
  auto agent = fuzz_agent();
  agent->save((ck / "agent").string());
  write_checksums(ck.string());
  EXPECT_NO_THROW(load_agent_checkpoint(agent.get(), ck.string()));  // the intact archive loads

  int files = 0;
  for (const auto& e : fs::directory_iterator(testing::repo_path("fuzz/regressions/fuzz_checkpoint"))) {
    fs::copy_file(e.path(), ck / "agent" / "ppo.pt", fs::copy_options::overwrite_existing);
    write_checksums(ck.string());  // crafted: its checksums match
    try {
      load_agent_checkpoint(agent.get(), ck.string());
      ADD_FAILURE() << e.path() << ": loaded";
    } catch (const InputError& err) {
      EXPECT_NE(std::string(err.what()).find(ck.string() + ": "), std::string::npos) << err.what();
      ::testing::Test::RecordProperty("message_" + std::to_string(files), err.what());
    }
    ++files;
  }
  EXPECT_GE(files, 1);
  fs::remove_all(ck.parent_path());
}

}  // namespace
}  // namespace lidarad::apps
