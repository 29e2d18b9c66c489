#include "apps/scenarios_cmd.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include "apps/scenario_loader.h"
#include "core/error.h"
#include "networks/block_generator.h"
#include "networks/importers.h"

namespace lidarad::apps {
namespace fs = std::filesystem;

int scenarios_list(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a folder of scenario files");
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml") files.insert(e.path().string());
  for (const auto& f : files) {
    try {
      const auto s = cosim::load_scenario_spec(f);
      const std::string map = !s.map.net_file.empty() ? "net " + fs::path(s.map.net_file).filename().string()
                              : !s.map.scenarionet.empty() ? "scenarionet " + fs::path(s.map.scenarionet).filename().string()
                              : !s.map.blocks.empty() ? "blocks \"" + s.map.blocks + "\""
                                                      : std::to_string(s.map.num_blocks) + " random blocks";
      std::printf("%-22s %-44s density %.2f  %s\n", s.name.c_str(), map.c_str(), s.density, s.description.c_str());
    } catch (const InputError& e) {
      std::printf("%-22s ERROR %s\n", fs::path(f).stem().string().c_str(), e.what());
    }
  }
  return 0;
}

namespace {
void describe(const cosim::Scenario& sc, uint64_t seed) {
  const auto& map = *sc.map;
  int normal_edges = 0;
  for (const auto& e : map.edges()) normal_edges += !e.internal;
  std::printf("  seed %llu: net %s\n", static_cast<unsigned long long>(seed), sc.net_file.c_str());
  std::printf("    %d edges, %zu junctions, %zu candidate ego routes, %zu traffic routes\n", normal_edges,
              map.junctions().size(), sc.routes.size(), sc.traffic_routes.size());
  for (size_t r = 0; r < sc.routes.size() && r < 4; ++r) {
    double len = 0.0;
    std::string ids;
    for (int e : sc.routes[r]) {
      len += map.edge_length(e);
      ids += (ids.empty() ? "" : " ") + map.edge(e).id;
    }
    std::printf("    route %zu: %.0f m over %zu edges, %zu lanes at the start: %s\n", r, len, sc.routes[r].size(),
                map.edge(sc.routes[r].front()).lanes.size(), ids.c_str());
  }
  if (sc.log) std::printf("    log: %zu tracks, %d frames, SDC path %.1f m\n", sc.log->tracks.size(), sc.log->num_steps, sc.reference_cum_s.back());
}
}  // namespace

int scenarios_show(const std::string& file, const std::vector<uint64_t>& seeds) {
  const auto spec = load_spec(file, std::nullopt);
  std::printf("%s (%s)\n  %s\n", spec.name.c_str(), spec.file.c_str(), spec.description.c_str());
  std::printf("  traffic density %.2f (%s), horizon %d, %zu evaluation seeds, training seeds [%llu, %llu)\n", spec.density,
              cosim::to_string(spec.traffic_mode), spec.horizon, spec.eval_seeds.size(),
              static_cast<unsigned long long>(spec.train_seed_start),
              static_cast<unsigned long long>(spec.train_seed_start + spec.train_seed_count));
  auto provider = make_provider(spec);
  for (uint64_t seed : seeds) {
    if (spec.map.procedural()) {
      const auto o = generator_options(spec.map);
      const auto m = spec.map.blocks.empty() ? networks::generate_map(spec.map.num_blocks, seed, o)
                                             : networks::generate_map(spec.map.blocks, seed, o);
      std::printf("  seed %llu: blocks %s, route %.0f m (centre line)\n", static_cast<unsigned long long>(seed),
                  m.block_string.c_str(), m.route_length_m);
    }
    describe(*provider(seed), seed);
  }
  return 0;
}

int scenarios_build(const std::string& file, const std::vector<uint64_t>& seeds) {
  const auto spec = load_spec(file, std::nullopt);
  auto provider = make_provider(spec);
  for (uint64_t seed : seeds) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto sc = provider(seed);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("  seed %-6llu %.3f s  %s\n", static_cast<unsigned long long>(seed), secs, sc->net_file.c_str());
  }
  std::printf("nets cached under %s\n", net_cache_dir().c_str());
  return 0;
}

int run_import(const ImportCommand& c) {
  networks::ImportOptions o;
  o.out_dir = c.out_dir;
  o.name = c.name;
  o.from_edge = c.from_edge;
  o.to_edge = c.to_edge;
  o.reactive_traffic = c.reactive;
  std::vector<networks::ImportResult> results;
  if (c.kind == "osm") results.push_back(networks::import_osm(c.input, o));
  else if (c.kind == "opendrive") results.push_back(networks::import_opendrive(c.input, o));
  else if (c.kind == "scenarionet") results = networks::import_scenarionet(c.input, o);
  else throw InputError("unknown import kind '" + c.kind + "' (expected osm, opendrive or scenarionet)");
  for (const auto& r : results) {
    std::printf("%s: %d edges, %d junctions, %d roundabouts, %d traffic lights; route %zu edges, %.0f m; %.2f s\n",
                r.name.c_str(), r.num_edges, r.num_junctions, r.num_roundabouts, r.num_traffic_lights, r.route_edges.size(),
                r.route_length_m, r.import_seconds);
    std::printf("  net      %s\n  scenario %s\n", r.net_file.c_str(), r.scenario_file.c_str());
    if (!r.tracks_file.empty()) std::printf("  tracks   %s (%d tracks)\n", r.tracks_file.c_str(), r.num_tracks);
    for (const auto& n : r.notes) std::printf("  note: %s\n", n.c_str());
  }
  return 0;
}

}  // namespace lidarad::apps
