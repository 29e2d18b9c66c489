#include "apps/scenarios_cmd.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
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

CLI::App* add_import_command(CLI::App* app, ImportCommand* c) {
  networks::ImportOptions& o = c->options;
  auto* im = app->add_subcommand("import", "import a real road network as a SUMO net plus a scenario YAML "
                                           "(docs/importers.md)");
  im->add_option("kind", c->kind, "osm | opendrive | scenarionet")->required()->check(CLI::IsMember({"osm", "opendrive", "scenarionet"}));
  im->add_option("input", c->input, "OSM / OpenDRIVE file, or a ScenarioNet .pkl or dataset folder")->required();
  im->add_option("--out", o.out_dir, "output folder for the net, the scenario YAML and tracks")->required();
  im->add_option("--name", o.name, "scenario name [a-z0-9_]+ (default: from the file name; a ScenarioNet folder: a prefix)");
  im->add_option("--from", o.from_edge, "route start edge (with --to; default: an automatic route)");
  im->add_option("--to", o.to_edge, "route end edge (with --from)");
  auto* route = im->add_option_group("route and horizon", "OSM / OpenDRIVE");
  route->add_option("--route-sources", o.route_sample_sources, "automatic route: Dijkstra from at most this many source edges")->capture_default_str();
  const std::map<std::string, networks::RouteFit> fits{{"fits-horizon", networks::RouteFit::kRouteFitsHorizon},
                                                      {"from-route", networks::RouteFit::kHorizonFromRoute}};
  route->add_option("--route-fit", o.route_fit, "fits-horizon: the longest route the horizon covers at --planning-speed; "
                                               "from-route: the longest route, horizon from its length")
      ->transform(CLI::CheckedTransformer(fits).description(""))->type_name("{fits-horizon,from-route}")->default_str("fits-horizon");
  route->add_option("--horizon", o.horizon_steps, "task.horizon in env steps of 0.1 s (with --route-fit fits-horizon)")->capture_default_str();
  route->add_option("--planning-speed", o.planning_speed_mps, "m/s a driver keeps over a route (sizes route or horizon)")->capture_default_str();
  route->add_option("--min-turn-radius", o.min_turn_radius_m, "m, routes avoid sharper edges and junction turns (0: no limit)")->capture_default_str();
  route->add_option("--min-edge-length", o.min_route_edge_length_m, "m, routes use no shorter edge (0: every edge)")->capture_default_str();
  route->add_option("--min-end-edge-length", o.min_end_edge_length_m, "m, an automatic route starts and ends on edges at least this long")->capture_default_str();
  route->add_option("--yield-penalty", o.yield_turn_penalty_m, "m of route an automatic route gives up to avoid one turn that gives way at an unsignalised junction (0: the longest route)")->capture_default_str();
  route->add_option("--spawn-position", o.spawn_position_m, "m from the start of the first route edge")->capture_default_str();
  auto* geometry = im->add_option_group("geometry", "netconvert and the net's shape");
  geometry->add_option("--smooth-min-turn", o.smooth_min_turn_deg, "deg, OSM / OpenDRIVE: vertices turning more become arcs (<= 0: off)")->capture_default_str();
  geometry->add_option("--junction-radius", o.junction_corner_radius_m, "m, OSM / OpenDRIVE: netconvert --default.junctions.radius")->capture_default_str();
  const std::map<std::string, networks::TrafficSide> sides{{"auto", networks::TrafficSide::kAuto},
                                                          {"right", networks::TrafficSide::kRight},
                                                          {"left", networks::TrafficSide::kLeft}};
  geometry->add_option("--traffic-side", o.traffic_side, "auto | right | left (left: netconvert --lefthand)")
      ->transform(CLI::CheckedTransformer(sides).description(""))->type_name("{auto,right,left}")->default_str("auto");
  geometry->add_option("--lane-width", o.default_lane_width_m, "m, ScenarioNet: lane width where the log gives none")->capture_default_str();
  geometry->add_option("--junction-half-size", o.junction_half_size_m, "m, ScenarioNet: square junction shapes (<= 0: netconvert's)")->capture_default_str();
  auto* log = im->add_option_group("scenarionet", "log scenarios");
  log->add_flag("--reactive", o.reactive_traffic, "hand moving log vehicles to SUMO's IDM (traffic.reactive)");
  log->add_option("--min-sdc-moving-dist", o.min_sdc_moving_dist_m, "m, refuse logs whose SDC moves less (0: import every log)")->capture_default_str();
  log->add_option("--max-lateral-dist", o.max_lateral_dist_m, "m, task.max_lateral_dist written to the YAML")->capture_default_str();
  log->add_option("--success-rc", o.success_route_completion, "task.success_route_completion written to the YAML, (0, 1]")->capture_default_str();
  log->add_option("--python", o.python, "interpreter for networks/scenarionet_reader.py (needs numpy)")->capture_default_str();
  log->add_option("--reader-script", o.reader_script, "the reader script (default: the source tree's)");
  im->add_flag("--keep-intermediate", o.keep_intermediate, "keep netconvert's inputs and log in <out>/<name>.import/");
  return im;
}

int run_import(const ImportCommand& c) {
  const networks::ImportOptions& o = c.options;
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
