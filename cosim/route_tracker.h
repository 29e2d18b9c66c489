// The ego's planned route as a sequence of "roads" (MetaDrive's route roads), and the per-step
// localisation on it: current road, current lane, progress, route completion.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "cosim/road_map.h"

namespace lidarad::cosim {

/// One road of the route: a normal edge, or the junction lanes that join two route edges.
struct RouteSegment {
  bool junction = false;       ///< true for the internal lanes between two route edges
  int edge = -1;               ///< normal edge index (-1 for a junction segment)
  std::vector<int> lanes;      ///< lane indices, leftmost first (MetaDrive's lane order)
  double total_width = 0.0;    ///< m, sum of the lane widths
  double length = 0.0;         ///< m, length of lanes[0] (the reference lane 0)
  Eigen::Vector2d end_point = Eigen::Vector2d::Zero();  ///< m, middle of the lanes' end points
  double bend_radius = 0.0;    ///< m, 0 for a straight road
  double bend_direction = 0.0; ///< +1 clockwise (right turn), -1 counter-clockwise, 0 straight
  double bend_angle_deg = 0.0; ///< deg, |heading change| of lanes[0] (0 for straight roads)
};

/// Builds and tracks the route. The route is fixed for an episode; update() is called per step.
class RouteTracker {
 public:
  RouteTracker() = default;
  /// `edges`: consecutive connected normal edges of `map`.
  RouteTracker(const RoadMap* map, const std::vector<int>& edges);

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
  /// Reference lane for the dense reward: the ego's lane if on the current road, else lane 0.
  int reference_lane() const;

 private:
  const RoadMap* map_ = nullptr;
  std::vector<int> edges_;
  std::vector<RouteSegment> segments_;
  double total_length_ = 0.0;
  int current_ = 0;
  int lane_ = -1;
  double travelled_ = 0.0;
  double last_long_ = 0.0;  // long of the last position on the current road's lanes[0]
  std::vector<int> scratch_;
};

}  // namespace lidarad::cosim
