// Builds any learned agent by name, with its options from YAML (unknown keys are errors).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/observation_spec.h"
#include "model/agent.h"

namespace lidarad::apps {

/// Reads an agent option file (`train --config FILE`, or a run's config.yaml): YAML::LoadFile with
/// every failure an InputError naming the file (and the line, for malformed YAML).
YAML::Node load_agent_config(const std::string& path);

/// The agent names `lidarad train --agent` accepts.
std::vector<std::string> agent_names();

/// Creates agent `name` for observations laid out as `spec`. `config` holds the agent's options
/// (may be null for the defaults); `seed` and `device` override the config's. Throws InputError
/// for an unknown name or option.
std::unique_ptr<model::Agent> make_agent(const std::string& name, const ObservationSpec& spec, const YAML::Node& config,
                                         uint64_t seed, const std::string& device);

/// The resolved options of agent `name` (defaults + config) as YAML, for config.yaml.
YAML::Node resolved_agent_config(const std::string& name, const YAML::Node& config, uint64_t seed,
                                 const std::string& device);

}  // namespace lidarad::apps
