// A trained agent (a checkpoint directory written by `lidarad train`) as an evaluation policy.
#pragma once

#include <memory>
#include <string>

#include "apps/policy.h"

namespace lidarad {
namespace model {
class Agent;
}
}  // namespace lidarad

namespace lidarad::apps {

/// An agent as a deterministic (explore = false) evaluation policy; `agent` must outlive it. A
/// non-finite action is replaced by [0, 0].
std::unique_ptr<Policy> agent_as_policy(model::Agent* agent);

/// Loads the agent saved in `checkpoint_dir`; `expected_name` (if not "" or "idm-mobil") must
/// match the saved agent's name. Throws InputError for a missing or unreadable checkpoint.
std::unique_ptr<Policy> make_agent_policy(const std::string& checkpoint_dir, const std::string& expected_name);

}  // namespace lidarad::apps
