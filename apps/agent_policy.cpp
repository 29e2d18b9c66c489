#include "apps/agent_policy.h"

#include <filesystem>

#include "cosim/error.h"

namespace lidarad::apps {

std::unique_ptr<Policy> make_agent_policy(const std::string& checkpoint_dir, const std::string&) {
  if (!std::filesystem::exists(checkpoint_dir)) throw InputError(checkpoint_dir + ": checkpoint directory not found");
  throw InputError(checkpoint_dir + ": evaluating trained agents needs the agents of `lidarad train`, which this build does not have yet");
}

}  // namespace lidarad::apps
