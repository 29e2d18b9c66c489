#include "apps/agent_factory.h"

#include <filesystem>
#include <stdexcept>

#include "core/error.h"
#include "model/lidar_ad_agent.h"
#include "model/lidar_ad_options.h"
#include "model/ppo.h"
#include "model/wm_agent.h"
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

// world-model agents: the config holds WorldModelOptions keys, plus a `lidar_ad:` mapping of
// LidarAdOptions for the LIDAR-AD methods
struct WorldModelConfig {
  model::wm::WorldModelOptions wm;
  model::LidarAdOptions lidar_ad;
};

WorldModelConfig world_model_config(const std::string& name, const YAML::Node& config, uint64_t seed,
                                    const std::string& device) {
  try {
    YAML::Node wm_node = YAML::Node(YAML::NodeType::Map);
    // a default-constructed YAML::Node is a defined null node, so presence is tracked apart
    YAML::Node lidar_node;
    bool has_lidar_node = false;
    if (config && config.IsMap()) {
      for (const auto& kv : config) {
        if (!kv.first.IsScalar())
          throw std::invalid_argument("a key must be a plain name (line " + std::to_string(kv.first.Mark().line + 1) + ")");
        const auto key = kv.first.Scalar();
        if (key == "lidar_ad") {
          lidar_node = kv.second;
          has_lidar_node = true;
        } else {
          wm_node[key] = kv.second;
        }
      }
    }
    const bool lidar = model::is_lidar_ad_method(name);
    if (has_lidar_node && !lidar) throw std::invalid_argument("'lidar_ad' options are only for the lidar-ad methods");
    WorldModelConfig c;
    c.wm = model::wm::WorldModelOptions::from_yaml(wm_node);
    if (!lidar) c.wm.method = name;
    c.wm.seed = seed;
    c.wm.device = device;
    c.wm.validate();
    if (has_lidar_node) c.lidar_ad = model::lidar_ad_options_from_yaml(lidar_node);
    return c;
  } catch (const std::invalid_argument& e) {
    throw InputError("agent '" + name + "' options: " + e.what());
  }
}

}  // namespace

YAML::Node load_agent_config(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": agent config file not found");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    throw InputError(at_location(path, e.mark.line + 1, "malformed YAML: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": cannot read YAML: " + e.msg);
  }
}

std::vector<std::string> agent_names() {
  std::vector<std::string> names = {"sac", "ppo", "dreamerv3", "r2dreamer"};
  for (const auto& m : model::lidar_ad_methods()) names.push_back(m.name);
  return names;
}

std::unique_ptr<model::Agent> make_agent(const std::string& name, const ObservationSpec& spec, const YAML::Node& config,
                                         uint64_t seed, const std::string& device) {
  if (name == "sac") return std::make_unique<model::SacAgent>(spec, options_from<model::SacOptions>(config, seed, device, name));
  if (name == "ppo") return std::make_unique<model::PpoAgent>(spec, options_from<model::PpoOptions>(config, seed, device, name));
  if (name == "dreamerv3" || name == "r2dreamer")
    return std::make_unique<model::wm::WorldModelAgent>(spec, world_model_config(name, config, seed, device).wm);
  if (model::is_lidar_ad_method(name)) {
    const auto c = world_model_config(name, config, seed, device);
    try {
      return model::make_lidar_ad_agent(name, spec, c.wm, c.lidar_ad);
    } catch (const std::invalid_argument& e) {
      throw InputError("agent '" + name + "': " + e.what());
    }
  }
  std::string list;
  for (const auto& n : agent_names()) list += (list.empty() ? "" : ", ") + n;
  throw InputError("unknown agent '" + name + "' (expected one of: " + list + ")");
}

YAML::Node resolved_agent_config(const std::string& name, const YAML::Node& config, uint64_t seed, const std::string& device) {
  if (name == "sac") return options_from<model::SacOptions>(config, seed, device, name).to_yaml();
  if (name == "ppo") return options_from<model::PpoOptions>(config, seed, device, name).to_yaml();
  if (name == "dreamerv3" || name == "r2dreamer" || model::is_lidar_ad_method(name)) {
    const auto c = world_model_config(name, config, seed, device);
    YAML::Node out = YAML::Load(c.wm.to_yaml());
    if (model::is_lidar_ad_method(name)) out["lidar_ad"] = YAML::Load(model::lidar_ad_options_to_yaml_string(c.lidar_ad));
    return out;
  }
  throw InputError("unknown agent '" + name + "'");
}

}  // namespace lidarad::apps
