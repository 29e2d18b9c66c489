// The road network as the env needs it: lanes and junction shapes of a SUMO net, point-to-lane
// localisation, the drivable-area test, lane/edge connectivity and routing.
//
// Lane frame: s = arc length along the lane centre line (m, from its start), lateral = offset
// from the centre line, positive to the RIGHT of the driving direction (MetaDrive's convention).
// Lanes are polylines; projections beyond either end extrapolate the first/last segment.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

namespace lidarad::cosim {

/// One lane of the net (normal or internal/junction lane).
struct Lane {
  std::string id;                       ///< SUMO lane id, e.g. "east_0" or ":c_0_0"
  int edge = -1;                        ///< index into RoadMap::edges()
  int index = 0;                        ///< SUMO lane index in its edge: 0 = rightmost
  double width = 3.2;                   ///< m
  double speed_limit = 13.89;           ///< m/s
  double length = 0.0;                  ///< m, polyline length
  std::vector<Eigen::Vector2d> shape;   ///< centre line, m, world frame, >= 2 points
  std::vector<double> cum_s;            ///< m, arc length at each shape point ([0] = 0)
  std::vector<int> successors;          ///< lanes one can drive into from the end of this lane
  std::vector<int> predecessors;        ///< lanes that lead into this lane
  bool internal = false;                ///< a lane inside a junction
};

/// One edge (road) of the net.
struct Edge {
  std::string id;              ///< SUMO edge id
  std::string from_node;       ///< junction id at the start ("" for internal edges)
  std::string to_node;         ///< junction id at the end
  std::vector<int> lanes;      ///< lane indices into RoadMap::lanes(), by SUMO index (0 = rightmost)
  std::vector<int> successors; ///< normal edges reachable through a junction connection
  bool internal = false;       ///< an internal (junction) edge
};

/// A junction's area (polygon in the world frame).
struct Junction {
  std::string id;
  std::vector<Eigen::Vector2d> shape;  ///< m, world frame; may be empty for dead ends
};

/// m: slack at a lane's side edges in RoadMap::lanes_at. SUMO writes lane shapes rounded to
/// 0.01 m, so two adjacent lanes can leave a gap of about 0.01 m; a point on their common edge
/// must still be on a lane.
inline constexpr double kLaneSurfaceTolerance = 0.02;

/// A point expressed in a lane's frame.
struct LaneCoord {
  double s = 0.0;        ///< m along the lane (negative before its start, > length past its end)
  double lateral = 0.0;  ///< m, positive right of the driving direction
  double heading = 0.0;  ///< rad CCW from +x, lane direction at s
};

/// `p` in the frame of the polyline `shape` (cum_s: arc length at each point, m); extrapolates
/// the first and last segments. Used for lanes and for logged reference paths.
LaneCoord project_polyline(const std::vector<Eigen::Vector2d>& shape, const std::vector<double>& cum_s,
                           const Eigen::Vector2d& p);

/// Signed total heading change along a polyline (rad, counter-clockwise positive); segments
/// shorter than 1e-9 m are skipped.
double polyline_turn_angle(const std::vector<Eigen::Vector2d>& shape);
/// polyline_turn_angle of a lane's centre line.
double lane_turn_angle(const Lane& lane);

/// A road network loaded from a SUMO .net.xml. Immutable after load().
class RoadMap {
 public:
  /// Parses `net_file`. Throws InputError "file:line: what" for a missing or malformed net.
  static std::shared_ptr<const RoadMap> load(const std::string& net_file);

  const std::string& net_file() const { return net_file_; }
  const std::vector<Lane>& lanes() const { return lanes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  const std::vector<Junction>& junctions() const { return junctions_; }
  const Lane& lane(int i) const { return lanes_.at(static_cast<size_t>(i)); }
  const Edge& edge(int i) const { return edges_.at(static_cast<size_t>(i)); }

  /// Index of the edge / lane with SUMO id `id`, or -1.
  int find_edge(const std::string& id) const;
  int find_lane(const std::string& id) const;

  /// `p` in the frame of lane `lane`.
  LaneCoord project(int lane, const Eigen::Vector2d& p) const;
  /// The world point at (s, lateral) of lane `lane`, and the lane heading there.
  Eigen::Vector2d point_at(int lane, double s, double lateral = 0.0) const;
  double heading_at(int lane, double s) const;

  /// Lanes whose surface (|lateral| <= width/2 + kLaneSurfaceTolerance, 0 <= s <= length;
  /// rounded with radius width/2 at an end where another lane joins) contains `p`.
  void lanes_at(const Eigen::Vector2d& p, std::vector<int>* out) const;
  /// True when `p` lies inside a junction polygon.
  bool in_junction(const Eigen::Vector2d& p) const;
  /// True when `p` lies on a lane surface or inside a junction polygon.
  bool is_drivable(const Eigen::Vector2d& p) const;

  /// Normal edges in the opposite direction of edge `e` (same end nodes, swapped).
  const std::vector<int>& opposite_edges(int e) const { return opposite_.at(static_cast<size_t>(e)); }
  /// Internal lanes that lead from edge `from` to edge `to` (the chain pieces of each connection).
  std::vector<int> connection_lanes(int from, int to) const;
  /// The same internal lanes as one chain per connection, each in driving order (SUMO splits a
  /// connection that waits inside the junction, e.g. a left turn, into several pieces).
  std::vector<std::vector<int>> connection_chains(int from, int to) const;
  /// Shortest (by length) sequence of normal edges from `from` to `to` (both included), or empty.
  std::vector<int> shortest_route(int from, int to) const;
  /// Normal edges with no successor (network exits) / no predecessor (network entries).
  std::vector<int> sink_edges() const;
  std::vector<int> source_edges() const;
  /// Length (m) of edge `e` (its rightmost lane).
  double edge_length(int e) const;

 private:
  RoadMap() = default;
  void build_index();

  std::string net_file_;
  std::vector<Lane> lanes_;
  std::vector<Edge> edges_;
  std::vector<Junction> junctions_;
  std::vector<std::vector<int>> opposite_;
  std::unordered_map<std::string, int> edge_by_id_;
  std::unordered_map<std::string, int> lane_by_id_;
  // (from normal edge, to normal edge) -> internal lanes of the connections between them
  std::unordered_map<long long, std::vector<int>> connection_lanes_;
  std::unordered_map<long long, std::vector<std::vector<int>>> connection_chains_;

  // uniform grid over lane segments and junction polygons for point queries
  struct SegmentRef {
    int lane;
    int segment;
  };
  double cell_ = 10.0;  // m
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<SegmentRef>> cells_;
  std::vector<std::vector<int>> junction_cells_;
  int cell_of(const Eigen::Vector2d& p) const;
};

}  // namespace lidarad::cosim
