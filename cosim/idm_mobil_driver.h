// The paper's rule-based baseline: IDM longitudinal control on the leader of the ego's lane,
// MOBIL lane choice, and Stanley steering along the route's lane centre lines, all through
// the same [acc, steer] action as the learned agents. It reads the env's privileged state (road
// map, route, nearby vehicles, SUMO's right of way at junctions), which the learned agents never
// see.
#pragma once

#include <vector>

#include "core/action.h"
#include "cosim/driving_env.h"

namespace lidarad::cosim {

/// IDM + MOBIL + Stanley parameters. Defaults: IDM after Treiber et al. (as in SUMO),
/// MOBIL after highway-env (politeness 0, threshold 0.2 m/s^2, safe deceleration 2 m/s^2).
struct IdmMobilOptions {
  double desired_speed_kmh = 50.0;  ///< IDM v0, capped by the lane speed limits ahead
  double max_accel = 2.0;           ///< m/s^2, IDM a
  double comfort_decel = 3.0;       ///< m/s^2, IDM b
  double time_headway = 1.2;        ///< s, IDM T
  double min_gap = 3.0;             ///< m, IDM s0 (bumper to bumper)
  double delta = 4.0;               ///< IDM acceleration exponent
  double politeness = 0.0;          ///< MOBIL p
  double lane_change_threshold = 0.2;  ///< m/s^2, MOBIL incentive threshold
  double safe_decel = 2.0;          ///< m/s^2, MOBIL: the new follower may brake at most this
  double lane_change_cooldown = 3.0;  ///< s between lane changes
  double max_lateral_accel = 2.0;   ///< m/s^2, limits the speed in bends: v <= sqrt(a_lat * R)
  /// m, R above is the local radius of the path ahead: this arc length over the heading change
  /// across it (sampled every metre for 100 m), so a polyline kink counts as the bend it is
  double curvature_window = 4.0;
  double stanley_gain = 1.5;        ///< Stanley cross-track gain k (1/s): atan(k e / (v_s + v))
  double stanley_softening = 1.0;   ///< m/s, Stanley softening speed v_s
  double turn_outward_gain = 5.0;   ///< m^2: aim |curvature| * this (<= 0.6 m) outside the lane centre in turns
  double conflict_horizon = 2.5;    ///< s, other vehicles' straight-line predictions checked
  double conflict_radius = 3.5;     ///< m, predicted centre distance that counts as a conflict
  double speed_gain = 0.5;          ///< 1/s, speed-error feedback on top of the IDM feed-forward
  /// s: at a junction link SUMO holds closed (a foe with the right of way coming or waiting, a
  /// red light) the driver stops at the stop line; after this long at a standstill there it goes
  /// on its own crossing-traffic predictions (SUMO's drivers grow impatient too)
  double junction_patience = 20.0;
  double stop_line_gap = 1.0;       ///< m, front bumper to the stop line when stopped there

  /// Throws std::invalid_argument naming the first invalid field.
  void validate() const;
};

/// A rule-based driver. Call begin_episode() after each env reset, then act() every step.
class IdmMobilDriver {
 public:
  explicit IdmMobilDriver(const IdmMobilOptions& options = {});
  void begin_episode(const DrivingEnv& env);
  Action act(const DrivingEnv& env);
  const IdmMobilOptions& options() const { return options_; }
  /// The lane the driver currently aims for (road-map lane index).
  int target_lane() const { return target_lane_; }

 private:
  // a chain of lanes along the route starting at one lane, with their start offsets (m)
  struct Path {
    std::vector<int> lanes;
    std::vector<double> offsets;
    bool dead_end = false;  // ends before the route's last road: the route cannot go on from it
    double length = 0.0;    // m
  };
  Path path_from(const DrivingEnv& env, int lane, int segment) const;
  // position of `p` along `path` (m) if it lies on one of its lanes, else < -1e8
  double along(const DrivingEnv& env, const Path& path, const Eigen::Vector2d& p, double tolerance) const;
  double idm(double v, double v0, double gap, double dv) const;
  // leader (gap, speed) and follower (gap, speed) of a position on a path
  void neighbours(const DrivingEnv& env, const Path& path, double s, double* lead_gap, double* lead_v,
                  double* follow_gap, double* follow_v) const;
  double free_speed(const DrivingEnv& env, const Path& path, double s) const;

  IdmMobilOptions options_;
  int target_lane_ = -1;
  double since_change_ = 1e9;
  double waited_ = 0.0;  // s at a standstill before the closed junction link ahead
};

}  // namespace lidarad::cosim
