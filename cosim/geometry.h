// Planar (2-D, world x/y) geometry used by the ego, the LiDAR and collision checks: poses,
// oriented boxes, box overlap and ray casting against boxes.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

namespace lidarad::cosim {

/// A planar pose of a vehicle centre in the world frame.
struct Pose2 {
  double x = 0.0;        ///< m, world x (SUMO net frame)
  double y = 0.0;        ///< m, world y
  double heading = 0.0;  ///< rad, counter-clockwise from +x
};

/// A rectangle in the world plane: a vehicle footprint or an obstacle.
struct OrientedBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< m, world frame
  double heading = 0.0;  ///< rad, counter-clockwise from +x, direction of the length axis
  double length = 0.0;   ///< m, extent along the heading (>= 0)
  double width = 0.0;    ///< m, extent across the heading (>= 0)

  /// The four corners, counter-clockwise, starting at front-left:
  /// front-left, rear-left, rear-right, front-right (m, world frame).
  std::array<Eigen::Vector2d, 4> corners() const;

  /// True when `p` (m, world frame) lies inside the box or on its boundary.
  bool contains(const Eigen::Vector2d& p) const;
};

/// Separating-axis test of two oriented boxes. Boxes that only touch (share a boundary point)
/// count as overlapping; a small tolerance of 1e-12 m absorbs rounding.
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);

/// Distance (m) along the ray origin + t * unit_dir to the first point of `box`, for t in
/// [0, max_range]; std::nullopt when the ray misses the box within that range. An origin inside
/// (or on the boundary of) the box gives 0. `unit_dir` must have length 1.
std::optional<double> ray_box_distance(const Eigen::Vector2d& origin,
                                       const Eigen::Vector2d& unit_dir, const OrientedBox& box,
                                       double max_range);

/// `a` (rad) wrapped to (-pi, pi].
double wrap_angle(double a);

}  // namespace lidarad::cosim
