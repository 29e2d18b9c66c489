// libFuzzer harness: a checkpoint's agent archive (LibTorch's zip reader and the agent's own
// reads) through apps::load_agent_checkpoint. The input is the PPO agent's ppo.pt; the harness
// rewrites the folder's checksums.json for it, so that inputs get past the checksum to the archive
// reader below (the checksum itself: tests/apps/run_dir_test.cpp). A load must end in an
// InputError or give an agent that acts; anything else is a finding.
// LIDARAD_FUZZ_SEED_DIR=dir makes the harness write the untrained agent's ppo.pt there first
// (fuzz/run.sh uses it as the seed).
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "apps/agent_policy.h"
#include "apps/run_dir.h"
#include "core/observation_spec.h"
#include "fuzz/fuzz_support.h"
#include "model/ppo.h"

namespace {

std::unique_ptr<lidarad::model::PpoAgent> make_agent() {
  lidarad::model::PpoOptions o;
  o.hidden_sizes = {8, 8};  // a small archive: more executions per second
  o.rollout_length = 64;
  return std::make_unique<lidarad::model::PpoAgent>(lidarad::ObservationSpec::metadrive(), o);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seed_dir = std::getenv("LIDARAD_FUZZ_SEED_DIR")) {
    const std::filesystem::path tmp = std::filesystem::path(seed_dir) / "agent.tmp";
    make_agent()->save(tmp.string());
    std::filesystem::rename(tmp / "ppo.pt", std::filesystem::path(seed_dir) / "ppo.pt");
    std::filesystem::remove_all(tmp);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::unique_ptr<lidarad::model::PpoAgent> agent = make_agent();
  const std::string archive = lidarad::fuzz::write_input(data, size, ".ckpt/agent/ppo.pt");
  const std::filesystem::path ck = std::filesystem::path(archive).parent_path().parent_path();
  std::filesystem::remove(ck / "trainer.json");
  lidarad::apps::write_checksums(ck.string());
  lidarad::fuzz::expect_input_errors_only([&] {
    lidarad::apps::load_agent_checkpoint(agent.get(), ck.string());
    std::vector<float> obs(static_cast<std::size_t>(lidarad::ObservationSpec::metadrive().dim()), 0.5f);
    agent->begin_episode();
    (void)agent->act(obs, false);
    (void)agent->act(obs, true);
  });
  return 0;
}
