// Regressions found by the libFuzzer harnesses (fuzz/, docs/safety.md "Fuzzing"): every input
// under fuzz/regressions/<harness>/ is fed to that harness's parser in the normal build, where it
// must get the documented answer (an InputError; the importers' net reader: done in time); plus
// the cases behind each finding, written out by hand.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/track_log.h"
#include "cosim/road_map.h"
#include "cosim/scenario.h"
#include "networks/import_support.h"
#include "support/test_paths.h"

namespace lidarad {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> regression_inputs(const std::string& harness) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(testing::repo_path("fuzz/regressions/" + harness))) files.push_back(e.path());
  return files;
}

// A one-lane SUMO net whose lane runs from (0, 0) to (x_end, 0).
std::string one_lane_net(const std::string& x_end) {
  return "<net version=\"1.9\">\n"
         "  <edge id=\"e\" from=\"a\" to=\"b\" priority=\"1\">\n"
         "    <lane id=\"e_0\" index=\"0\" speed=\"13.89\" length=\"" + x_end + "\" width=\"3.5\" shape=\"0.00,0.00 " +
         x_end + ",0.00\"/>\n"
         "  </edge>\n"
         "  <junction id=\"a\" type=\"dead_end\" x=\"0.00\" y=\"0.00\" incLanes=\"\" intLanes=\"\" shape=\"0.00,1.75 0.00,-1.75\"/>\n"
         "  <junction id=\"b\" type=\"dead_end\" x=\"" + x_end + "\" y=\"0.00\" incLanes=\"e_0\" intLanes=\"\" shape=\"\"/>\n"
         "</net>\n";
}

// fuzz_road_map found (UBSan): a shape coordinate of 3.6e70 m made the lane grid's size overflow
// int (and a merely large net would have asked for an unbounded grid).
TEST(FuzzRegressions, RoadMapRefusesNetsWiderThan1000Km) {
  const auto files = regression_inputs("fuzz_road_map");
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) {
    try {
      (void)cosim::RoadMap::load(f.string());
      ADD_FAILURE() << f << ": expected an InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("more than 1000 km (coordinates out of range)"), std::string::npos) << e.what();
    }
  }
  const std::string dir = testing::temp_dir("fuzz_regressions");
  const std::string far = dir + "/far.net.xml";
  std::ofstream(far) << one_lane_net("3.6e70");
  EXPECT_THROW(cosim::RoadMap::load(far), InputError);

  // a 50 km lane still loads (cells of more than 10 m keep the grid small) and is found at both ends
  const std::string wide = dir + "/wide.net.xml";
  std::ofstream(wide) << one_lane_net("50000.00");
  const auto map = cosim::RoadMap::load(wide);
  std::vector<int> lanes;
  for (const double x : {1.0, 25000.0, 49999.0}) {
    map->lanes_at(Eigen::Vector2d(x, 0.5), &lanes);
    EXPECT_EQ(lanes.size(), 1u) << "x = " << x;
  }
  map->lanes_at(Eigen::Vector2d(25000.0, 30.0), &lanes);
  EXPECT_TRUE(lanes.empty());
  map->lanes_at(Eigen::Vector2d(1e300, -1e300), &lanes);  // far outside the grid
  EXPECT_TRUE(lanes.empty());
  fs::remove_all(dir);
}

// fuzz_scenario_yaml found: a YAML complex key ("? [a, b]") made yaml-cpp's BadConversion escape
// load_scenario_spec (exit 1, no file name) instead of an InputError.
TEST(FuzzRegressions, ScenarioYamlComplexKeyIsAnInputError) {
  for (const auto& f : regression_inputs("fuzz_scenario_yaml")) {
    EXPECT_THROW((void)cosim::load_scenario_spec(f.string()), InputError) << f;
  }
  const std::string dir = testing::temp_dir("fuzz_regressions_yaml");
  const std::string file = dir + "/complex_key.yaml";
  std::ofstream(file) << "name: x\nmap:\n  net: " << testing::net_path("straight") << "\n? [a, b]\n: 1\n";
  try {
    (void)cosim::load_scenario_spec(file);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ":4: a key of the scenario must be a plain name"), std::string::npos)
        << e.what();
  }
  std::ofstream(file) << "name: x\nmap:\n  net: " << testing::net_path("straight") << "\nego:\n  spawn_lane: [1]\n";
  EXPECT_THROW((void)cosim::load_scenario_spec(file), InputError);
  std::filesystem::remove_all(dir);
}

// fuzz_scenario_yaml found: a map.net path with a 300-character name made std::filesystem throw
// (ENAMETOOLONG) out of load_scenario_spec instead of "net file not found". (Its input is one of
// fuzz/regressions/fuzz_scenario_yaml, replayed above.)
TEST(FuzzRegressions, ScenarioYamlPathTooLongIsNotFound) {
  const std::string dir = testing::temp_dir("fuzz_regressions_long");
  const std::string file = dir + "/long.yaml";
  std::ofstream(file) << "name: x\nmap:\n  net: ../" << std::string(300, 'u') << ".net.xml\n";
  try {
    (void)cosim::load_scenario_spec(file);
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ":3: net file not found: "), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// fuzz_track_log found (UBSan): num_steps 1e57 was converted to int.
TEST(FuzzRegressions, TrackLogNumStepsOutOfRangeIsAnInputError) {
  for (const auto& f : regression_inputs("fuzz_track_log")) {
    EXPECT_THROW((void)load_track_log(f.string()), InputError) << f;
  }
  const std::string dir = testing::temp_dir("fuzz_regressions_tracks");
  const std::string file = dir + "/t.json";
  for (const std::string n : {"1e57", "99999999999999999999999", "-1", "2.5", "\"3\""}) {
    std::ofstream(file) << R"({"dt": 0.1, "num_steps": )" << n << R"(, "sdc_id": "1", "tracks": []})";
    try {
      (void)load_track_log(file);
      ADD_FAILURE() << n << ": expected an InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("num_steps: expected an integer >= 0"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

// fuzz_net_reader found (a 10 s timeout): a lane 10^93 m long made the importers' curvature scan
// step through it every 0.25 m.
TEST(FuzzRegressions, NetReaderFinishesOnAnAbsurdlyLongLane) {
  for (const auto& f : regression_inputs("fuzz_net_reader")) {
    const auto t0 = std::chrono::steady_clock::now();
    try {
      (void)networks::detail::parse_net(f.string());
    } catch (const BackendError&) {
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0) << f;
  }
}

}  // namespace
}  // namespace lidarad
