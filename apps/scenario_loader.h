// Turns a scenario file into the provider the env needs (fixed nets now; procedural maps and
// imported logs through networks/).
#pragma once

#include <optional>
#include <string>

#include "cosim/scenario.h"
#include "networks/block_generator.h"

namespace lidarad::apps {

/// Loads `path`, applies a --density override (validated: 0 to 1) and returns the spec.
cosim::ScenarioSpec load_spec(const std::string& path, std::optional<double> density);

/// The block generator's options for a procedural map section (lanes / lane width "random").
networks::BlockGeneratorOptions generator_options(const cosim::MapSpec& map);

/// Where generated nets are cached: $LIDARAD_CACHE_DIR/nets, else $XDG_CACHE_HOME/lidarad/nets,
/// else ~/.cache/lidarad/nets.
std::string net_cache_dir();

/// A provider of compiled scenarios for `spec` (one net, or one generated net per seed).
cosim::ScenarioProvider make_provider(const cosim::ScenarioSpec& spec);

}  // namespace lidarad::apps
