// Tests cosim/route_tracker.cpp on generated maps (real netconvert) and the checked-in nets:
// one navigation road per real road (checkpoint 2 is the next real road), a left turn is one bent
// road, and route completion counts the step on which the road switches.
#include "cosim/route_tracker.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "networks/block_generator.h"
#include "networks/net_cache.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

namespace fs = std::filesystem;

// A net cache folder per test binary run, removed at exit.
const std::string& cache_dir() {
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("lidarad_route_tracker_test_" + std::to_string(::getpid()));
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static Dir dir;
  static const std::string s = dir.path.string();
  return s;
}

struct Built {
  std::shared_ptr<const RoadMap> map;
  std::vector<int> route;  // edge indices
};

Built build(const networks::GeneratedMap& g, std::vector<std::string> route_ids = {}) {
  Built b;
  b.map = RoadMap::load(networks::build_net(g, cache_dir()).net_path);
  if (route_ids.empty()) route_ids = g.route_edges;
  for (const auto& id : route_ids) {
    b.route.push_back(b.map->find_edge(id));
    EXPECT_GE(b.route.back(), 0) << id;
  }
  return b;
}

// The route's reference lanes joined end to end (the path of a car on lane 0 of every road).
std::vector<Eigen::Vector2d> reference_path(const RouteTracker& t) {
  std::vector<Eigen::Vector2d> path;
  for (const auto& seg : t.segments())
    for (const auto& p : seg.route_lanes.front().shape)
      if (path.empty() || (p - path.back()).norm() > 1e-6) path.push_back(p);
  return path;
}

// Points every `step` metres along `path`.
std::vector<Eigen::Vector2d> walk(const std::vector<Eigen::Vector2d>& path, double step) {
  std::vector<Eigen::Vector2d> out{path.front()};
  double carry = 0.0;  // m walked on the current segment before the next sample
  for (size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector2d d = path[i] - path[i - 1];
    const double len = d.norm();
    double s = step - carry;
    while (s <= len) {
      out.push_back(path[i - 1] + d * (s / len));
      s += step;
    }
    carry = len - (s - step);
  }
  return out;
}

// Every road is at least 5 m long, so checkpoint 2 (the end of the next road) lies at least 5 m
// past checkpoint 1 along the route; the tracker passes through every road in order.
void expect_real_roads(const Built& b, const std::string& what) {
  const RouteTracker t(b.map.get(), b.route);
  ASSERT_GE(t.segments().size(), 2u) << what;
  for (size_t i = 0; i < t.segments().size(); ++i) {
    const auto& seg = t.segments()[i];
    EXPECT_GE(seg.length, 5.0) << what << ": road " << i;
    if (i > 0) {
      EXPECT_GE((seg.end_point - t.segments()[i - 1].end_point).norm(), 4.0) << what << ": road " << i;
    }
    ASSERT_FALSE(seg.route_lanes.empty()) << what;
  }
  RouteTracker walker(b.map.get(), b.route);
  const auto pts = walk(reference_path(walker), 1.0);
  walker.reset(pts.front());
  int last = 0;
  for (const auto& p : pts) {
    walker.update(p);
    EXPECT_GE(walker.current_segment(), last) << what;
    last = walker.current_segment();
  }
  EXPECT_EQ(last, static_cast<int>(walker.segments().size()) - 1) << what;
}

TEST(RouteTracker, EveryBlockTypeGivesRealRoadsOfAtLeastFiveMetres) {
  // together these cover every block letter S C X T O r R y Y
  for (const std::string blocks : {"SCX", "TOr", "RyY"}) {
    const auto g = networks::generate_map(blocks, 3);
    expect_real_roads(build(g), blocks);
  }
}

TEST(RouteTracker, MixedMapsHaveNoSubMetreRoads) {
  // MetaDrive's mixed distribution (3 random blocks) over ten seeds
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const auto g = networks::generate_map(3, seed);
    expect_real_roads(build(g), "mixed seed " + std::to_string(seed) + " " + g.block_string);
  }
}

TEST(RouteTracker, CheckedInNetsGiveRealRoads) {
  for (const std::string name : {"t_intersection", "roundabout"}) {
    auto map = RoadMap::load(testing::net_path(name));
    // the longest route from an entry to an exit
    std::vector<int> best;
    for (int from : map->source_edges())
      for (int to : map->sink_edges()) {
        auto r = map->shortest_route(from, to);
        if (r.size() > best.size()) best = r;
      }
    ASSERT_GE(best.size(), 2u) << name;
    expect_real_roads(Built{map, best}, name);
  }
}

TEST(RouteTracker, LeftTurnInAnXBlockIsOneBentRoad) {
  const auto g = networks::generate_map("X", 0);
  const Built b = build(g, {"I0_spawn", "I0_main", "X1_in", "X1_left"});
  const RouteTracker t(b.map.get(), b.route);
  const int in = b.map->find_edge("X1_in");
  const int out = b.map->find_edge("X1_left");
  int turns = 0;
  for (const auto& seg : t.segments()) {
    if (!seg.junction) continue;
    ++turns;
    // one road of three parallel lanes (every lane turns), each running from X1_in to X1_left
    ASSERT_EQ(seg.route_lanes.size(), 3u);
    for (const auto& rl : seg.route_lanes) {
      bool from_in = false;
      for (int l : b.map->lane(rl.pieces.front()).predecessors) from_in = from_in || b.map->lane(l).edge == in;
      EXPECT_TRUE(from_in);
      EXPECT_EQ(b.map->lane(b.map->lane(rl.pieces.back()).successors.front()).edge, out);
    }
    // a 90 degree counter-clockwise bend, longer than the 6 m a stacked piece gave
    EXPECT_NEAR(seg.bend_angle_deg, 90.0, 10.0);
    EXPECT_EQ(seg.bend_direction, -1.0);
    EXPECT_GT(seg.length, 10.0);
    EXPECT_GT(seg.bend_radius, 5.0);
    EXPECT_LT(seg.bend_radius, 30.0);
    // lane 0 (leftmost) is the inner lane of the turn: shorter than the outer lane
    EXPECT_LT(seg.route_lanes.front().length, seg.route_lanes.back().length);
  }
  EXPECT_EQ(turns, 1);
}

TEST(RouteTracker, RouteCompletionCountsTheSwitchStep) {
  // drive lane 0 of every road in 2 m steps: each step adds 2 m of travelled length, the steps
  // on which the road switches included, and the route ends at completion 1
  const auto g = networks::generate_map("CXO", 5);
  const Built b = build(g);
  RouteTracker t(b.map.get(), b.route);
  const auto pts = walk(reference_path(t), 2.0);
  t.reset(pts.front());
  double last = 0.0;
  int switches = 0;
  int road = t.current_segment();
  for (size_t i = 1; i < pts.size(); ++i) {
    t.update(pts[i]);
    const double travelled = t.route_completion() * t.total_length();
    EXPECT_NEAR(travelled - last, 2.0, 0.05) << "step " << i << " road " << t.current_segment();
    last = travelled;
    if (t.current_segment() != road) ++switches;
    road = t.current_segment();
  }
  EXPECT_GE(switches, 5);
  EXPECT_NEAR(t.route_completion(), 1.0, 2.0 / t.total_length());
}

TEST(RouteTracker, NegativeOptionsAreRefused) {
  auto map = RoadMap::load(testing::net_path("straight"));
  RouteTrackerOptions o;
  o.min_road_length = -1.0;
  EXPECT_THROW(RouteTracker(map.get(), {map->find_edge("east")}, o), std::invalid_argument);
}

}  // namespace
}  // namespace lidarad::cosim
