// `lidarad scenarios list|show|build` and `lidarad import osm|opendrive|scenarionet`.
#pragma once

#include <string>
#include <vector>

namespace lidarad::apps {

/// Lists the scenario files in `dir` with their one-line descriptions.
int scenarios_list(const std::string& dir);
/// Prints a scenario: its settings and, for the given seeds, the map it compiles to (blocks,
/// route length, lanes, traffic routes).
int scenarios_show(const std::string& file, const std::vector<uint64_t>& seeds);
/// Builds (and caches) the nets of a scenario for the given seeds, printing timing and cache hits.
int scenarios_build(const std::string& file, const std::vector<uint64_t>& seeds);

/// What `lidarad import` takes.
struct ImportCommand {
  std::string kind;       ///< osm | opendrive | scenarionet
  std::string input;      ///< file (or ScenarioNet folder)
  std::string out_dir;    ///< where the net, scenario YAML (and tracks) go
  std::string name;       ///< scenario name ("" = from the file name)
  std::string from_edge;  ///< route start ("" = automatic)
  std::string to_edge;    ///< route end ("" = automatic)
  bool reactive = false;  ///< scenarionet: hand moving log cars to SUMO's IDM
};

/// Runs an importer and prints what it made.
int run_import(const ImportCommand& command);

}  // namespace lidarad::apps
