// Planar 360-degree LiDAR against oriented boxes (MetaDrive's default ego LiDAR).
#pragma once

#include <random>
#include <vector>

#include "cosim/geometry.h"

namespace lidarad::cosim {

/// LiDAR description (immutable once a Lidar is built). Defaults are MetaDrive 0.4.3's
/// vehicle_config.lidar (spec §1).
struct LidarOptions {
  int num_beams = 240;         ///< beams evenly spread over 360 degrees (>= 1)
  double range = 50.0;         ///< m, maximum distance (> 0)
  double gaussian_noise = 0.0; ///< std of N(0, s) added to each normalised reading (>= 0)
  double dropout_prob = 0.0;   ///< probability that a reading is set to 0, in [0, 1]

  /// Throws std::invalid_argument naming the bad field and the expected range.
  void validate() const;
};

/// A planar LiDAR. Beam i points at sensor.heading + i * 2*pi / num_beams: beam 0 straight ahead,
/// beams sweeping counter-clockwise (beam num_beams/4 points left). Each reading is
/// distance / range of the nearest box hit along the beam, 1.0 when nothing is hit within range;
/// a sensor inside a box reads 0 on every beam (spec §1).
///
/// Broad phase: boxes whose circumscribed circle lies beyond `range` are skipped, and only the
/// beams inside a box's angular span are cast against it. scan() allocates nothing.
class Lidar {
 public:
  /// Validates `options` (see LidarOptions::validate) and precomputes the beam directions.
  explicit Lidar(const LidarOptions& options);

  /// The options this LiDAR was built with.
  const LidarOptions& options() const { return options_; }

  /// Writes num_beams readings in [0, 1] to `out`.
  /// @param sensor     sensor pose in the world frame (MetaDrive: the vehicle centre)
  /// @param obstacles  boxes to hit (the caller leaves out the ego's own footprint)
  /// @param rng        random source for noise and dropout. Nullable: may be null only when
  ///                   gaussian_noise == 0 and dropout_prob == 0 (else std::invalid_argument).
  /// @param out        [num_beams] output, beam order as above
  /// With noise, N(0, gaussian_noise) is added and the result clipped to [0, 1]; then each
  /// reading is set to 0 with probability dropout_prob (MetaDrive semantics).
  void scan(const Pose2& sensor, const std::vector<OrientedBox>& obstacles, std::mt19937_64* rng,
            float* out) const;

 private:
  LidarOptions options_;
  double beam_step_;                ///< rad, 2*pi / num_beams
  std::vector<double> beam_cos_;    ///< [num_beams] cos(i * beam_step_)
  std::vector<double> beam_sin_;    ///< [num_beams] sin(i * beam_step_)
};

}  // namespace lidarad::cosim
