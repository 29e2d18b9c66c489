#include "apps/bev_video.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/error.h"

namespace lidarad::apps {
namespace {

// colours, BGR
const cv::Scalar kBackground(40, 40, 40);
const cv::Scalar kLane(95, 95, 95);
const cv::Scalar kRouteLane(105, 120, 95);
const cv::Scalar kJunction(85, 85, 85);
const cv::Scalar kLaneLine(150, 150, 150);
const cv::Scalar kTraffic(200, 160, 60);
const cv::Scalar kEgo(40, 90, 235);
const cv::Scalar kRayHit(80, 200, 255);
const cv::Scalar kRayMiss(52, 56, 58);
const cv::Scalar kText(235, 235, 235);

}  // namespace

void BevOptions::validate() const {
  if (size_px < 64) throw InputError("--video-size must be >= 64 px, got " + std::to_string(size_px));
  if (!(span_m > 0.0) || !std::isfinite(span_m)) throw InputError("BevOptions.span_m must be > 0 m");
  if (!(fps > 0.0) || !std::isfinite(fps)) throw InputError("BevOptions.fps must be > 0");
}

struct BevVideo::Impl {
  BevOptions o;
  cv::VideoWriter writer;
  cv::Mat frame;
  double scale = 1.0;  // px per m
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();

  // world (m) -> pixel, north-up, centred on `centre`
  cv::Point px(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::lround(o.size_px / 2.0 + (p.x() - centre.x()) * scale)),
            static_cast<int>(std::lround(o.size_px / 2.0 - (p.y() - centre.y()) * scale))};
  }

  void box(const cosim::OrientedBox& b, const cv::Scalar& colour) {
    const auto c = b.corners();
    std::vector<cv::Point> pts;
    for (const auto& v : c) pts.push_back(px(v));
    cv::fillConvexPoly(frame, pts, colour, cv::LINE_AA);
    // the front edge (front-left to front-right) in white, so the heading reads at a glance
    cv::line(frame, pts[0], pts[3], cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  }

  void lanes(const cosim::DrivingEnv& env) {
    const auto& map = *env.scenario().map;
    const double reach = 0.75 * o.span_m;  // draw what may enter the frame
    std::set<int> route_edges(env.route().edges().begin(), env.route().edges().end());
    for (const auto& j : map.junctions()) {
      if (j.shape.size() < 3) continue;
      std::vector<cv::Point> pts;
      for (const auto& p : j.shape) pts.push_back(px(p));
      cv::fillPoly(frame, std::vector<std::vector<cv::Point>>{pts}, kJunction, cv::LINE_AA);
    }
    for (const auto& lane : map.lanes()) {
      bool near = false;
      for (const auto& p : lane.shape) near = near || (p - centre).norm() < reach + lane.length;
      if (!near) continue;
      const bool on_route = route_edges.count(lane.edge) > 0;
      const int thickness = std::max(1, static_cast<int>(std::lround(lane.width * scale)));
      std::vector<cv::Point> pts;
      for (const auto& p : lane.shape) pts.push_back(px(p));
      cv::polylines(frame, pts, false, on_route ? kRouteLane : kLane, thickness, cv::LINE_AA);
    }
    // lane borders of normal lanes, thin
    for (const auto& lane : map.lanes()) {
      if (lane.internal) continue;
      for (size_t i = 0; i + 1 < lane.shape.size(); ++i) {
        const Eigen::Vector2d d = lane.shape[i + 1] - lane.shape[i];
        if (d.norm() < 1e-6) continue;
        const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized() * (lane.width / 2.0);
        cv::line(frame, px(lane.shape[i] + n), px(lane.shape[i + 1] + n), kLaneLine, 1, cv::LINE_AA);
        cv::line(frame, px(lane.shape[i] - n), px(lane.shape[i + 1] - n), kLaneLine, 1, cv::LINE_AA);
      }
    }
  }
};

BevVideo::BevVideo(const std::string& path, const BevOptions& options) : impl_(std::make_unique<Impl>()) {
  options.validate();
  impl_->o = options;
  impl_->scale = options.size_px / options.span_m;
  impl_->frame = cv::Mat(options.size_px, options.size_px, CV_8UC3);
  if (!impl_->writer.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.fps,
                          cv::Size(options.size_px, options.size_px), true)) {
    throw InputError(path + ": cannot write the video (OpenCV's VideoWriter refused it; expected a writable .mp4 path)");
  }
}

BevVideo::~BevVideo() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
}

void BevVideo::add_frame(const cosim::DrivingEnv& env, uint64_t seed, int step, const std::vector<float>& obs,
                         double reward, double episode_return) {
  Impl& v = *impl_;
  const cosim::EnvState& st = env.state();
  v.centre = Eigen::Vector2d(st.ego_pose.x, st.ego_pose.y);
  v.frame.setTo(kBackground);
  v.lanes(env);
  if (v.o.lidar_rays && env.observation_spec().has_group("lidar")) {
    const auto& g = env.observation_spec().group("lidar");
    const double range = env.options().lidar.range;
    const cv::Point from = v.px(v.centre);
    for (int i = 0; i < g.size && g.offset + i < static_cast<int>(obs.size()); ++i) {
      const double r = std::clamp(static_cast<double>(obs[static_cast<size_t>(g.offset + i)]), 0.0, 1.0);
      const double a = st.ego_pose.heading + 2.0 * M_PI * i / g.size;
      const Eigen::Vector2d end = v.centre + r * range * Eigen::Vector2d(std::cos(a), std::sin(a));
      cv::line(v.frame, from, v.px(end), r < 1.0 ? kRayHit : kRayMiss, 1, cv::LINE_AA);
    }
  }
  for (const auto& car : st.vehicles) v.box(car.box, kTraffic);
  v.box(st.ego_box, kEgo);
  char hud[256];
  std::snprintf(hud, sizeof(hud), "seed %llu  step %d  %.1f km/h", static_cast<unsigned long long>(seed), step,
                3.6 * st.ego_speed);
  const double font = 0.45 * v.o.size_px / 480.0;  // the HUD keeps its share of the frame
  const int line = static_cast<int>(std::lround(22 * v.o.size_px / 480.0));
  cv::putText(v.frame, hud, {8, line}, cv::FONT_HERSHEY_SIMPLEX, font, kText, 1, cv::LINE_AA);
  std::snprintf(hud, sizeof(hud), "acc %+.2f  steer %+.2f  reward %+.3f  return %.2f", st.last_action.acc,
                st.last_action.steer, reward, episode_return);
  cv::putText(v.frame, hud, {8, 2 * line}, cv::FONT_HERSHEY_SIMPLEX, font, kText, 1, cv::LINE_AA);
  v.writer.write(v.frame);
  ++frames_;
}

}  // namespace lidarad::apps
