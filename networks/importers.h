// Importers that turn real road networks (OpenStreetMap, OpenDRIVE, ScenarioNet logs) into SUMO
// nets plus scenario YAML files (see docs/importers.md and the scenario schema).
//
// Frames and units: every coordinate is in the SUMO net's frame (x east, y north, metres, after
// netconvert's offset); headings are radians counter-clockwise from +x; speeds m/s; times s.
#pragma once

#include "cosim/track_log.h"

#include <cstddef>
#include <string>
#include <vector>

namespace lidarad::networks {

/// Traffic side of a ScenarioNet log's lanes (netconvert's --lefthand).
enum class TrafficSide {
  kAuto,   ///< detected from antiparallel lane pairs (right when undecided)
  kRight,  ///< right-hand traffic
  kLeft,   ///< left-hand traffic (netconvert --lefthand)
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
  /// ScenarioNet: traffic side of the log (kAuto: detected, see docs/importers.md).
  TrafficSide traffic_side = TrafficSide::kAuto;
  /// ScenarioNet: `traffic.reactive` written to the YAML (false: kinematic replay).
  bool reactive_traffic = false;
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
  int netconvert_warnings = 0;  ///< "Warning:" lines netconvert printed
  std::vector<std::string> notes;  ///< importer decisions worth reading (dropped lanes, side, ...)
  double import_seconds = 0.0;     ///< wall time of the whole import, s
};

/// Imports an OpenStreetMap XML file: netconvert --osm-files with the options of
/// docs/importers.md (passenger roads only), then a route. Throws lidarad::InputError for bad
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
/// corrupt/truncated pickle, a pickle that is not a scenario, a log without ego (sdc) track or
/// without usable lanes, or an unconnected user route; lidarad::BackendError when netconvert or
/// the Python reader cannot run.
std::vector<ImportResult> import_scenarionet(const std::string& dir_or_file,
                                             const ImportOptions& options);

// The tracks file types and reader live in cosim/track_log.h (the env replays them).
using cosim::load_track_log;
using cosim::Track;
using cosim::TrackLog;

}  // namespace lidarad::networks
