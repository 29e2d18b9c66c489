#include "apps/agent_factory.h"

#include <stdexcept>

#include "cosim/error.h"
#include "model/ppo.h"
#include "model/sac.h"

namespace lidarad::apps {
namespace {

template <typename Options>
Options options_from(const YAML::Node& config, uint64_t seed, const std::string& device, const std::string& name) {
  try {
    Options o = config && !config.IsNull() ? Options::from_yaml(config) : Options{};
    o.seed = seed;
    o.device = device;
    o.validate();
    return o;
  } catch (const std::invalid_argument& e) {
    throw InputError("agent '" + name + "' options: " + e.what());
  }
}

}  // namespace

std::vector<std::string> agent_names() { return {"sac", "ppo"}; }

std::unique_ptr<model::Agent> make_agent(const std::string& name, const ObservationSpec& spec, const YAML::Node& config,
                                         uint64_t seed, const std::string& device) {
  if (name == "sac") return std::make_unique<model::SacAgent>(spec, options_from<model::SacOptions>(config, seed, device, name));
  if (name == "ppo") return std::make_unique<model::PpoAgent>(spec, options_from<model::PpoOptions>(config, seed, device, name));
  std::string list;
  for (const auto& n : agent_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown agent '" + name + "' (expected one of: " + list + ")");
}

YAML::Node resolved_agent_config(const std::string& name, const YAML::Node& config, uint64_t seed, const std::string& device) {
  if (name == "sac") return options_from<model::SacOptions>(config, seed, device, name).to_yaml();
  if (name == "ppo") return options_from<model::PpoOptions>(config, seed, device, name).to_yaml();
  throw InputError("unknown agent '" + name + "'");
}

}  // namespace lidarad::apps
