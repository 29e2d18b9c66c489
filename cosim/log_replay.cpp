#include "cosim/log_replay.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace lidarad::cosim {
namespace {

constexpr double kOverlapForward = 8.0;   // m, ScenarioEnv skips cars this close ahead/behind the ego ...
constexpr double kOverlapSide = 2.0;      // m, ... and this close to its side where they appear
constexpr double kReactiveBehind = -1.0;  // m, reactive: at least this far ahead (negative = behind)
constexpr double kReactiveSide = 15.0;    // m, reactive: within this lateral distance
constexpr double kReactivePath = 5.0;     // m, reactive: logged path at least this long ...
constexpr double kReactiveVariance = 9.0; // m^2, ... and position variance above (std 3 m)
constexpr double kReactiveSpeed = 40.0 / 3.6;  // m/s, TrajectoryIDMPolicy's target speed
constexpr double kKinematicMaxSpeed = 70.0;    // m/s, never limits a logged car

}  // namespace

void LogReplay::reset(std::shared_ptr<const Scenario> scenario) {
  scenario_ = std::move(scenario);
  const size_t n = scenario_->log->tracks.size();
  handle_.assign(n, VehicleHandle{});
  skip_.assign(n, 0);
  type_added_.assign(n, 0);
  kinematic_.clear();
  frame_ = 0;
}

bool LogReplay::hand_to_sumo(TrafficBackend& backend, size_t i) {
  const Scenario& sc = *scenario_;
  const Track& t = sc.log->tracks[i];
  double path = 0.0, mx = 0.0, my = 0.0, m2 = 0.0;
  int n = 0, last = -1;
  for (size_t j = 0; j < t.valid.size(); ++j) {
    if (!t.valid[j]) continue;
    if (last >= 0) path += std::hypot(t.x[j] - t.x[static_cast<size_t>(last)], t.y[j] - t.y[static_cast<size_t>(last)]);
    mx += t.x[j];
    my += t.y[j];
    m2 += t.x[j] * t.x[j] + t.y[j] * t.y[j];
    ++n;
    last = static_cast<int>(j);
  }
  const double var = n > 0 ? m2 / n - (mx / n) * (mx / n) - (my / n) * (my / n) : 0.0;
  const size_t k = static_cast<size_t>(frame_);
  const Eigen::Vector2d at(t.x[k], t.y[k]);
  sc.map->lanes_at(at, &scratch_lanes_);
  if (!(path > kReactivePath && var > kReactiveVariance && !scratch_lanes_.empty() && last >= 0)) return false;
  const int lane = scratch_lanes_.front();
  const int from = sc.map->lane(lane).edge;
  if (sc.map->edge(from).internal) return false;
  std::vector<int> end_lanes;
  sc.map->lanes_at(Eigen::Vector2d(t.x[static_cast<size_t>(last)], t.y[static_cast<size_t>(last)]), &end_lanes);
  std::vector<int> route = {from};
  if (!end_lanes.empty()) {
    auto r = sc.map->shortest_route(from, sc.map->lane(end_lanes.front()).edge);
    if (!r.empty()) route = r;
  }
  std::vector<std::string> ids;
  for (int e : route) ids.push_back(sc.map->edge(e).id);
  const RouteHandle sumo_route = backend.add_route(ids);
  VehicleTypeSpec vt;
  vt.id = "log_" + std::to_string(i);
  vt.length = t.length;
  vt.width = std::max(0.1, t.width);
  vt.max_speed = kReactiveSpeed;
  backend.add_vehicle_type(vt);
  const double s = sc.map->project(lane, at).s;
  backend.add_vehicle(sumo_route, vt.id, sc.map->lane(lane).index,
                      std::min(sc.map->lane(lane).length, std::max(0.0, s + 0.5 * t.length)), std::hypot(t.vx[k], t.vy[k]));
  return true;
}

void LogReplay::update(TrafficBackend& backend, int frame, const Pose2& ego) {
  const Scenario& sc = *scenario_;
  const TrackLog& log = *sc.log;
  frame_ = frame;
  const Eigen::Vector2d ego_fwd(std::cos(ego.heading), std::sin(ego.heading));
  const Eigen::Vector2d ego_left(-ego_fwd.y(), ego_fwd.x());
  for (size_t i = 0; i < log.tracks.size(); ++i) {
    const Track& t = log.tracks[i];
    if (t.id == log.sdc_id || skip_[i]) continue;
    const bool valid = frame < log.num_steps && t.valid[static_cast<size_t>(frame)] && t.length > 0.0;
    if (!valid) {
      if (handle_[i].valid()) {
        backend.remove_vehicle(handle_[i]);
        kinematic_.erase(handle_[i]);
        handle_[i] = {};
      }
      continue;
    }
    const size_t k = static_cast<size_t>(frame);
    const Pose2 pose{t.x[k], t.y[k], t.heading[k]};
    const double speed = std::hypot(t.vx[k], t.vy[k]);
    if (handle_[i].valid()) {
      backend.move_vehicle(handle_[i], pose, speed, t.length);
      continue;
    }
    const Eigen::Vector2d rel = Eigen::Vector2d(pose.x, pose.y) - Eigen::Vector2d(ego.x, ego.y);
    const double fwd = rel.dot(ego_fwd), side = rel.dot(ego_left);
    // ScenarioEnv skips cars that overlap the ego where they appear
    if (std::abs(fwd) < kOverlapForward && std::abs(side) < kOverlapSide && frame <= 1) {
      skip_[i] = 1;
      continue;
    }
    if (sc.spec.reactive && frame <= 1 && fwd < kReactiveBehind && std::abs(side) < kReactiveSide &&
        std::abs(wrap_angle(pose.heading - ego.heading)) < M_PI / 2 && hand_to_sumo(backend, i)) {
      skip_[i] = 1;  // SUMO drives it from here on
      continue;
    }
    VehicleTypeSpec vt;
    vt.id = "log_" + std::to_string(i);
    vt.length = t.length;
    vt.width = std::max(0.1, t.width);
    vt.max_speed = kKinematicMaxSpeed;
    if (!type_added_[i]) backend.add_vehicle_type(vt);
    type_added_[i] = 1;
    handle_[i] = backend.add_kinematic_vehicle(vt.id, pose, speed, t.length);
    kinematic_.insert(handle_[i]);
  }
}

void LogReplay::vehicles(const std::vector<TrafficVehicle>& sumo_nearby, const Eigen::Vector2d& centre, double radius,
                         std::vector<TrafficVehicle>* out) const {
  out->clear();
  for (const auto& v : sumo_nearby)
    if (!kinematic_.count(v.handle)) out->push_back(v);
  // the sensors see the log exactly (SUMO's copies only make SUMO's own traffic react to them)
  const TrackLog& log = *scenario_->log;
  if (frame_ < log.num_steps) {
    const size_t k = static_cast<size_t>(frame_);
    for (size_t i = 0; i < log.tracks.size(); ++i) {
      if (!handle_[i].valid()) continue;
      const Track& t = log.tracks[i];
      TrafficVehicle v;
      v.handle = handle_[i];
      v.box.center = Eigen::Vector2d(t.x[k], t.y[k]);
      v.box.heading = t.heading[k];
      v.box.length = t.length;
      v.box.width = t.width;
      v.speed = std::hypot(t.vx[k], t.vy[k]);
      if ((v.box.center - centre).norm() <= radius) out->push_back(v);
    }
  }
  std::sort(out->begin(), out->end(), [](const TrafficVehicle& a, const TrafficVehicle& b) { return a.handle < b.handle; });
}

}  // namespace lidarad::cosim
