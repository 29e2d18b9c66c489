#include "cosim/lidar.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lidarad::cosim {
namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// Distance along a ray, in the box frame, to the box [-hx, hx] x [-hy, hy]; `limit` when missed
// within [0, limit]. (ox, oy): ray origin, (rx, ry): unit direction, both in the box frame.
double slab_distance(double ox, double oy, double rx, double ry, double hx, double hy,
                     double limit) {
  double t_enter = 0.0;
  double t_exit = limit;
  const double o[2] = {ox, oy};
  const double r[2] = {rx, ry};
  const double h[2] = {hx, hy};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(r[k]) < 1e-15) {
      if (std::abs(o[k]) > h[k]) return limit;
      continue;
    }
    const double inv = 1.0 / r[k];
    double t0 = (-h[k] - o[k]) * inv;
    double t1 = (h[k] - o[k]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
    if (t_enter > t_exit) return limit;
  }
  return t_enter;
}

}  // namespace

void LidarOptions::validate() const {
  if (num_beams < 1) {
    throw std::invalid_argument("LidarOptions.num_beams must be >= 1, got " +
                                std::to_string(num_beams));
  }
  if (!(range > 0.0) || !std::isfinite(range)) {
    throw std::invalid_argument("LidarOptions.range must be a finite number > 0 (m), got " +
                                std::to_string(range));
  }
  if (!(gaussian_noise >= 0.0) || !std::isfinite(gaussian_noise)) {
    throw std::invalid_argument("LidarOptions.gaussian_noise must be a finite number >= 0, got " +
                                std::to_string(gaussian_noise));
  }
  if (!(dropout_prob >= 0.0 && dropout_prob <= 1.0)) {
    throw std::invalid_argument("LidarOptions.dropout_prob must be in [0, 1], got " +
                                std::to_string(dropout_prob));
  }
}

Lidar::Lidar(const LidarOptions& options) : options_(options) {
  options_.validate();
  beam_step_ = kTwoPi / options_.num_beams;
  beam_cos_.resize(options_.num_beams);
  beam_sin_.resize(options_.num_beams);
  for (int i = 0; i < options_.num_beams; ++i) {
    beam_cos_[i] = std::cos(i * beam_step_);
    beam_sin_[i] = std::sin(i * beam_step_);
  }
}

void Lidar::scan(const Pose2& sensor, const std::vector<OrientedBox>& obstacles,
                 std::mt19937_64* rng, float* out) const {
  const int n = options_.num_beams;
  const double range = options_.range;
  const bool noisy = options_.gaussian_noise > 0.0 || options_.dropout_prob > 0.0;
  if (noisy && rng == nullptr) {
    throw std::invalid_argument(
        "Lidar::scan: a random generator is required when gaussian_noise > 0 or "
        "dropout_prob > 0");
  }
  std::fill(out, out + n, 1.0f);
  const double inv_range = 1.0 / range;

  for (const OrientedBox& box : obstacles) {
    const double dx = box.center.x() - sensor.x;
    const double dy = box.center.y() - sensor.y;
    const double hx = 0.5 * box.length;
    const double hy = 0.5 * box.width;
    const double half_diag = std::sqrt(hx * hx + hy * hy);
    const double dist2 = dx * dx + dy * dy;
    if (dist2 > (range + half_diag) * (range + half_diag)) continue;  // broad phase

    // sensor in the box frame
    const double cb = std::cos(box.heading);
    const double sb = std::sin(box.heading);
    const double ox = -(dx * cb + dy * sb);
    const double oy = -(-dx * sb + dy * cb);
    if (std::abs(ox) <= hx && std::abs(oy) <= hy) {  // sensor inside: every beam hits at 0
      std::fill(out, out + n, 0.0f);
      break;
    }

    // beams to cast: all when the sensor is within the circumscribed circle, else the span
    // [centre angle - alpha, centre angle + alpha] that the circle subtends
    int first = 0;
    int count = n;
    if (dist2 > half_diag * half_diag) {
      const double alpha = std::asin(half_diag / std::sqrt(dist2));
      const double rel = wrap_angle(std::atan2(dy, dx) - sensor.heading);  // sensor frame
      const double lo = (rel - alpha) / beam_step_;
      const double hi = (rel + alpha) / beam_step_;
      const double lo_c = std::ceil(lo);
      count = static_cast<int>(std::floor(hi) - lo_c) + 1;
      if (count <= 0) continue;  // the span falls between two beams
      count = std::min(count, n);
      first = static_cast<int>(lo_c) % n;
      if (first < 0) first += n;
    }

    // beam directions in the box frame: beam angle relative to the box heading is phi + i*step
    const double phi = sensor.heading - box.heading;
    const double cp = std::cos(phi);
    const double sp = std::sin(phi);
    for (int k = 0, i = first; k < count; ++k, i = (i + 1 == n) ? 0 : i + 1) {
      const double rx = cp * beam_cos_[i] - sp * beam_sin_[i];
      const double ry = sp * beam_cos_[i] + cp * beam_sin_[i];
      const double t = slab_distance(ox, oy, rx, ry, hx, hy, range);
      const float reading = static_cast<float>(t * inv_range);
      if (reading < out[i]) out[i] = reading;
    }
  }

  if (!noisy) return;
  if (options_.gaussian_noise > 0.0) {
    std::normal_distribution<double> noise(0.0, options_.gaussian_noise);
    for (int i = 0; i < n; ++i) {
      out[i] = static_cast<float>(std::clamp(out[i] + noise(*rng), 0.0, 1.0));
    }
  }
  if (options_.dropout_prob > 0.0) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < n; ++i) {
      if (u(*rng) < options_.dropout_prob) out[i] = 0.0f;
    }
  }
}

}  // namespace lidarad::cosim
