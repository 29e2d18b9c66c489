// A headless bird's-eye view of evaluation episodes as an MP4 video (`lidarad eval --video FILE`):
// road surfaces from the net (lanes and junctions, the route's lanes tinted), traffic, the ego
// (coloured apart), its LiDAR rays and a HUD with seed, step, speed, action, reward and return.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cosim/driving_env.h"

namespace lidarad::apps {

/// How the view is drawn. The view is north-up (world +y up) and centred on the ego.
struct BevOptions {
  int size_px = 720;           ///< frame width and height, pixels (>= 64)
  double span_m = 80.0;        ///< world metres across the frame (> 0)
  double fps = 10.0;           ///< frames per second of the file (10 = one frame per 0.1 s env step)
  bool lidar_rays = true;      ///< draw the 240 LiDAR beams (hits bright, misses faint)

  /// Throws InputError naming the bad field.
  void validate() const;
};

/// Writes one frame per call to an MP4 file (OpenCV VideoWriter, MPEG-4 part 2 `mp4v`).
class BevVideo {
 public:
  /// Opens `path` for writing; throws InputError when OpenCV cannot write it.
  BevVideo(const std::string& path, const BevOptions& options);
  ~BevVideo();
  BevVideo(const BevVideo&) = delete;
  BevVideo& operator=(const BevVideo&) = delete;

  /// Draws the env as it is now (after a reset or a step). `obs` is the observation of that
  /// state ([259]: its LiDAR block gives the rays), `step` the env step in the episode (0 after
  /// the reset), `reward` the step's reward and `episode_return` the sum so far.
  void add_frame(const cosim::DrivingEnv& env, uint64_t seed, int step, const std::vector<float>& obs, double reward,
                 double episode_return);

  /// Frames written so far.
  int frames() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int frames_ = 0;
};

}  // namespace lidarad::apps
