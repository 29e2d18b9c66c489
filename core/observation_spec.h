// The layout of the flat observation vector, the only thing model/ knows of the environment.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "core/action.h"

namespace lidarad {

/// A named, contiguous slice of the observation vector.
struct ObservationGroup {
  std::string name;  ///< "ego", "navigation" or "lidar" for the default task
  int offset = 0;    ///< index of the first element in the flat vector
  int size = 0;      ///< number of elements
};

/// Names the groups of the flat observation and the action bounds.
///
/// The default (MetaDrive's LidarStateObservation) is 259 float values in [0, 1]:
/// ego state 0-8, navigation 9-18, LiDAR 19-258 (see docs/task.md for every entry).
struct ObservationSpec {
  std::vector<ObservationGroup> groups;  ///< in vector order, non-overlapping, covering [0, dim)
  int action_dim = Action::kDim;         ///< number of action components
  ActionBounds action_bounds;            ///< bounds of every action component

  /// Total length of the observation vector.
  int dim() const {
    int d = 0;
    for (const auto& g : groups) d += g.size;
    return d;
  }

  /// The group called `name`; throws std::out_of_range when there is none.
  const ObservationGroup& group(const std::string& name) const {
    for (const auto& g : groups)
      if (g.name == name) return g;
    throw std::out_of_range("ObservationSpec: no observation group named '" + name + "'");
  }

  /// True when a group called `name` exists.
  bool has_group(const std::string& name) const {
    for (const auto& g : groups)
      if (g.name == name) return true;
    return false;
  }

  /// The MetaDrive-equivalent layout: 9 ego + 10 navigation + `num_lidar_beams` LiDAR values.
  static ObservationSpec metadrive(int num_lidar_beams = 240) {
    ObservationSpec spec;
    spec.groups = {{"ego", 0, kEgoDim},
                   {"navigation", kEgoDim, kNavigationDim},
                   {"lidar", kEgoDim + kNavigationDim, num_lidar_beams}};
    return spec;
  }

  static constexpr int kEgoDim = 9;          ///< ego-state entries (MetaDrive order)
  static constexpr int kNavigationDim = 10;  ///< 2 checkpoints x 5 entries
};

}  // namespace lidarad
