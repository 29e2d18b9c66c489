#include "apps/scenario_loader.h"

#include <algorithm>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/error.h"
#include "networks/block_generator.h"
#include "networks/importers.h"
#include "networks/net_cache.h"

namespace lidarad::apps {

cosim::ScenarioSpec load_spec(const std::string& path, std::optional<double> density) {
  auto spec = cosim::load_scenario_spec(path);
  if (density) {
    if (!(*density >= 0.0 && *density <= 1.0))
      throw InputError("--density " + std::to_string(*density) + " is out of range (expected 0 to 1)");
    spec.density = *density;
  }
  return spec;
}

std::string net_cache_dir() {
  if (const char* dir = std::getenv("LIDARAD_CACHE_DIR")) return std::string(dir) + "/nets";
  if (const char* xdg = std::getenv("XDG_CACHE_HOME")) return std::string(xdg) + "/lidarad/nets";
  if (const char* home = std::getenv("HOME")) return std::string(home) + "/.cache/lidarad/nets";
  return (std::filesystem::temp_directory_path() / "lidarad-nets").string();
}

networks::BlockGeneratorOptions generator_options(const cosim::MapSpec& m) {
  networks::BlockGeneratorOptions o;
  if (m.lanes == 0) {
    o.random_lanes = true;
  } else {
    o.lanes = m.lanes;
  }
  if (m.lane_width <= 0.0) {
    o.random_lane_width = true;
  } else {
    o.lane_width_m = m.lane_width;
  }
  o.traffic_lights = m.traffic_lights;
  return o;
}

cosim::ScenarioProvider make_provider(const cosim::ScenarioSpec& spec, int map_cache) {
  if (!spec.map.scenarionet.empty()) {
    // imported logs: each scenario of the file or folder is imported once (into the cache) and
    // compiled; the episode seed picks the scenario (seed mod count)
    networks::ImportOptions io;
    io.out_dir = (std::filesystem::path(net_cache_dir()).parent_path() / "scenarionet" /
                  std::filesystem::path(spec.map.scenarionet).filename())
                     .string();
    io.reactive_traffic = spec.reactive;
    const auto imported = networks::import_scenarionet(spec.map.scenarionet, io);
    std::vector<std::shared_ptr<const cosim::Scenario>> scenarios;
    for (const auto& r : imported) {
      auto s = cosim::load_scenario_spec(r.scenario_file);
      s.reactive = spec.reactive;
      s.density = spec.density;
      s.eval_seeds = spec.eval_seeds;
      s.train_seed_start = spec.train_seed_start;
      s.train_seed_count = spec.train_seed_count;
      s.name = spec.name;
      scenarios.push_back(cosim::Scenario::compile(s, s.map.net_file));
    }
    return [scenarios](uint64_t seed) { return scenarios[seed % scenarios.size()]; };
  }
  if (!spec.map.procedural()) return cosim::fixed_net_provider(spec);
  // procedural: one generated (and cached) net per seed, compiled once and kept
  const auto options = generator_options(spec.map);
  // fail early on a bad block string or option, before any episode runs
  if (!spec.map.blocks.empty()) networks::generate_map(spec.map.blocks, 0, options);
  const std::string cache = net_cache_dir();
  auto compiled = std::make_shared<std::map<uint64_t, std::shared_ptr<const cosim::Scenario>>>();
  const std::size_t capacity = static_cast<std::size_t>(std::max(0, map_cache));
  return [spec, options, cache, compiled, capacity](uint64_t seed) {
    auto it = compiled->find(seed);
    if (it != compiled->end()) return it->second;
    const auto map = spec.map.blocks.empty() ? networks::generate_map(spec.map.num_blocks, seed, options)
                                             : networks::generate_map(spec.map.blocks, seed, options);
    const auto net = networks::build_net(map, cache);
    cosim::ScenarioSpec per_seed = spec;
    if (per_seed.route_edges.empty() && per_seed.route_from.empty()) per_seed.route_edges = map.route_edges;
    auto scenario = cosim::Scenario::compile(per_seed, net.net_path, networks::block_traffic(map));
    if (capacity == 0) return scenario;
    if (compiled->size() >= capacity) compiled->clear();  // bound the memory of long runs
    (*compiled)[seed] = scenario;
    return scenario;
  };
}

}  // namespace lidarad::apps
