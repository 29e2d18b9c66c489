// Tests cosim/road_map.cpp on the checked-in nets and on broken net files.
#include "cosim/road_map.h"

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "cosim/geometry.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

TEST(RoadMap, StraightNetHasThreeLanesPerDirection) {
  auto map = RoadMap::load(testing::net_path("straight"));
  const int east = map->find_edge("east");
  const int west = map->find_edge("west");
  ASSERT_GE(east, 0);
  ASSERT_GE(west, 0);
  EXPECT_EQ(map->edge(east).lanes.size(), 3u);
  EXPECT_EQ(map->edge(west).lanes.size(), 3u);
  EXPECT_NEAR(map->edge_length(east), 400.0, 1.0);
  EXPECT_NEAR(map->lane(map->edge(east).lanes[0]).width, 3.5, 1e-9);
  ASSERT_EQ(map->opposite_edges(east).size(), 1u);
  EXPECT_EQ(map->opposite_edges(east)[0], west);
}

TEST(RoadMap, ProjectionGivesArcLengthAndRightPositiveLateral) {
  auto map = RoadMap::load(testing::net_path("straight"));
  const int lane = map->edge(map->find_edge("east")).lanes[0];  // rightmost eastbound lane
  const auto& shape = map->lane(lane).shape;
  const double y_centre = shape.front().y();
  // 100 m along, 1 m to the right of the centre line (eastbound: right = -y)
  const LaneCoord c = map->project(lane, {shape.front().x() + 100.0, y_centre - 1.0});
  EXPECT_NEAR(c.s, 100.0, 1e-9);
  EXPECT_NEAR(c.lateral, 1.0, 1e-9);
  EXPECT_NEAR(c.heading, 0.0, 1e-9);
  // projection extrapolates before the start
  EXPECT_NEAR(map->project(lane, {shape.front().x() - 5.0, y_centre}).s, -5.0, 1e-9);
  const Eigen::Vector2d p = map->point_at(lane, 50.0, 1.0);
  EXPECT_NEAR(p.x(), shape.front().x() + 50.0, 1e-9);
  EXPECT_NEAR(p.y(), y_centre - 1.0, 1e-9);
}

TEST(RoadMap, LanesAtAndDrivableArea) {
  auto map = RoadMap::load(testing::net_path("straight"));
  std::vector<int> lanes;
  map->lanes_at({200.0, -5.25}, &lanes);  // middle eastbound lane
  ASSERT_EQ(lanes.size(), 1u);
  EXPECT_EQ(map->lane(lanes[0]).id, "east_1");
  map->lanes_at({200.0, 5.25}, &lanes);
  ASSERT_EQ(lanes.size(), 1u);
  EXPECT_EQ(map->lane(lanes[0]).id, "west_1");
  EXPECT_TRUE(map->is_drivable({200.0, -10.4}));
  EXPECT_FALSE(map->is_drivable({200.0, -10.6}));  // past the outer edge (3 x 3.5 m)
  EXPECT_FALSE(map->is_drivable({200.0, 30.0}));
}

TEST(RoadMap, LaneSurfaceAllowsSumosCoordinateRounding) {
  // SUMO rounds shapes to 0.01 m: a point up to kLaneSurfaceTolerance (0.02 m) past a lane's side
  // edge still lies on it, so no gap opens between adjacent lanes
  auto map = RoadMap::load(testing::net_path("straight"));
  std::vector<int> lanes;
  map->lanes_at({200.0, -10.515}, &lanes);  // 1.5 cm outside the outer edge at -10.5
  ASSERT_EQ(lanes.size(), 1u);
  EXPECT_EQ(map->lane(lanes[0]).id, "east_0");
  map->lanes_at({200.0, -10.53}, &lanes);
  EXPECT_TRUE(lanes.empty());
}

TEST(RoadMap, LaneJointsLeaveNoGapOnTheOuterSideOfABend) {
  // where a lane joins the next at an angle, the two rectangles leave a wedge on the outer side
  // of the bend; a chassis corner there (seen on a roundabout's inner ring) is still on the road
  auto map = RoadMap::load(testing::net_path("roundabout"));
  int joints = 0;
  std::vector<int> lanes;
  for (size_t i = 0; i < map->lanes().size(); ++i) {
    const Lane& l = map->lane(static_cast<int>(i));
    for (int n : l.successors) {
      const double h_end = map->heading_at(static_cast<int>(i), l.length);
      const double turn = wrap_angle(map->heading_at(n, 0.0) - h_end);
      if (std::abs(turn) < 5.0 * M_PI / 180.0) continue;
      // just inside the lane's side edge, on the outer side, along the bisector of the joint
      const double h = h_end + 0.5 * turn;
      const double outer = turn > 0.0 ? -1.0 : 1.0;  // left turn: the right side is outside
      const Eigen::Vector2d normal_left(-std::sin(h), std::cos(h));
      const Eigen::Vector2d p = l.shape.back() + outer * (0.5 * l.width - 0.05) * normal_left;
      // the point lies past the end of one lane and before the start of the other
      ASSERT_GT(map->project(static_cast<int>(i), p).s, l.length) << l.id;
      ASSERT_LT(map->project(n, p).s, 0.0) << map->lane(n).id;
      map->lanes_at(p, &lanes);
      EXPECT_FALSE(lanes.empty()) << l.id << " -> " << map->lane(n).id;
      ++joints;
    }
  }
  EXPECT_GT(joints, 0);
  // a lane end that nothing joins keeps its square end: 0.5 m past the end of the straight net
  auto straight = RoadMap::load(testing::net_path("straight"));
  const Lane& east = straight->lane(straight->edge(straight->find_edge("east")).lanes[1]);
  ASSERT_TRUE(east.successors.empty());
  const Eigen::Vector2d beyond = east.shape.back() + Eigen::Vector2d(0.5, 0.0);
  straight->lanes_at(beyond, &lanes);
  EXPECT_TRUE(lanes.empty());
}

TEST(RoadMap, RoutingThroughTheTIntersection) {
  auto map = RoadMap::load(testing::net_path("t_intersection"));
  const int w_in = map->find_edge("w_in");
  const int s_out = map->find_edge("s_out");
  const auto route = map->shortest_route(w_in, s_out);
  ASSERT_EQ(route.size(), 2u);
  EXPECT_EQ(route[1], s_out);
  EXPECT_FALSE(map->connection_lanes(w_in, s_out).empty());
  // no U-turns in these nets
  EXPECT_TRUE(map->shortest_route(w_in, map->find_edge("w_out")).empty());
  EXPECT_EQ(map->source_edges().size(), 3u);
  EXPECT_EQ(map->sink_edges().size(), 3u);
}

TEST(RoadMap, RoundaboutJunctionsCoverTheRing) {
  auto map = RoadMap::load(testing::net_path("roundabout"));
  EXPECT_GE(map->junctions().size(), 4u);
  int ring_lanes = 0;
  for (const auto& e : map->edges())
    if (e.id.rfind("ring_", 0) == 0) ring_lanes += static_cast<int>(e.lanes.size());
  EXPECT_EQ(ring_lanes, 8);
}

TEST(RoadMap, MissingFileIsAnInputError) {
  try {
    RoadMap::load("/nonexistent/x.net.xml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

TEST(RoadMap, MalformedXmlNamesFileAndLine) {
  const std::string dir = testing::temp_dir("malformed-net");
  const std::string file = dir + "/bad.net.xml";
  std::ofstream(file) << "<?xml version=\"1.0\"?>\n<net>\n  <edge id=\"a\" from=\"x\" to=\"y\">\n    <lane id=\"a_0\" index=\"0\"\n</net>\n";
  try {
    RoadMap::load(file);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(file + ":"), std::string::npos) << msg;
    EXPECT_NE(msg.find("malformed XML"), std::string::npos) << msg;
  }
}

TEST(RoadMap, LaneWithoutShapeNamesTheLine) {
  const std::string dir = testing::temp_dir("noshape-net");
  const std::string file = dir + "/noshape.net.xml";
  std::ofstream(file) << "<net>\n  <edge id=\"a\" from=\"x\" to=\"y\">\n    <lane id=\"a_0\" index=\"0\" speed=\"10\" length=\"5\"/>\n  </edge>\n</net>\n";
  try {
    RoadMap::load(file);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ":3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'shape'"), std::string::npos) << e.what();
  }
}

TEST(RoadMap, NotANetIsRejected) {
  const std::string dir = testing::temp_dir("notnet");
  const std::string file = dir + "/x.net.xml";
  std::ofstream(file) << "<routes/>\n";
  EXPECT_THROW(RoadMap::load(file), InputError);
}

}  // namespace
}  // namespace lidarad::cosim
