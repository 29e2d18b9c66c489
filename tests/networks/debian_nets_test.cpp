// Tests of the importers (networks/importers.h) on real OpenStreetMap files that Debian packages install
// (tests/data/MANIFEST.md lists them with package and licence; scripts/setup.sh installs the
// packages). Real netconvert, real SUMO. A missing file skips the test, or fails it when CI=true.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>

#include "cosim/driving_env.h"
#include "cosim/idm_mobil_driver.h"
#include "cosim/scenario.h"
#include "networks/importers.h"
#include "support/test_paths.h"

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;

// python-osmnx-doc: osmnx's own test extracts (OSM data, ODbL)
const fs::path kOsmnxData = "/usr/share/doc/python-osmnx-doc/examples/tests/input_data";
const fs::path kWestOakland = kOsmnxData / "West-Oakland.osm.bz2";
const fs::path kOsmnxPlanet = kOsmnxData / "planet_10.068,48.135_10.071,48.137.osm";

#define REQUIRE_DEBIAN_FILE(path)                                                                 \
  do {                                                                                            \
    if (!fs::exists(path)) {                                                                      \
      const char* ci = std::getenv("CI");                                                         \
      if (ci != nullptr && std::string(ci) == "true") FAIL() << (path) << " is missing (CI)";     \
      GTEST_SKIP() << (path) << " is missing (scripts/setup.sh installs its package)";           \
    }                                                                                             \
  } while (0)

// imports `osm` (decompressed first when it ends in .bz2) into a fresh folder
ImportResult import_file(const fs::path& osm, const std::string& name, ImportOptions o = {}) {
  const std::string dir = testing::temp_dir("debian_" + name);
  fs::path input = osm;
  if (osm.extension() == ".bz2") {
    input = fs::path(dir) / (name + ".osm");
    const std::string cmd = "bzip2 -dc '" + osm.string() + "' > '" + input.string() + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  o.out_dir = dir;
  o.name = name;
  return import_osm(input.string(), o);
}

// turns of the written route that give way at an unsignalised junction: consecutive route edges
// whose every lane connection in the net has SUMO state m, =, s or w
int yielding_turns(const ImportResult& r) {
  std::map<std::pair<std::string, std::string>, bool> yields;  // (from, to) -> every connection yields
  std::ifstream net(r.net_file);
  std::string line;
  auto attribute = [](const std::string& l, const std::string& name) {
    const auto p = l.find(" " + name + "=\"");
    if (p == std::string::npos) return std::string();
    const auto b = p + name.size() + 3;
    return l.substr(b, l.find('"', b) - b);
  };
  while (std::getline(net, line)) {
    if (line.find("<connection ") == std::string::npos) continue;
    const std::string state = attribute(line, "state");
    const bool y = !state.empty() && std::string("m=sw").find(state[0]) != std::string::npos;
    const auto key = std::make_pair(attribute(line, "from"), attribute(line, "to"));
    const auto it = yields.find(key);
    yields[key] = (it == yields.end() || it->second) && y;
  }
  int n = 0;
  for (std::size_t k = 0; k + 1 < r.route_edges.size(); ++k) {
    const auto it = yields.find({r.route_edges[k], r.route_edges[k + 1]});
    EXPECT_NE(it, yields.end()) << r.route_edges[k] << " -> " << r.route_edges[k + 1] << " is not a connection";
    if (it != yields.end() && it->second) ++n;
  }
  return n;
}

// IDM+MOBIL episodes (seeds 10000, ...) on an imported scenario with SUMO traffic of `density`
// (default none); returns how many end in success
int idm_mobil_successes(const ImportResult& r, int episodes, double density = 0.0) {
  cosim::ScenarioSpec spec = cosim::load_scenario_spec(r.scenario_file);
  spec.density = density;
  cosim::DrivingEnv env(cosim::fixed_net_provider(spec), cosim::EnvOptions{});
  int successes = 0;
  for (int k = 0; k < episodes; ++k) {
    env.reset(static_cast<uint64_t>(10000 + k));
    cosim::IdmMobilDriver driver;
    driver.begin_episode(env);
    cosim::StepResult step;
    do {
      step = env.step(driver.act(env));
    } while (!step.terminated && !step.truncated);
    successes += step.info.success ? 1 : 0;
  }
  return successes;
}

TEST(DebianNets, WestOaklandImportsWithATrafficLightAndADrivableRoute) {
  REQUIRE_DEBIAN_FILE(kWestOakland);
  const ImportResult r = import_file(kWestOakland, "west_oakland");
  EXPECT_GE(r.num_edges, 20);
  EXPECT_GE(r.num_traffic_lights, 1);
  ASSERT_GE(r.route_edges.size(), 2u);
  EXPECT_GT(r.route_length_m, 200.0);
  EXPECT_EQ(YAML::LoadFile(r.scenario_file)["route"]["edges"].size(), r.route_edges.size());
  EXPECT_EQ(idm_mobil_successes(r, 3), 3);
}

// The longest route of West Oakland turns left twice from minor roads across busy priority roads
// (SUMO's own cars queue there at density 0.1); the automatic route gives up a little length to
// keep to roads with the right of way.
TEST(DebianNets, WestOaklandRouteKeepsToRoadsWithTheRightOfWay) {
  REQUIRE_DEBIAN_FILE(kWestOakland);
  const ImportResult r = import_file(kWestOakland, "west_oakland_prio");
  EXPECT_EQ(yielding_turns(r), 0);
  ImportOptions longest;
  longest.yield_turn_penalty_m = 0.0;
  const ImportResult l = import_file(kWestOakland, "west_oakland_longest", longest);
  EXPECT_GE(yielding_turns(l), 1);
  EXPECT_GT(l.route_length_m, r.route_length_m);
  EXPECT_GT(r.route_length_m, l.route_length_m - 50.0 * yielding_turns(l));
}

TEST(DebianNets, IdmMobilFinishesWestOaklandInTraffic) {
  REQUIRE_DEBIAN_FILE(kWestOakland);
  const ImportResult r = import_file(kWestOakland, "west_oakland_traffic");
  EXPECT_GE(idm_mobil_successes(r, 5, 0.1), 4);
}

TEST(DebianNets, OsmnxPlanetExtractImportsAndCanBeDriven) {
  REQUIRE_DEBIAN_FILE(kOsmnxPlanet);
  const ImportResult r = import_file(kOsmnxPlanet, "osmnx_planet");
  EXPECT_GE(r.num_edges, 4);
  ASSERT_GE(r.route_edges.size(), 2u);
  EXPECT_GT(r.route_length_m, 100.0);
  EXPECT_EQ(idm_mobil_successes(r, 3), 3);
}

}  // namespace
}  // namespace lidarad::networks
