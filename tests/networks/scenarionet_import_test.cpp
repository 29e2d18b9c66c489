// Tests networks/scenarionet_import.cpp's C++ side of the reader's output: the dump check names
// the JSON path of what the importer cannot use, and the plain net of a small dump has its lanes.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "networks/import_support.h"

namespace lidarad::networks::detail {
namespace {

Json small_dump() {
  return Json::parse(R"({"sdc_id": "1", "dataset": "test", "id": "s", "traffic_side": "right", "dt": 0.1,
    "num_steps": 2, "has_lane_topology": true, "traffic_side_votes": {"right": 0, "left": 0},
    "lanes": [{"id": "10", "x": [0, 20], "y": [0, 0], "width": 3.5, "speed_limit": null, "entry": [], "exit": ["11"]},
              {"id": "11", "x": [20, 40], "y": [0, 0], "width": 3.5, "speed_limit": 10, "entry": ["10"], "exit": []}],
    "tracks": [{"id": "1", "type": "VEHICLE", "valid": [true, true], "x": [1, 3], "y": [0, 0], "heading": [0, 0],
                "vx": [20, 20], "vy": [0, 0]}]})");
}

std::string dump_error(const Json& d) {
  try {
    check_reader_dump(d, "in.pkl");
  } catch (const BackendError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioNetImport, ReaderDumpCheckNamesTheJsonPathOfWhatCannotBeUsed) {
  Json d = small_dump();
  EXPECT_EQ(dump_error(d), "");
  d["lanes"][0]["x"][1] = "20";
  EXPECT_NE(dump_error(d).find("for in.pkl: dump.lanes[0].x[1]: expected a finite number"), std::string::npos) << dump_error(d);
  d = small_dump();
  d["tracks"][0]["vx"] = Json::array({20});
  EXPECT_NE(dump_error(d).find("dump.tracks[0].vx: expected as many entries as valid"), std::string::npos) << dump_error(d);
  d = small_dump();
  d["num_steps"] = 1e57;
  EXPECT_NE(dump_error(d).find("dump.num_steps: expected an integer >= 0"), std::string::npos) << dump_error(d);
  d = small_dump();
  d.erase("has_lane_topology");
  EXPECT_NE(dump_error(d).find("dump.has_lane_topology"), std::string::npos) << dump_error(d);
}

TEST(ScenarioNetImport, PlainNetOfASmallDumpJoinsItsLanes) {
  std::vector<std::string> notes;
  const ScenarioNetPlainNet n = scenarionet_plain_net(small_dump(), ImportOptions{}, "in.pkl", &notes);
  EXPECT_NE(n.edges.find("<edge id=\"lane_10\""), std::string::npos) << n.edges;
  EXPECT_NE(n.edges.find("<edge id=\"lane_11\""), std::string::npos) << n.edges;
  EXPECT_NE(n.connections.find("<connection from=\"lane_10\" to=\"lane_11\""), std::string::npos) << n.connections;
  Json none = small_dump();
  none["lanes"] = Json::array();
  EXPECT_THROW(scenarionet_plain_net(none, ImportOptions{}, "in.pkl", &notes), InputError);
}

}  // namespace
}  // namespace lidarad::networks::detail
