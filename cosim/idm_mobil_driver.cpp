#include "cosim/idm_mobil_driver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lidarad::cosim {
namespace {

constexpr double kNone = -1e9;
constexpr double kFar = 1e4;  // m, gap used when there is no leader

bool in_segment(const RouteSegment& seg, int lane) {
  return std::find(seg.lanes.begin(), seg.lanes.end(), lane) != seg.lanes.end();
}

constexpr double kBendLookahead = 100.0;  // m of path checked for bends
constexpr double kBendStep = 1.0;         // m between curvature samples
constexpr double kLinkLookahead = 60.0;   // m to the next junction link whose right of way is read
constexpr double kMaxStopDecel = 6.0;     // m/s^2: a closed link nearer than this stops is driven through
constexpr double kFoeWaitZone = 12.0;     // m before its stop line where a foe that goes first waits
constexpr double kFoeWaitSpeed = 3.0;     // m/s: slower foes there are waiting or starting

// true when the vehicle's centre stands on lane `l`'s surface within `zone` m of its end
bool near_lane_end(const RoadMap& map, int l, const Eigen::Vector2d& p, double zone) {
  const Lane& lane = map.lane(l);
  const LaneCoord c = map.project(l, p);
  return std::abs(c.lateral) <= 0.5 * lane.width && c.s > lane.length - zone && c.s <= lane.length + 1.0;
}

}  // namespace

void IdmMobilOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v)) throw std::invalid_argument(std::string("IdmMobilOptions.") + name + " must be > 0");
  };
  positive(desired_speed_kmh, "desired_speed_kmh");
  positive(max_accel, "max_accel");
  positive(comfort_decel, "comfort_decel");
  positive(time_headway, "time_headway");
  positive(min_gap, "min_gap");
  positive(delta, "delta");
  positive(safe_decel, "safe_decel");
  positive(max_lateral_accel, "max_lateral_accel");
  positive(curvature_window, "curvature_window");
  positive(stanley_gain, "stanley_gain");
  positive(stanley_softening, "stanley_softening");
  positive(conflict_radius, "conflict_radius");
  if (politeness < 0.0 || politeness > 1.0) throw std::invalid_argument("IdmMobilOptions.politeness must be in [0, 1]");
  if (lane_change_threshold < 0.0) throw std::invalid_argument("IdmMobilOptions.lane_change_threshold must be >= 0");
  if (lane_change_cooldown < 0.0) throw std::invalid_argument("IdmMobilOptions.lane_change_cooldown must be >= 0");
  if (conflict_horizon < 0.0) throw std::invalid_argument("IdmMobilOptions.conflict_horizon must be >= 0");
  if (!(junction_patience >= 0.0)) throw std::invalid_argument("IdmMobilOptions.junction_patience must be >= 0");
  if (!(stop_line_gap >= 0.0)) throw std::invalid_argument("IdmMobilOptions.stop_line_gap must be >= 0");
  if (speed_gain < 0.0) throw std::invalid_argument("IdmMobilOptions.speed_gain must be >= 0");
}

IdmMobilDriver::IdmMobilDriver(const IdmMobilOptions& options) : options_(options) { options_.validate(); }

void IdmMobilDriver::begin_episode(const DrivingEnv& env) {
  target_lane_ = env.route().current_lane() >= 0 ? env.route().current_lane() : env.route().reference_lane();
  since_change_ = 1e9;
  waited_ = 0.0;
}

IdmMobilDriver::Path IdmMobilDriver::path_from(const DrivingEnv& env, int lane, int segment) const {
  const RoadMap& map = *env.scenario().map;
  const auto& segs = env.route().segments();
  Path p;
  p.lanes.push_back(lane);
  p.offsets.push_back(0.0);
  double length = map.lane(lane).length;
  int seg = segment;
  // at least one step past the first lane, however long it is: a lane that does not lead on
  // along the route must be known as a dead end from its start (MOBIL's strategic change)
  while ((length < 150.0 || p.lanes.size() == 1) && p.lanes.size() < 12) {
    const int last = p.lanes.back();
    int next = -1;
    // ahead = 0: the next piece of a junction lane chain (SUMO splits internal lanes)
    for (int ahead = 0; ahead <= 2 && next < 0 && seg + ahead < static_cast<int>(segs.size()); ++ahead)
      for (int s : map.lane(last).successors)
        if (in_segment(segs[static_cast<size_t>(seg + ahead)], s)) {
          next = s;
          seg += ahead;
          break;
        }
    if (next < 0) {
      p.dead_end = seg + 1 < static_cast<int>(segs.size());
      break;
    }
    p.offsets.push_back(length);
    p.lanes.push_back(next);
    length += map.lane(next).length;
  }
  p.length = length;
  return p;
}

double IdmMobilDriver::along(const DrivingEnv& env, const Path& path, const Eigen::Vector2d& p, double tol) const {
  const RoadMap& map = *env.scenario().map;
  for (size_t i = 0; i < path.lanes.size(); ++i) {
    const Lane& l = map.lane(path.lanes[i]);
    const LaneCoord c = map.project(path.lanes[i], p);
    const bool first = i == 0;
    if (std::abs(c.lateral) <= 0.5 * l.width + tol && c.s <= l.length && (c.s >= 0.0 || (first && c.s > -30.0)))
      return path.offsets[i] + c.s;
  }
  return kNone;
}

double IdmMobilDriver::idm(double v, double v0, double gap, double dv) const {
  const auto& o = options_;
  const double s_star = o.min_gap + std::max(0.0, v * o.time_headway + v * dv / (2.0 * std::sqrt(o.max_accel * o.comfort_decel)));
  const double free = 1.0 - std::pow(std::max(0.0, v) / std::max(0.1, v0), o.delta);
  return o.max_accel * (free - (s_star / std::max(0.1, gap)) * (s_star / std::max(0.1, gap)));
}

void IdmMobilDriver::neighbours(const DrivingEnv& env, const Path& path, double s, double* lead_gap, double* lead_v,
                                double* follow_gap, double* follow_v) const {
  *lead_gap = kFar;
  *lead_v = 0.0;
  *follow_gap = kFar;
  *follow_v = 0.0;
  const double ego_half = 0.5 * env.ego().params().chassis_length;
  for (const auto& v : env.state().vehicles) {
    const double sv = along(env, path, v.box.center, 0.3);
    if (sv < -1e8) continue;
    const double d = sv - s;
    const double half = 0.5 * v.box.length;
    if (d >= 0.0) {
      const double gap = d - ego_half - half;
      if (gap < *lead_gap) {
        *lead_gap = gap;
        *lead_v = v.speed;
      }
    } else {
      const double gap = -d - ego_half - half;
      if (gap < *follow_gap) {
        *follow_gap = gap;
        *follow_v = v.speed;
      }
    }
  }
}

double IdmMobilDriver::free_speed(const DrivingEnv& env, const Path& path, double s) const {
  const RoadMap& map = *env.scenario().map;
  double v0 = options_.desired_speed_kmh / 3.6;
  // slow down in time for a lower cap ahead
  auto cap_at = [&](double cap, double dist) {
    v0 = std::min(v0, std::sqrt(cap * cap + 2.0 * options_.comfort_decel * std::max(0.0, dist)));
  };
  for (size_t i = 0; i < path.lanes.size(); ++i) {
    const double dist = path.offsets[i] - s;
    if (dist > kBendLookahead) break;
    cap_at(map.lane(path.lanes[i]).speed_limit, dist);
  }
  // bends: the heading change across a window of the path, wherever it happens (arcs, junction
  // lanes, polyline vertices, lane joints)
  auto heading = [&](double x) {
    x = std::clamp(x, 0.0, path.length);
    size_t k = 0;
    while (k + 1 < path.lanes.size() && path.offsets[k + 1] <= x) ++k;
    return map.heading_at(path.lanes[k], x - path.offsets[k]);
  };
  const double w = options_.curvature_window;
  for (double d = 0.0; d <= kBendLookahead && s + d - 0.5 * w < path.length; d += kBendStep) {
    const double turn = std::abs(wrap_angle(heading(s + d + 0.5 * w) - heading(s + d - 0.5 * w)));
    if (turn < 1e-3) continue;
    cap_at(std::sqrt(options_.max_lateral_accel * w / turn), d);
  }
  return v0;
}

Action IdmMobilDriver::act(const DrivingEnv& env) {
  const RoadMap& map = *env.scenario().map;
  const RouteTracker& route = env.route();
  const auto& segs = route.segments();
  const int seg_index = route.current_segment();
  const RouteSegment& seg = segs[static_cast<size_t>(seg_index)];
  const Pose2 pose = env.state().ego_pose;
  const Eigen::Vector2d c(pose.x, pose.y);
  const double v = std::max(0.0, env.state().ego_speed);
  const double dt = 0.1;
  since_change_ += dt;

  int lane = route.current_lane();
  if (lane < 0 || !in_segment(seg, lane)) lane = route.reference_lane();
  if (target_lane_ < 0 || !(in_segment(seg, target_lane_) || in_segment(segs[std::min(segs.size() - 1, static_cast<size_t>(seg_index) + 1)], target_lane_)))
    target_lane_ = lane;
  if (!in_segment(seg, target_lane_)) target_lane_ = lane;

  // a lane is on the route when its chain reaches the next road (or this is the last road)
  auto reaches = [&](const Path& p) { return !p.dead_end; };
  auto path_end_gap = [&](const Path& p, double s) {
    // a lane chain that cannot continue the route ends in a virtual stopped obstacle
    if (reaches(p)) return kFar;
    return p.length - s - 0.5 * env.ego().params().chassis_length;
  };

  Path cur = path_from(env, target_lane_, seg_index);
  double s_cur = along(env, cur, c, 2.0);
  if (s_cur < -1e8) s_cur = map.project(target_lane_, c).s;
  const double v0 = free_speed(env, cur, s_cur);
  double lg, lv, fg, fv;
  neighbours(env, cur, s_cur, &lg, &lv, &fg, &fv);
  double a_cur = idm(v, v0, std::min(lg, path_end_gap(cur, s_cur)), v - (lg < path_end_gap(cur, s_cur) ? lv : 0.0));

  // MOBIL on the normal road's neighbouring lanes
  if (!seg.junction && since_change_ > options_.lane_change_cooldown && target_lane_ == lane) {
    const auto& edge_lanes = map.edge(seg.edge).lanes;
    const int idx = map.lane(lane).index;
    double best_gain = options_.lane_change_threshold;
    int best = -1;
    const bool must_change = !reaches(cur);
    // strategic target: the nearest lane index of this road from which the route goes on
    int valid_index = -1;
    if (must_change) {
      for (size_t k = 0; k < edge_lanes.size(); ++k)
        if (reaches(path_from(env, edge_lanes[k], seg_index)) &&
            (valid_index < 0 || std::abs(static_cast<int>(k) - idx) < std::abs(valid_index - idx)))
          valid_index = static_cast<int>(k);
    }
    for (int d : {+1, -1}) {
      const int ni = idx + d;
      if (ni < 0 || ni >= static_cast<int>(edge_lanes.size())) continue;
      const int cand = edge_lanes[static_cast<size_t>(ni)];
      Path p = path_from(env, cand, seg_index);
      const double s = along(env, p, c, 3.0);
      if (s < -1e8) continue;
      double clg, clv, cfg, cfv;
      neighbours(env, p, s, &clg, &clv, &cfg, &cfv);
      // safety: the new follower must not brake harder than safe_decel
      const double a_new_follower = cfg < kFar ? idm(cfv, options_.desired_speed_kmh / 3.6, cfg, cfv - v) : 0.0;
      if (a_new_follower < -options_.safe_decel || cfg < 1.0 || clg < 1.0) continue;
      const double end_gap = path_end_gap(p, s);
      const double a_cand = idm(v, free_speed(env, p, s), std::min(clg, end_gap), v - (clg < end_gap ? clv : 0.0));
      const double a_follower_before = cfg < kFar ? idm(cfv, options_.desired_speed_kmh / 3.6, cfg + clg, cfv - clv) : 0.0;
      double gain = a_cand - a_cur + options_.politeness * (a_new_follower - a_follower_before);
      if (must_change && valid_index >= 0 && std::abs(ni - valid_index) < std::abs(idx - valid_index))
        gain += 10.0;  // strategic: one lane closer to where the route continues
      if (!must_change && !reaches(p)) gain -= 10.0;      // never leave the route's lanes
      if (gain > best_gain) {
        best_gain = gain;
        best = cand;
      }
    }
    if (best >= 0) {
      target_lane_ = best;
      since_change_ = 0.0;
      cur = path_from(env, target_lane_, seg_index);
      s_cur = along(env, cur, c, 3.0);
      if (s_cur < -1e8) s_cur = map.project(target_lane_, c).s;
      neighbours(env, cur, s_cur, &lg, &lv, &fg, &fv);
      a_cur = std::min(a_cur, idm(v, v0, std::min(lg, path_end_gap(cur, s_cur)), v - lv));
    }
  }

  // SUMO's right of way at the next junction link of the path: while SUMO holds it closed, or a
  // foe that goes first waits at its stop line, the stop line is a stopped obstacle (unless the
  // ego can no longer stop there, or has waited junction_patience at a standstill)
  const double half_length = 0.5 * env.ego().params().chassis_length;
  for (size_t k = 1; k < cur.lanes.size(); ++k) {
    const Lane& before = map.lane(cur.lanes[k - 1]);
    const Lane& via = map.lane(cur.lanes[k]);
    if (before.internal || !via.internal) continue;
    const double gap = cur.offsets[k] - s_cur - half_length;  // front bumper to the stop line
    if (gap > kLinkLookahead || gap < -0.5) break;
    const auto right = env.traffic().link_right(before.id, via.id);
    if (!right) break;
    bool foe_waiting = false;
    for (const auto& foe_id : right->priority_foe_lanes) {
      const int foe = map.find_lane(foe_id);
      if (foe < 0) continue;
      for (const auto& o : env.state().vehicles)
        foe_waiting = foe_waiting || (o.speed < kFoeWaitSpeed && near_lane_end(map, foe, o.box.center, kFoeWaitZone));
    }
    const bool closed = !right->open || foe_waiting;
    if (!closed) waited_ = 0.0;
    else if (v < 0.5 && gap < options_.stop_line_gap + 3.0) waited_ += dt;
    if (closed && waited_ < options_.junction_patience && gap >= v * v / (2.0 * kMaxStopDecel) - 0.5)
      a_cur = std::min(a_cur, idm(v, v0, std::max(0.1, gap - options_.stop_line_gap + options_.min_gap), v));
    break;
  }

  // crossing traffic: straight-line predictions that meet our path ahead make us yield; a
  // vehicle moving along our heading now, or along our path where it would meet us, is traffic
  // in a neighbouring lane, not a crossing
  auto crossing = [](double a, double b) {
    const double rel = std::abs(wrap_angle(a - b));
    return rel >= 20.0 * M_PI / 180.0 && rel <= 160.0 * M_PI / 180.0;
  };
  double a = a_cur;
  for (const auto& other : env.state().vehicles) {
    if (!crossing(other.box.heading, pose.heading)) continue;
    const Eigen::Vector2d dir(std::cos(other.box.heading), std::sin(other.box.heading));
    for (double t = 0.25; t <= options_.conflict_horizon + 1e-9; t += 0.25) {
      const Eigen::Vector2d po = other.box.center + other.speed * t * dir;
      const double se = s_cur + std::max(v, 2.0) * t;
      size_t i = 0;
      while (i + 1 < cur.lanes.size() && cur.offsets[i + 1] <= se) ++i;
      if (!crossing(other.box.heading, map.heading_at(cur.lanes[i], se - cur.offsets[i]))) continue;
      const Eigen::Vector2d pe = map.point_at(cur.lanes[i], se - cur.offsets[i]);
      if ((po - pe).norm() < options_.conflict_radius) {
        const double gap = std::max(0.1, std::max(v, 2.0) * t - options_.conflict_radius);
        a = std::min(a, idm(v, v0, gap, v));
        break;
      }
    }
  }

  // longitudinal command: IDM acceleration as feed-forward through the car's force limits
  const auto& prm = env.ego().params();
  const double mass = prm.mass;
  const double resist = 4.0 * prm.rolling_brake / prm.brake_impulse_dt / mass;  // m/s^2
  const double throttle_scale = 4.0 * prm.max_engine_force / mass;
  const double brake_scale = std::min(prm.friction * 9.81, 4.0 * prm.max_brake_force / prm.brake_impulse_dt / mass);
  double acc_cmd;
  if (a >= 0.0) acc_cmd = (a + resist) / throttle_scale;
  else acc_cmd = a / brake_scale;
  if (v < 0.3 && a < 0.0) acc_cmd = -1.0;  // hold still

  // Stanley steering at the front axle on the target lane's centre line, with the lane's
  // curvature as feed-forward (tracks tight junction turns without cutting the corner)
  const Eigen::Vector2d fwd(std::cos(pose.heading), std::sin(pose.heading));
  const Eigen::Vector2d front = c + prm.front_axle * fwd;
  double sf = along(env, cur, front, 4.0);
  if (sf < -1e8) sf = s_cur + prm.front_axle;
  auto path_heading = [&](double s) {
    size_t k = 0;
    while (k + 1 < cur.lanes.size() && cur.offsets[k + 1] <= s) ++k;
    return map.heading_at(cur.lanes[k], s - cur.offsets[k]);
  };
  auto path_point = [&](double s) {
    size_t k = 0;
    while (k + 1 < cur.lanes.size() && cur.offsets[k + 1] <= s) ++k;
    return map.point_at(cur.lanes[k], s - cur.offsets[k]);
  };
  const Eigen::Vector2d on_path = path_point(sf);
  const double h_path = path_heading(sf);
  const Eigen::Vector2d err = front - on_path;
  const double cross_track = std::cos(h_path) * err.y() - std::sin(h_path) * err.x();  // left of the path > 0
  const double preview = std::max(2.0, 0.3 * v);
  const double curvature = wrap_angle(path_heading(sf + preview) - path_heading(std::max(0.0, sf - preview))) / (2.0 * preview);
  const double wheelbase = prm.front_axle + prm.rear_axle;
  // in tight turns aim a little to the outside, so the rear's off-tracking stays off the kerb
  const double outward = std::clamp(-curvature * options_.turn_outward_gain, -0.6, 0.6);  // m, left > 0
  const double delta = std::atan(wheelbase * curvature) + wrap_angle(h_path - pose.heading) -
                       std::atan2(options_.stanley_gain * (cross_track - outward), options_.stanley_softening + v);
  const double steer = delta / (prm.max_steering_deg * M_PI / 180.0);
  return Action{std::clamp(acc_cmd, -1.0, 1.0), std::clamp(steer, -1.0, 1.0)};
}

}  // namespace lidarad::cosim
