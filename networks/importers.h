// Importers that turn real road networks (OpenStreetMap, OpenDRIVE, ScenarioNet logs) into SUMO
// nets plus scenario YAML files (see docs/importers.md and the scenario schema).
//
// Frames and units: every coordinate is in the SUMO net's frame (x east, y north, metres, after
// netconvert's offset); headings are radians counter-clockwise from +x; speeds m/s; times s.
#pragma once

#include "core/track_log.h"  // the tracks file an import writes (read with load_track_log)

#include <cstddef>
#include <string>
#include <vector>

namespace lidarad::networks {

/// Traffic side of an imported net (netconvert's --lefthand).
enum class TrafficSide {
  kAuto,   ///< detected from antiparallel lane pairs (right when undecided)
  kRight,  ///< right-hand traffic
  kLeft,   ///< left-hand traffic (netconvert --lefthand)
};

/// How an OSM / OpenDRIVE import makes the route and the episode horizon fit each other.
enum class RouteFit {
  kRouteFitsHorizon,  ///< the automatic route is the longest one that planning_speed_mps covers
                      ///< within horizon_steps; task.horizon = horizon_steps (a longer user
                      ///< route raises the horizon to what it needs, noted)
  kHorizonFromRoute,  ///< the longest route; task.horizon = the steps it takes at
                      ///< planning_speed_mps
};

/// Options of every importer. Defaults are documented per field.
struct ImportOptions {
  /// Folder that receives <name>.net.xml, <name>.yaml (and <name>.tracks.json); created if
  /// missing. Required (empty is an error).
  std::string out_dir;
  /// Scenario name, [a-z0-9_]+. Default (empty): the input file's stem, lower-cased, other
  /// characters replaced by '_'. For a ScenarioNet folder a non-empty name is a prefix:
  /// <name>_<stem of each scenario file>.
  std::string name;
  /// Route start / end edge (SUMO edge ids of the imported net). Both empty (default): OSM and
  /// OpenDRIVE pick the longest drivable route automatically, ScenarioNet follows the SDC's log.
  /// Both set: the shortest path from from_edge to to_edge (an error if they do not connect).
  /// Exactly one set is an error.
  std::string from_edge;
  std::string to_edge;
  /// Automatic route (OSM / OpenDRIVE): Dijkstra runs from at most this many source edges, taken
  /// evenly from the passenger edges sorted by id (all edges when the net has fewer). >= 1.
  int route_sample_sources = 256;
  /// OSM / OpenDRIVE: route and horizon (see RouteFit). Default: the route fits the horizon.
  RouteFit route_fit = RouteFit::kRouteFitsHorizon;
  /// OSM / OpenDRIVE: task.horizon written to the YAML (env steps of 0.1 s; MetaDrive's 1000)
  /// under kRouteFitsHorizon. >= 10.
  int horizon_steps = 1000;
  /// OSM / OpenDRIVE: mean speed a driver is expected to keep over a route, m/s (junctions,
  /// bends and traffic included; IDM+MOBIL cruises at 13.9 m/s). Sizes the route
  /// (kRouteFitsHorizon) or the horizon (kHorizonFromRoute). > 0.
  double planning_speed_mps = 4.0;
  /// OSM / OpenDRIVE: replace each polyline vertex of an edge that turns by more than this
  /// (degrees) by a circular arc tangent to both segments (the largest that fits between the
  /// neighbouring vertices), so lanes bend like MetaDrive's arcs instead of kinking. <= 0 keeps
  /// netconvert's geometry unchanged. Default 2 deg.
  double smooth_min_turn_deg = 2.0;
  /// OSM / OpenDRIVE: netconvert --default.junctions.radius, the kerb radius at junction corners
  /// that shapes junctions and their turning lanes, m. netconvert's default, 4 m, makes turns
  /// too tight for a car to stay on the drivable surface (docs/importers.md). > 0. Default 8 m.
  double junction_corner_radius_m = 8.0;
  /// OSM / OpenDRIVE: routes (automatic and user) use no edge and no junction turn whose path
  /// bends more sharply than this radius: heading change across 4 m of lane, junction lanes
  /// included (netconvert leaves some turns as a corner between straight junction lanes). m;
  /// 0: no limit. Default 5 m.
  double min_turn_radius_m = 5.0;
  /// OSM / OpenDRIVE: routes use no edge shorter than this, m. netconvert leaves edges of
  /// 0.2-0.3 m between joined OSM junctions (inside roundabouts, at slip roads) that a 4.5 m
  /// car cannot be placed on consistently (SUMO 1.15 fails an assertion in
  /// MSVehicle::getBackPositionOnLane, and the ego stalls there). 0: every edge. Default 1 m.
  double min_route_edge_length_m = 1.0;
  /// OSM / OpenDRIVE: the automatic route starts and ends on edges at least this long, m
  /// (room to spawn, and a final road to arrive on; OSM nets have edges of 0.2 m inside
  /// roundabouts). Default 20 m.
  double min_end_edge_length_m = 20.0;
  /// OSM / OpenDRIVE, automatic route: each turn that gives way at an unsignalised junction (a
  /// minor road's link, SUMO state m, =, s or w) counts as this many metres less route, so the
  /// route keeps to roads with the right of way where that costs little length. m, >= 0;
  /// 0: the longest route. Default 50 m.
  double yield_turn_penalty_m = 50.0;
  /// Ego spawn, metres from the start of the first route edge (OSM / OpenDRIVE; clamped to half
  /// the first edge's length). ScenarioNet spawns at the SDC's first valid pose instead.
  double spawn_position_m = 5.0;
  /// ScenarioNet: lane width used when neither the data nor neighbours / road edges give one, m.
  double default_lane_width_m = 3.5;
  /// ScenarioNet: every node gets a square junction shape of this half size, m, so netconvert
  /// cuts lane ends back by about this much and the lanes keep the log's geometry. <= 0:
  /// netconvert computes junction shapes itself (on the Waymo file it then cuts lanes that diverge
  /// at a shallow angle by up to 38 m).
  double junction_half_size_m = 1.0;
  /// Traffic side (netconvert --lefthand for kLeft). kAuto: ScenarioNet detects it from the
  /// log's lanes, OpenDRIVE reads the roads' rule="LHT"/"RHT" (right when absent), OSM (which
  /// does not record it) is right-hand.
  TrafficSide traffic_side = TrafficSide::kAuto;
  /// ScenarioNet: `traffic.reactive` written to the YAML (false: kinematic replay).
  bool reactive_traffic = false;
  /// ScenarioNet: a log whose SDC moves less than this over its valid frames (sum of the steps
  /// between consecutive valid positions, m) is refused with an InputError, as ScenarioNet's
  /// sdc_moving_dist filter (its filter script's default: 10 m) leaves it out. 0 imports every log.
  double min_sdc_moving_dist_m = 10.0;
  /// ScenarioNet: `task.max_lateral_dist` written to the YAML, m.
  double max_lateral_dist_m = 4.0;
  /// ScenarioNet: `task.success_route_completion` written to the YAML, in (0, 1].
  double success_route_completion = 0.95;
  /// Keep netconvert's inputs/log and the reader's JSON in <out_dir>/<name>.import/ (default:
  /// they live in a temporary folder that is removed).
  bool keep_intermediate = false;
  /// Interpreter for networks/scenarionet_reader.py (needs numpy only).
  std::string python = "/usr/bin/python3";
  /// The reader script; empty (default): <LIDARAD_SOURCE_DIR>/networks/scenarionet_reader.py.
  std::string reader_script;
};

/// What an import wrote, with the imported net's size.
struct ImportResult {
  std::string name;           ///< scenario name
  std::string net_file;       ///< <out_dir>/<name>.net.xml
  std::string scenario_file;  ///< <out_dir>/<name>.yaml
  std::string tracks_file;    ///< <out_dir>/<name>.tracks.json (ScenarioNet only, else empty)
  int num_edges = 0;          ///< non-internal edges of the net
  int num_junctions = 0;      ///< non-internal junctions of the net
  int num_roundabouts = 0;    ///< <roundabout> elements of the net
  int num_traffic_lights = 0; ///< <tlLogic> elements of the net
  int num_connections = 0;    ///< edge-to-edge lane connections (non-internal from-edges)
  std::vector<std::string> route_edges;  ///< the written route; empty when none was found
  double route_length_m = 0.0;  ///< route length along lane 0, junction (internal) lanes included
  int num_tracks = 0;           ///< ScenarioNet: tracks written to the tracks file
  int horizon_steps = 0;        ///< task.horizon written to the YAML (env steps of 0.1 s)
  int smoothed_vertices = 0;    ///< OSM / OpenDRIVE: polyline vertices replaced by arcs
  double sdc_moving_dist_m = 0.0;  ///< ScenarioNet: distance the logged SDC moves, m
  int netconvert_warnings = 0;  ///< "Warning:" lines netconvert printed
  std::vector<std::string> notes;  ///< importer decisions worth reading (dropped lanes, side, ...)
  double import_seconds = 0.0;     ///< wall time of the whole import, s
};

/// Imports an OpenStreetMap XML file: netconvert --osm-files with the options of
/// docs/importers.md (passenger roads only), polyline kinks smoothed into arcs, then a route
/// that fits the horizon (ImportOptions::route_fit). Throws lidarad::InputError for bad
/// input (missing file, unknown or unconnected route edges) and lidarad::BackendError when
/// netconvert fails (its message included).
ImportResult import_osm(const std::string& osm_file, const ImportOptions& options);

/// Imports an OpenDRIVE file (netconvert --opendrive-files, coordinates taken as local, no
/// geo-projection). Errors as import_osm.
ImportResult import_opendrive(const std::string& xodr_file, const ImportOptions& options);

/// Imports ScenarioNet scenarios: one scenario pickle, or a folder (dataset_summary.pkl plus
/// scenario pickles, or any folder of *.pkl) whose scenarios are imported one by one, sorted by
/// file name. Per scenario it writes a net built from the lane centre lines,
/// the tracks JSON and the replay scenario YAML. Throws lidarad::InputError for a missing file, a
/// corrupt/truncated pickle, a pickle that is not a scenario, a log without ego (sdc) track, an
/// SDC that moves less than min_sdc_moving_dist_m, a log without usable lanes, or an
/// unconnected user route; lidarad::BackendError when netconvert or the Python reader cannot run.
std::vector<ImportResult> import_scenarionet(const std::string& dir_or_file,
                                             const ImportOptions& options);

}  // namespace lidarad::networks
