#include "cosim/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lidarad::cosim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTouchTolerance = 1e-12;  // m, boundary slack for "touching counts"

// unit vectors of the box's length and width axes
Eigen::Vector2d length_axis(const OrientedBox& b) {
  return {std::cos(b.heading), std::sin(b.heading)};
}
Eigen::Vector2d width_axis(const OrientedBox& b) {
  return {-std::sin(b.heading), std::cos(b.heading)};
}

// half-extent of the box's projection onto unit axis `n`
double projected_radius(const OrientedBox& b, const Eigen::Vector2d& n) {
  return 0.5 * b.length * std::abs(length_axis(b).dot(n)) +
         0.5 * b.width * std::abs(width_axis(b).dot(n));
}

}  // namespace

std::array<Eigen::Vector2d, 4> OrientedBox::corners() const {
  const Eigen::Vector2d u = length_axis(*this) * (0.5 * length);
  const Eigen::Vector2d v = width_axis(*this) * (0.5 * width);
  return {center + u + v, center - u + v, center - u - v, center + u - v};
}

bool OrientedBox::contains(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d d = p - center;
  return std::abs(d.dot(length_axis(*this))) <= 0.5 * length + kTouchTolerance &&
         std::abs(d.dot(width_axis(*this))) <= 0.5 * width + kTouchTolerance;
}

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  const Eigen::Vector2d d = b.center - a.center;
  const std::array<Eigen::Vector2d, 4> axes = {length_axis(a), width_axis(a), length_axis(b),
                                               width_axis(b)};
  for (const Eigen::Vector2d& n : axes) {
    if (std::abs(d.dot(n)) > projected_radius(a, n) + projected_radius(b, n) + kTouchTolerance) {
      return false;  // separating axis found
    }
  }
  return true;
}

std::optional<double> ray_box_distance(const Eigen::Vector2d& origin,
                                       const Eigen::Vector2d& unit_dir, const OrientedBox& box,
                                       double max_range) {
  // slab test in the box frame
  const Eigen::Vector2d d = origin - box.center;
  const Eigen::Vector2d u = length_axis(box);
  const Eigen::Vector2d v = width_axis(box);
  const double o[2] = {d.dot(u), d.dot(v)};
  const double r[2] = {unit_dir.dot(u), unit_dir.dot(v)};
  const double half[2] = {0.5 * box.length, 0.5 * box.width};
  double t_enter = 0.0;
  double t_exit = max_range;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(r[k]) < 1e-300) {
      if (std::abs(o[k]) > half[k] + kTouchTolerance) return std::nullopt;  // parallel, outside
      continue;
    }
    const double inv = 1.0 / r[k];
    double t0 = (-half[k] - o[k]) * inv;
    double t1 = (half[k] - o[k]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
    if (t_enter > t_exit + kTouchTolerance) return std::nullopt;
  }
  if (t_enter > max_range) return std::nullopt;
  return t_enter;
}

double wrap_angle(double a) {
  if (!std::isfinite(a)) return a;
  double w = std::fmod(a + kPi, 2.0 * kPi);  // (-2pi, 2pi)
  if (w < 0.0) w += 2.0 * kPi;               // [0, 2pi)
  w -= kPi;                                  // [-pi, pi)
  if (w <= -kPi) w += 2.0 * kPi;             // (-pi, pi]
  return w;
}

}  // namespace lidarad::cosim
