#include "apps/agent_policy.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/run_dir.h"
#include "core/error.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

class AgentPolicy final : public Policy {
 public:
  // `averaged`: the agent acts (and diagnoses) with its averaged actor, else with its actor, while
  // this policy acts; the choice is set again at every episode start and action, so policies of
  // one agent whose lifetimes overlap (train's protocol and diagnostic evaluations) each act with
  // their own actor
  AgentPolicy(model::Agent* agent, std::unique_ptr<model::Agent> owned, bool explore, bool averaged)
      : agent_(agent), owned_(std::move(owned)), explore_(explore), averaged_(averaged) {
    agent_->use_averaged_actor(averaged_);
  }
  ~AgentPolicy() override { agent_->use_averaged_actor(false); }
  AgentPolicy(const AgentPolicy&) = delete;
  AgentPolicy& operator=(const AgentPolicy&) = delete;
  std::string name() const override { return agent_->name(); }
  void begin_episode(const cosim::DrivingEnv&) override {
    agent_->use_averaged_actor(averaged_);
    agent_->begin_episode();
  }
  Action act(const cosim::DrivingEnv&, const std::vector<float>& obs) override {
    agent_->use_averaged_actor(averaged_);
    const model::ActOutput out = agent_->act(obs, explore_);
    residual_ = out.residual;
    return out.action.is_finite() ? out.action : Action{};
  }
  model::Agent* agent() override { return agent_; }
  std::array<double, 2> residual() const override { return residual_; }

 private:
  model::Agent* agent_;
  std::unique_ptr<model::Agent> owned_;  // set when the policy owns a loaded agent
  bool explore_;                          // sample the training (exploring) policy instead of its mode
  bool averaged_;                         // act with the agent's averaged actor
  std::array<double, 2> residual_{0.0, 0.0};  // of the latest act()
};

// A trial load of `dir` in a child process: 0 when it loaded, 3 when it threw (the caller's own
// load then gives the message), anything else when the child crashed (or could not be made: -1).
int trial_load_in_child(model::Agent* agent, const std::string& dir) {
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    int code = 0;
    try {
      agent->load(dir);
    } catch (...) {
      code = 3;
    }
    ::_exit(code);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 255;
}

}  // namespace

void load_agent_checkpoint(model::Agent* agent, const std::string& checkpoint_dir) {
  verify_checksums(checkpoint_dir);
  // LibTorch's archive reader crashes on some crafted archives (fuzz_checkpoint found a SEGV in
  // torch::jit::ScriptTypeParser on a mutated type name in data.pkl). The checksums rule out a
  // damaged file, not a crafted one whose checksums.json was rewritten to match, so the archive
  // is first loaded in a child process: a crash there is an InputError here. Costs a second load.
  const int trial = trial_load_in_child(agent, (fs::path(checkpoint_dir) / "agent").string());
  if (trial != 0 && trial != 3 && trial != -1)
    throw InputError(checkpoint_dir + ": the checkpoint crashes LibTorch's archive reader (a trial load in a child process "
                     "ended with status " + std::to_string(trial) + "); it was not written by lidarad as it is");
  try {
    agent->load((fs::path(checkpoint_dir) / "agent").string());
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // LibTorch's reader (c10::Error) and the agents' own checks (std::runtime_error)
    throw InputError(checkpoint_dir + ": cannot load the agent: " + e.what());
  }
}

namespace {

// whether `which` resolves to the averaged actor of `agent` (explore: the sampled policy)
bool acts_averaged(const model::Agent& agent, bool explore, WhichActor which) {
  if (which == WhichActor::evaluated) return !explore && agent.evaluates_averaged_actor();
  return which == WhichActor::averaged;
}

}  // namespace

std::unique_ptr<Policy> agent_as_policy(model::Agent* agent, bool explore, WhichActor which) {
  if (which == WhichActor::averaged && !agent->supports_averaged_actor())
    throw InputError("the '" + agent->name() + "' agent keeps no averaged actor (a world model with actor_average_rate > 0 does)");
  return std::make_unique<AgentPolicy>(agent, nullptr, explore, acts_averaged(*agent, explore, which));
}

std::unique_ptr<Policy> make_agent_policy(const std::string& checkpoint, const std::string& expected_name, bool explore,
                                          WhichActor which) {
  // accepted: a run directory (its latest checkpoint) or one checkpoint directory of a run
  const CheckpointRef ref = resolve_checkpoint(checkpoint);
  const fs::path cfg = ref.run.config();
  const fs::path ck = ref.checkpoint;
  const YAML::Node config = load_agent_config(cfg.string());
  std::string agent_name;
  uint64_t seed = 0;
  std::string device;
  try {
    agent_name = config["train"]["agent"].as<std::string>();
    seed = config["train"]["seed"].as<uint64_t>();
    device = config["train"]["device"].as<std::string>("cpu");
  } catch (const YAML::Exception& e) {
    throw InputError(at_location(cfg.string(), e.mark.line + 1, "expected train.agent, train.seed and train.device: " + e.msg));
  }
  if (!expected_name.empty() && expected_name != "idm-mobil" && expected_name != agent_name)
    throw InputError(checkpoint + " holds a '" + agent_name + "' agent, not '" + expected_name + "'");
  const auto spec = ObservationSpec::metadrive();
  auto agent = make_agent(agent_name, spec, config["agent"], seed, device);
  load_agent_checkpoint(agent.get(), ck.string());
  if (which == WhichActor::averaged && !agent->supports_averaged_actor())
    throw InputError(checkpoint + ": its '" + agent_name + "' agent keeps no averaged actor (it was trained without "
                     "actor_average_rate > 0)");
  const bool averaged = acts_averaged(*agent, explore, which);
  model::Agent* raw = agent.get();
  return std::make_unique<AgentPolicy>(raw, std::move(agent), explore, averaged);
}

}  // namespace lidarad::apps
