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

/// Compiled procedural maps a provider keeps in memory by default (about 0.14 MB each on `mixed`):
/// enough for the 20 evaluation seeds a training run evaluates again and again. A miss costs a map
/// generation and a net parse (the net itself is cached on disk): the 10^6-step soak without a
/// cache made 2,326 of them, episodes included, in 197 s (docs/safety.md, "Soak").
inline constexpr int kDefaultMapCache = 32;

/// A provider of compiled scenarios for `spec` (one net, or one generated net per seed). For a
/// procedural map, the compiled scenarios of up to `map_cache` seeds are kept in memory (then all
/// are dropped and the cache refills); 0 keeps none, so memory stays flat when every episode has
/// a new seed (`lidarad eval --map-cache 0`).
cosim::ScenarioProvider make_provider(const cosim::ScenarioSpec& spec, int map_cache = kDefaultMapCache);

}  // namespace lidarad::apps
