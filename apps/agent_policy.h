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

/// Which of an agent's actors a policy acts with.
enum class WhichActor {
  evaluated,  ///< the agent's evaluated policy: its averaged actor when it evaluates that
              ///< (model::Agent::evaluates_averaged_actor()) and explore is off, else its actor
  actor,      ///< the actor it trains (and acts with in training)
  averaged,   ///< its averaged actor (InputError when it keeps none)
};

/// An agent as an evaluation policy; `agent` must outlive it. explore = false (the evaluation
/// protocol) acts with the policy's mode; true samples the training policy, as a diagnostic of what
/// the agent explores with. `which` picks the actor; the agent acts with its averaged actor while
/// the policy lives when that is the one picked. A non-finite action is replaced by [0, 0].
std::unique_ptr<Policy> agent_as_policy(model::Agent* agent, bool explore = false,
                                        WhichActor which = WhichActor::evaluated);

/// Loads checkpoint folder `checkpoint_dir` (runs/NAME/checkpoints/step_N) into `agent`: its
/// checksums are verified first (apps/run_dir.h), then the agent's own archives are read; any
/// failure (a damaged, truncated or foreign file, a tensor of the wrong shape) is an InputError
/// naming the folder.
void load_agent_checkpoint(model::Agent* agent, const std::string& checkpoint_dir);

/// Loads the agent saved in `checkpoint_dir`; `expected_name` (if not "" or "idm-mobil") must
/// match the saved agent's name. Throws InputError for a missing or unreadable checkpoint, and
/// with WhichActor::averaged for an agent without an averaged actor.
std::unique_ptr<Policy> make_agent_policy(const std::string& checkpoint_dir, const std::string& expected_name,
                                          bool explore = false, WhichActor which = WhichActor::evaluated);

}  // namespace lidarad::apps
