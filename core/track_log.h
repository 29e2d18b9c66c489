// Logged tracks (a ScenarioNet import's tracks file) for kinematic replay in the env.
#pragma once

#include <string>
#include <vector>

namespace lidarad {

/// One logged object of a tracks file. All arrays have TrackLog::num_steps entries; values at
/// invalid frames are meaningless.
struct Track {
  std::string id;
  std::string type;        ///< VEHICLE, PEDESTRIAN, CYCLIST, ...
  double length = 0.0;     ///< m
  double width = 0.0;      ///< m
  std::vector<bool> valid; ///< [T] object present at frame k
  std::vector<double> x;   ///< [T] centre, m, net frame
  std::vector<double> y;   ///< [T] centre, m, net frame
  std::vector<double> heading;  ///< [T] rad CCW from +x
  std::vector<double> vx;  ///< [T] m/s, net frame
  std::vector<double> vy;  ///< [T] m/s, net frame
};

/// A tracks file (the schema's replay format): frame k is at time k * dt.
struct TrackLog {
  double dt = 0.1;       ///< s between frames
  int num_steps = 0;     ///< T
  std::string sdc_id;    ///< id of the ego's (SDC's) track
  std::vector<Track> tracks;

  /// The track with this id, or nullptr.
  const Track* find(const std::string& id) const;
  /// The SDC's track (never nullptr for a log from load_track_log).
  const Track& sdc() const;
};

/// Reads a tracks JSON file. Throws lidarad::InputError (file name included) when it is missing,
/// not JSON, lacks a key, has arrays whose length is not num_steps, or has no sdc track.
TrackLog load_track_log(const std::string& path);

}  // namespace lidarad
