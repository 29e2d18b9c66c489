// `lidarad scenarios list|show|build` and `lidarad import osm|opendrive|scenarionet`.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "networks/importers.h"

namespace lidarad::apps {

/// Lists the scenario files in `dir` with their one-line descriptions.
int scenarios_list(const std::string& dir);
/// Prints a scenario: its settings and, for the given seeds, the map it compiles to (blocks,
/// route length, lanes, traffic routes).
int scenarios_show(const std::string& file, const std::vector<uint64_t>& seeds);
/// Builds (and caches) the nets of a scenario for the given seeds, printing timing and cache hits.
int scenarios_build(const std::string& file, const std::vector<uint64_t>& seeds);

/// What `lidarad import` takes: the kind, the input and every importer option.
struct ImportCommand {
  std::string kind;                ///< osm | opendrive | scenarionet
  std::string input;               ///< file (or ScenarioNet folder)
  networks::ImportOptions options;  ///< the importer's options (networks/importers.h), defaults kept
};

/// Adds the `import` subcommand to `app`: one command-line option per ImportOptions field,
/// writing into `command`; --help shows each with its default.
CLI::App* add_import_command(CLI::App* app, ImportCommand* command);

/// Runs an importer and prints what it made.
int run_import(const ImportCommand& command);

}  // namespace lidarad::apps
