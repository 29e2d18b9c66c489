// Tests the `lidarad import` command end to end: the built program is run on the real files of
// ../shared/data (OSM, OpenDRIVE, ScenarioNet), the scenario it writes is loaded and driven by
// `lidarad eval --policy idm-mobil`, and bad input gives its exit code and message.
#include <CLI/CLI.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "cosim/scenario.h"
#include "support/run_program.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

using testing::lidarad;
using testing::ProgramRun;
using testing::quoted;

std::string data_file(const std::string& rel) { return testing::shared_data_dir() + "/" + rel; }

// the edge ids of a SUMO net file (plain text scan of its <edge id="..."> elements)
std::set<std::string> net_edges(const std::string& net) {
  std::ifstream in(net);
  std::set<std::string> ids;
  std::string line;
  const std::string tag = "<edge id=\"";
  while (std::getline(in, line)) {
    const auto p = line.find(tag);
    if (p == std::string::npos) continue;
    const auto b = p + tag.size();
    ids.insert(line.substr(b, line.find('"', b) - b));
  }
  return ids;
}

// one IDM+MOBIL episode on `scenario` through `lidarad eval`; returns its summary
nlohmann::json eval_once(const std::string& scenario, const std::string& out) {
  const ProgramRun r = lidarad("eval --policy idm-mobil --episodes 1 --density 0 --scenario " + quoted(scenario) +
                        " --out " + quoted(out));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  std::ifstream js(out + "/summary.json");
  if (!js) return {};
  return nlohmann::json::parse(js);
}

// the checks every netconvert import shares: what it prints, the files, a route on the net, a
// scenario the env loads and IDM+MOBIL finishes
void check_net_import(const std::string& kind, const std::string& input, const std::string& name) {
  const std::string dir = testing::temp_dir("import_cli_" + name);
  const ProgramRun r = lidarad("import " + kind + " " + quoted(input) + " --out " + quoted(dir) + " --name " + name);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.rfind(name + ": ", 0), 0u) << r.output;
  const std::string net = dir + "/" + name + ".net.xml";
  const std::string yaml = dir + "/" + name + ".yaml";
  EXPECT_NE(r.output.find("net      " + net), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scenario " + yaml), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(net));
  ASSERT_TRUE(fs::exists(yaml));
  const cosim::ScenarioSpec spec = cosim::load_scenario_spec(yaml);
  EXPECT_EQ(spec.name, name);
  ASSERT_GE(spec.route_edges.size(), 2u);
  const auto edges = net_edges(net);
  for (const auto& e : spec.route_edges) EXPECT_TRUE(edges.count(e)) << e << " is not an edge of " << net;
  const auto summary = eval_once(yaml, dir + "/eval");
  EXPECT_EQ(summary.value("episodes", 0), 1);
  EXPECT_EQ(summary["success_rate"]["mean"].get<double>(), 1.0) << summary.dump();
}

TEST(ImportCli, OsmMonacoImportsAndIdmMobilFinishesTheRoute) {
  LIDARAD_REQUIRE_SHARED_DATA();
  check_net_import("osm", data_file("osm/monaco_place_darmes_roundabout.osm"), "monaco_cli");
}

TEST(ImportCli, OpenDriveNewmarketImportsAndIdmMobilFinishesTheRoute) {
  LIDARAD_REQUIRE_SHARED_DATA();
  check_net_import("opendrive", data_file("opendrive/smarts_od_newmarket.xodr"), "newmarket_cli");
}

TEST(ImportCli, ScenarioNetWaymoImportsAReplayScenario) {
  LIDARAD_REQUIRE_SHARED_DATA();
  const std::string dir = testing::temp_dir("import_cli_waymo");
  const ProgramRun r = lidarad("import scenarionet " + quoted(data_file("scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl")) +
                        " --out " + quoted(dir) + " --name waymo_cli --success-rc 0.9");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tracks   " + dir + "/waymo_cli.tracks.json (45 tracks)"), std::string::npos) << r.output;
  const cosim::ScenarioSpec spec = cosim::load_scenario_spec(dir + "/waymo_cli.yaml");
  EXPECT_EQ(spec.replay_file, dir + "/waymo_cli.tracks.json");
  EXPECT_FALSE(spec.route_edges.empty());
  // an option given on the command line reaches the YAML
  EXPECT_DOUBLE_EQ(spec.success_route_completion, 0.9);
  const auto summary = eval_once(dir + "/waymo_cli.yaml", dir + "/eval");
  EXPECT_EQ(summary["success_rate"]["mean"].get<double>(), 1.0) << summary.dump();
}

TEST(ImportCli, HorizonOptionReachesTheScenario) {
  LIDARAD_REQUIRE_SHARED_DATA();
  const std::string dir = testing::temp_dir("import_cli_horizon");
  const ProgramRun r = lidarad("import osm " + quoted(data_file("osm/monaco_place_darmes_roundabout.osm")) + " --out " +
                        quoted(dir) + " --name monaco_h --horizon 600");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const cosim::ScenarioSpec spec = cosim::load_scenario_spec(dir + "/monaco_h.yaml");
  EXPECT_EQ(spec.horizon, 600);
  // fits-horizon: the route is at most 600 steps x 0.1 s x 4 m/s long
  const auto first = r.output.find("route ");
  ASSERT_NE(first, std::string::npos) << r.output;
  const double metres = std::stod(r.output.substr(r.output.find(", ", first) + 2));
  EXPECT_LE(metres, 240.5) << r.output;
}

TEST(ImportCli, MissingInputFileIsAnInputErrorWithExitCode2) {
  const std::string dir = testing::temp_dir("import_cli_missing");
  const ProgramRun r = lidarad("import osm " + quoted(dir + "/no_such.osm") + " --out " + quoted(dir));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output.rfind("error: ", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(dir + "/no_such.osm"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/no_such.net.xml"));
}

TEST(ImportCli, StandingSdcLogIsRefusedWithExitCode2) {
  LIDARAD_REQUIRE_SHARED_DATA();
  // the Waymo SDC moves 59.4 m: a 100 m moving-distance filter refuses the log
  const std::string dir = testing::temp_dir("import_cli_refused");
  const ProgramRun r = lidarad("import scenarionet " + quoted(data_file("scenarionet/sd_waymo_v1.2_eb4b91b10ca94ff2.pkl")) +
                        " --out " + quoted(dir) + " --name refused --min-sdc-moving-dist 100");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("moves only 59.3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sdc_moving_dist"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/refused.yaml"));
}

TEST(ImportCli, UnknownKindAndMissingOutAreUsageErrors) {
  const ProgramRun kind = lidarad("import gpx x.gpx --out /tmp");
  EXPECT_EQ(kind.exit_code, static_cast<int>(CLI::ExitCodes::ValidationError)) << kind.output;
  EXPECT_NE(kind.output.find("kind: gpx not in {osm,opendrive,scenarionet}"), std::string::npos) << kind.output;
  const ProgramRun out = lidarad("import osm x.osm");
  EXPECT_EQ(out.exit_code, static_cast<int>(CLI::ExitCodes::RequiredError)) << out.output;
  EXPECT_NE(out.output.find("--out is required"), std::string::npos) << out.output;
}

}  // namespace
}  // namespace lidarad::apps
