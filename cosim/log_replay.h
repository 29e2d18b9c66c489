// Log replay (ScenarioEnv, spec/metadrive-task.md §8): every logged track but the SDC is shown at
// its logged pose each step, as a kinematic SUMO vehicle (so that SUMO's own traffic reacts to
// it), or, with reactive traffic, handed to SUMO's IDM when it is a moving car behind the ego.
// Poses are vehicle centres in the world frame (m, rad CCW from +x); speeds m/s.
#pragma once

#include <memory>
#include <set>
#include <vector>

#include <Eigen/Core>

#include "cosim/geometry.h"
#include "cosim/scenario.h"
#include "cosim/traffic_backend.h"

namespace lidarad::cosim {

/// The replay state of one episode.
class LogReplay {
 public:
  /// Starts an episode of `scenario` (which must have a log); nothing is placed yet.
  void reset(std::shared_ptr<const Scenario> scenario);

  /// Places frame `frame` of every logged track for the next SUMO step: tracks that become
  /// valid appear (unless they overlap the ego at `ego` where they first appear), invalid ones
  /// leave.
  void update(TrafficBackend& backend, int frame, const Pose2& ego);

  /// The vehicles the sensors see: SUMO's vehicles `sumo_nearby` without the kinematic copies,
  /// plus the logged tracks of the current frame within `radius` m of `centre`, by handle.
  void vehicles(const std::vector<TrafficVehicle>& sumo_nearby, const Eigen::Vector2d& centre, double radius,
                std::vector<TrafficVehicle>* out) const;

  /// The log frame shown at the last update.
  int frame() const { return frame_; }

 private:
  // a moving car behind the ego is handed to SUMO's IDM on the lane it is on; false if not possible
  bool hand_to_sumo(TrafficBackend& backend, size_t track);

  std::shared_ptr<const Scenario> scenario_;
  std::vector<VehicleHandle> handle_;  // per track: the kinematic copy in SUMO (invalid = none)
  std::vector<char> skip_;        // per track: overlapped the ego at spawn, or handed to SUMO
  std::vector<char> type_added_;  // per track: the track's SUMO vehicle type exists
  std::set<VehicleHandle> kinematic_;  // the SUMO vehicles that mirror log tracks
  std::vector<int> scratch_lanes_;
  int frame_ = 0;
};

}  // namespace lidarad::cosim
