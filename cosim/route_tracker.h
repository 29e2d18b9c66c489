// The ego's planned route as a sequence of navigation roads (MetaDrive's route roads), and the
// per-step localisation on it: current road, current lane, progress, route completion.
//
// A navigation road is one real road: a normal edge, or the junction connection between two route
// edges (a turn or a crossing). SUMO splits a connection that waits inside the junction (a left
// turn) into internal lanes in series; they are joined into one lane here. Pieces shorter than
// RouteTrackerOptions::min_road_length (the sub-metre internal lanes where two blocks or two OSM
// ways meet) are merged into the neighbouring road, so the next checkpoint is the next real road.
// Frames: world x/y in m; lane coordinates as RoadMap (s along, lateral positive to the right).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cosim/road_map.h"

namespace lidarad::cosim {

/// Options of RouteTracker; the defaults are MetaDrive's behaviour.
struct RouteTrackerOptions {
  /// m: a road piece (edge or junction connection) whose reference lane is shorter than this is
  /// merged into the previous road (into the next one at the start of the route).
  double min_road_length = 5.0;
  /// m: the current road advances when the ego is on a lane of a later road less than this far
  /// along it (MetaDrive's CKPT_UPDATE_RANGE).
  double switch_range = 5.0;
  /// deg: a road whose reference lane turns by less than this in total counts as straight.
  double straight_below_deg = 10.0;
};

/// One lane of a navigation road: SUMO lanes in series, joined into one centre line.
struct RouteLane {
  std::vector<int> pieces;              ///< SUMO lane indices, in driving order
  std::vector<double> piece_start;      ///< m, s of each piece's start along this lane
  std::vector<Eigen::Vector2d> shape;   ///< m, world frame, the pieces' centre lines joined
  std::vector<double> cum_s;            ///< m, arc length at each shape point ([0] = 0)
  double length = 0.0;                  ///< m, length of shape
  double width = 0.0;                   ///< m, width of the first piece
};

/// One navigation road of the route.
struct RouteSegment {
  bool junction = false;       ///< true when the road's longest piece is a junction connection
  int edge = -1;               ///< the road's longest normal edge (-1 for a pure junction road)
  std::vector<int> edges;      ///< the normal edges merged into this road, in route order
  /// Parallel lanes, leftmost first (MetaDrive's lane order); route_lanes[0] is the reference
  /// lane 0 (length, progress, checkpoint).
  std::vector<RouteLane> route_lanes;
  /// Every SUMO lane of the road (route_lanes' pieces first, then lanes of merged pieces that no
  /// route lane runs through), for "is this lane on the road" questions.
  std::vector<int> lanes;
  std::vector<double> lane_start;  ///< m, approximate s along the road where lanes[i] starts
  double total_width = 0.0;    ///< m, sum of the route lanes' widths
  double length = 0.0;         ///< m, length of route_lanes[0]
  /// m, MetaDrive's checkpoint: the end of route lane 0 shifted right to the middle of the
  /// road's lanes, (n/2 - 0.5) * width.
  Eigen::Vector2d end_point = Eigen::Vector2d::Zero();
  double bend_radius = 0.0;    ///< m, length / |turn| of route lane 0; 0 for a straight road
  double bend_direction = 0.0; ///< +1 clockwise (right turn), -1 counter-clockwise, 0 straight
  double bend_angle_deg = 0.0; ///< deg, |heading change| of route lane 0 (0 for straight roads)
};

/// Builds and tracks the route. The route is fixed for an episode; update() is called per step.
class RouteTracker {
 public:
  RouteTracker() = default;
  /// `edges`: consecutive connected normal edges of `map`. Throws std::invalid_argument for
  /// negative option values.
  RouteTracker(const RoadMap* map, const std::vector<int>& edges, const RouteTrackerOptions& options = {});

  /// Starts an episode with the ego at `p`.
  void reset(const Eigen::Vector2d& p);
  /// Localises `p` (the ego centre after a step): advances the current road when the ego has
  /// entered a later one and updates route completion. Returns the lane the ego is on (-1 if none).
  int update(const Eigen::Vector2d& p);

  const std::vector<RouteSegment>& segments() const { return segments_; }
  const std::vector<int>& edges() const { return edges_; }
  int current_segment() const { return current_; }
  const RouteSegment& segment(int i) const { return segments_.at(static_cast<size_t>(i)); }
  /// Lane the ego was localised on at the last update (-1 when off every lane).
  int current_lane() const { return lane_; }
  /// True when current_lane() belongs to the current road.
  bool lane_on_route() const;
  /// Sum of the reference-lane lengths of all roads, m.
  double total_length() const { return total_length_; }
  /// travelled / total length (MetaDrive's route_completion; may exceed 1 or be negative).
  double route_completion() const { return total_length_ > 0 ? travelled_ / total_length_ : 0.0; }
  /// Route lane of the current road for the dense reward: the one the ego's lane belongs to when
  /// it is on the current road, else 0.
  int reference_route_lane() const;
  /// A SUMO lane of the reference route lane: the ego's lane if on the current road, else the
  /// piece of route lane 0 the ego is beside.
  int reference_lane() const;
  /// `p` in the frame of route lane `route_lane` of road `segment` (extrapolated past its ends).
  LaneCoord project(int segment, int route_lane, const Eigen::Vector2d& p) const;

 private:
  double road_position(int segment, int lane, const Eigen::Vector2d& p) const;

  const RoadMap* map_ = nullptr;
  RouteTrackerOptions options_;
  std::vector<int> edges_;
  std::vector<RouteSegment> segments_;
  double total_length_ = 0.0;
  int current_ = 0;
  int lane_ = -1;
  double travelled_ = 0.0;
  double last_long_ = 0.0;  // m, s of the last position on the current road's route lane 0
  std::vector<int> scratch_;
};

}  // namespace lidarad::cosim
