// Tests of the importers (networks/importers.h) on real OpenStreetMap files that Debian packages install
// (tests/data/MANIFEST.md lists them with package and licence; scripts/setup.sh installs the
// packages). Real netconvert, real SUMO. A missing file skips the test, or fails it when CI=true.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <string>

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
ImportResult import_file(const fs::path& osm, const std::string& name) {
  const std::string dir = testing::temp_dir("debian_" + name);
  fs::path input = osm;
  if (osm.extension() == ".bz2") {
    input = fs::path(dir) / (name + ".osm");
    const std::string cmd = "bzip2 -dc '" + osm.string() + "' > '" + input.string() + "'";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
  ImportOptions o;
  o.out_dir = dir;
  o.name = name;
  return import_osm(input.string(), o);
}

// IDM+MOBIL episodes without traffic on an imported scenario; returns how many end in success
int idm_mobil_successes(const ImportResult& r, int episodes) {
  cosim::ScenarioSpec spec = cosim::load_scenario_spec(r.scenario_file);
  spec.density = 0.0;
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
