// Tests apps/bev_video.cpp through `lidarad eval --video`: the MP4 decodes with one frame per
// reset and per step, at the asked size, with the ego drawn in its own colour at the centre.
#include "apps/bev_video.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/videoio.hpp>

#include "apps/eval.h"
#include "core/error.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

TEST(BevVideo, EvalWritesAFramePerResetAndStepThatDecodes) {
  const fs::path dir = testing::temp_dir("bev_video");
  const fs::path scenario = dir / "short.yaml";
  std::ofstream(scenario) << "name: short\nmap:\n  net: " << testing::net_path("straight")
                          << "\nroute:\n  from: east\ntraffic:\n  density: 0.3\ntask:\n  horizon: 40\n";
  EvalOptions o;
  o.policy = "idm-mobil";
  o.scenario = scenario.string();
  o.episodes = 2;
  o.seed = 3;
  o.progress = false;
  o.video = (dir / "bev.mp4").string();
  o.video_size = 240;
  const EvalResult r = run_eval(o);
  int steps = 0;
  for (const auto& e : r.episodes) steps += e.length;
  ASSERT_GT(steps, 0);

  cv::VideoCapture cap(o.video);
  ASSERT_TRUE(cap.isOpened()) << o.video;
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH)), 240);
  EXPECT_EQ(static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT)), 240);
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FPS), 10.0, 1e-6);
  int frames = 0;
  int ego_centred = 0;
  cv::Mat f;
  while (cap.read(f)) {
    ASSERT_EQ(f.cols, 240);
    ASSERT_EQ(f.rows, 240);
    const cv::Vec3b c = f.at<cv::Vec3b>(120, 120);  // BGR: the ego is drawn red-orange
    if (c[2] > 170 && c[0] < 120) ++ego_centred;
    ++frames;
  }
  EXPECT_EQ(frames, steps + 2);  // a frame after each of the 2 resets and after every step
  EXPECT_GE(ego_centred, frames * 9 / 10);
  fs::remove_all(dir);
}

TEST(BevVideo, BadOptionsAndUnwritablePathsAreInputErrors) {
  BevOptions o;
  o.size_px = 10;
  EXPECT_THROW(o.validate(), InputError);
  EXPECT_THROW(BevVideo("/nonexistent-dir/x.mp4", BevOptions{}), InputError);
}

}  // namespace
}  // namespace lidarad::apps
