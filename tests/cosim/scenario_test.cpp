// Tests cosim/scenario.cpp: the scenario YAML schema, its errors and scenario compilation.
#include "cosim/scenario.h"

#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

std::string write_yaml(const std::string& name, const std::string& text) {
  const std::string dir = testing::temp_dir("scenario-" + name);
  const std::string file = dir + "/" + name + ".yaml";
  std::ofstream(file) << text;
  return file;
}

std::string error_of(const std::string& file) {
  try {
    load_scenario_spec(file);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, CheckedInScenariosLoadAndCompile) {
  for (const char* name : {"straight_net", "roundabout_net", "t_intersection_net"}) {
    const auto spec = load_scenario_spec(testing::scenario_path(name));
    EXPECT_EQ(spec.name, name);
    EXPECT_NEAR(spec.density, 0.2, 1e-12);
    EXPECT_EQ(spec.eval_seeds.size(), 20u);
    const auto sc = Scenario::compile(spec, spec.map.net_file);
    EXPECT_FALSE(sc->routes.empty()) << name;
    EXPECT_FALSE(sc->traffic_routes.empty()) << name;
    EXPECT_EQ(sc->vehicle_classes.size(), 4u);
  }
}

TEST(Scenario, RoundaboutRoutesLeaveByAnotherArm) {
  const auto spec = load_scenario_spec(testing::scenario_path("roundabout_net"));
  const auto sc = Scenario::compile(spec, spec.map.net_file);
  EXPECT_EQ(sc->routes.size(), 3u);  // out_n, out_e, out_s; not back out west
  for (const auto& r : sc->routes) EXPECT_NE(sc->map->edge(r.back()).id, "out_w");
}

TEST(Scenario, UnknownKeyNamesFileLineAndAllowedKeys) {
  const auto file = write_yaml("unknown", "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntraffic:\n  densty: 0.2\n");
  const auto msg = error_of(file);
  EXPECT_NE(msg.find(file + ":5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key 'densty'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("density"), std::string::npos) << msg;
}

TEST(Scenario, MalformedYamlNamesTheLine) {
  const auto file = write_yaml("malformed", "name: x\nmap: [unclosed\n");
  const auto msg = error_of(file);
  EXPECT_NE(msg.find(file + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("malformed YAML"), std::string::npos) << msg;
}

TEST(Scenario, DensityOutOfRange) {
  const auto file = write_yaml("density", "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntraffic:\n  density: 1.5\n");
  EXPECT_NE(error_of(file).find("out of range (expected 0 to 1)"), std::string::npos) << error_of(file);
}

TEST(Scenario, DensityPresetsByName) {
  for (const auto& [name, value] : std::vector<std::pair<std::string, double>>{{"low", 0.1}, {"medium", 0.2}, {"high", 0.3}}) {
    const auto file = write_yaml("preset_" + name, "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntraffic:\n  density: " + name + "\n");
    EXPECT_NEAR(load_scenario_spec(file).density, value, 1e-12) << name;
  }
  const auto bad = write_yaml("preset_bad", "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntraffic:\n  density: busy\n");
  EXPECT_NE(error_of(bad).find("low (0.10) / medium (0.20) / high (0.30)"), std::string::npos) << error_of(bad);
}

TEST(Scenario, TrafficModeAndPlacementKeys) {
  const std::string head = "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntraffic:\n";
  const auto ok = load_scenario_spec(write_yaml("traffic_ok", head + "  mode: hybrid\n  placement: sumo_edges\n  need_inverse_traffic: true\n"));
  EXPECT_EQ(ok.traffic_mode, TrafficMode::kHybrid);
  EXPECT_EQ(ok.traffic_placement, TrafficPlacement::kSumoEdges);
  EXPECT_TRUE(ok.need_inverse_traffic);
  // the default: trigger on a procedural map's blocks, respawn on a net file (no blocks)
  const auto plain = load_scenario_spec(write_yaml("traffic_default", head + "  density: 0.1\n"));
  EXPECT_EQ(plain.traffic_mode, TrafficMode::kAuto);
  auto net = load_scenario_spec(testing::scenario_path("straight_net"));
  net.traffic_mode = TrafficMode::kAuto;
  const auto compiled = Scenario::compile(net, net.map.net_file);
  EXPECT_EQ(compiled->traffic_mode, TrafficMode::kRespawn);
  EXPECT_EQ(compiled->traffic_placement, TrafficPlacement::kSumoEdges);
  auto trigger = net;
  trigger.traffic_mode = TrafficMode::kTrigger;
  EXPECT_THROW(Scenario::compile(trigger, trigger.map.net_file), InputError);
  const auto mode = error_of(write_yaml("traffic_mode", head + "  mode: steady\n"));
  EXPECT_NE(mode.find("traffic_mode.yaml:5:"), std::string::npos) << mode;
  EXPECT_NE(mode.find("expected auto, trigger, respawn, basic or hybrid"), std::string::npos) << mode;
  const auto placement = error_of(write_yaml("traffic_placement", head + "  placement: lanes\n"));
  EXPECT_NE(placement.find("traffic_placement.yaml:5:"), std::string::npos) << placement;
  EXPECT_NE(placement.find("expected auto, blocks or sumo_edges"), std::string::npos) << placement;
  const auto blocks = error_of(write_yaml("traffic_blocks", head + "  placement: blocks\n"));
  EXPECT_NE(blocks.find("needs a procedural map"), std::string::npos) << blocks;
}

TEST(Scenario, WrongTypeNamesTheKey) {
  const auto file = write_yaml("type", "name: x\nmap:\n  net: " + testing::net_path("straight") + "\ntask:\n  horizon: soon\n");
  const auto msg = error_of(file);
  EXPECT_NE(msg.find(":5:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'horizon' must be an integer"), std::string::npos) << msg;
}

TEST(Scenario, MissingNetFile) {
  const auto file = write_yaml("nonet", "name: x\nmap:\n  net: does_not_exist.net.xml\n");
  EXPECT_NE(error_of(file).find("net file not found"), std::string::npos) << error_of(file);
  EXPECT_NE(error_of("/nonexistent/scenario.yaml").find("scenario file not found"), std::string::npos);
}

TEST(Scenario, NeedsExactlyOneMapSource) {
  const auto file = write_yaml("twomaps", "name: x\nmap:\n  net: " + testing::net_path("straight") + "\n  blocks: SC\n");
  EXPECT_NE(error_of(file).find("exactly one of"), std::string::npos) << error_of(file);
}

TEST(Scenario, RouteThatDoesNotConnect) {
  auto spec = load_scenario_spec(testing::scenario_path("t_intersection_net"));
  spec.route_edges = {"w_in", "w_out"};
  try {
    Scenario::compile(spec, spec.map.net_file);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("route does not connect: w_in -> w_out"), std::string::npos) << e.what();
  }
  spec.route_edges = {"nope"};
  EXPECT_THROW(Scenario::compile(spec, spec.map.net_file), InputError);
}

TEST(Scenario, SpawnLaneMustExist) {
  auto spec = load_scenario_spec(testing::scenario_path("t_intersection_net"));
  spec.spawn_lane = 5;
  EXPECT_THROW(Scenario::compile(spec, spec.map.net_file), InputError);
}

}  // namespace
}  // namespace lidarad::cosim
