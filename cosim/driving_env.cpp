#include "cosim/driving_env.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <ode/ode.h>
#include <spdlog/spdlog.h>

#include "core/error.h"

namespace lidarad::cosim {
namespace {

constexpr double kMaxSpeedKmh = 80.0;      // MetaDrive max_speed_km_h (speed entry, reward)
constexpr double kTotalWidth = 18.0;       // m, (MAX_LANE_NUM 3 + 1) * MAX_LANE_WIDTH 4.5
constexpr double kNaviPointDist = 50.0;    // m, NAVI_POINT_DIST
constexpr double kMaxCurveRadius = 60.0;   // m, max of BlockParameterSpace.CURVE.radius
constexpr double kMaxCurveAngle = 135.0;   // deg
constexpr double kLateralScale = 4.5;      // m, ego[8] normalisation
constexpr double kSuccessBand = 5.0;       // m, arrive_dest longitudinal band
constexpr double kMinDrivenForSuccess = 2.0;  // m the ego must have moved before a success counts

inline float clip01(double v) { return static_cast<float>(std::clamp(v, 0.0, 1.0)); }

}  // namespace

DrivingEnv::DrivingEnv(ScenarioProvider scenarios, const EnvOptions& options)
    : provider_(std::move(scenarios)),
      options_(options),
      spec_(ObservationSpec::metadrive(options.lidar.num_beams)),
      lidar_(options.lidar),
      spawner_(options.traffic) {
  if (!provider_) throw InputError("DrivingEnv: no scenario provider");
  if (options_.physics_substeps < 1) throw InputError("DrivingEnv: physics_substeps must be >= 1");
  if (options_.context_radius < options_.lidar.range)
    throw InputError("DrivingEnv: context_radius must be at least the LiDAR range");
  backend_ = make_traffic_backend(options_.backend);
  ego_ = std::make_unique<EgoVehicle>(EgoVehicleParams{});
}

DrivingEnv::~DrivingEnv() = default;

std::vector<float> DrivingEnv::reset(uint64_t seed) {
  auto next = provider_(seed);
  if (!next) throw InputError("DrivingEnv: the scenario provider returned no scenario for seed " + std::to_string(seed));
  if (next != scenario_) {
    scenario_ = std::move(next);
    spawner_.set_scenario(scenario_);
  }
  const Scenario& sc = *scenario_;
  seed_ = seed;
  rng_.seed(seed);
  steps_ = 0;
  done_ = false;

  // SUMO: a fresh simulation for this seed
  SumoStartOptions so;
  so.net_file = sc.net_file;
  so.seed = seed;
  so.gui = options_.gui;
  so.attach_port = options_.attach_port;
  so.server_port = options_.server_port;
  so.sumo_binary = options_.sumo_binary;
  so.context_radius = options_.context_radius;
  backend_->start(so);
  for (const auto& c : sc.vehicle_classes) backend_->add_vehicle_type(c.type);
  backend_->add_vehicle_type(sc.ego_type);

  // route, spawn lane and ego parameters from the seed
  std::uniform_int_distribution<size_t> pick_route(0, sc.routes.size() - 1);
  const auto& route_edges = sc.routes[pick_route(rng_)];
  route_ = RouteTracker(sc.map.get(), route_edges);
  const auto& first = sc.map->edge(route_edges.front());
  int lane_index = sc.spec.spawn_lane;
  if (lane_index < 0) lane_index = std::uniform_int_distribution<int>(0, static_cast<int>(first.lanes.size()) - 1)(rng_);
  const int spawn_lane = first.lanes[static_cast<size_t>(lane_index)];
  EgoVehicleParams params;
  if (options_.sample_ego_parameters) params = EgoVehicleParams::sample(rng_);
  ego_ = std::make_unique<EgoVehicle>(params);
  // ODE's QuickStep shuffles constraints with a process-global RNG: seed it per episode
  dRandSetSeed(static_cast<unsigned long>(seed));
  Eigen::Vector2d p = sc.map->point_at(spawn_lane, sc.spec.spawn_position);
  Pose2 pose{p.x(), p.y(), sc.map->heading_at(spawn_lane, sc.spec.spawn_position)};
  double speed0 = sc.spec.initial_speed;
  if (sc.log) {
    // replay scenarios: the ego starts at the logged SDC's first valid pose and speed
    const Track& sdc = sc.log->sdc();
    size_t k0 = 0;
    while (k0 + 1 < sdc.valid.size() && !sdc.valid[k0]) ++k0;
    p = Eigen::Vector2d(sdc.x[k0], sdc.y[k0]);
    pose = Pose2{p.x(), p.y(), sdc.heading[k0]};
    speed0 = std::hypot(sdc.vx[k0], sdc.vy[k0]);
  }
  ego_->reset(pose, speed0);

  std::vector<std::string> ids;
  for (int e : route_edges) ids.push_back(sc.map->edge(e).id);
  backend_->add_ego(backend_->add_route(ids), sc.ego_type.id, lane_index,
                    std::min(sc.spec.spawn_position + 0.5 * params.chassis_length, sc.map->edge_length(route_edges.front())),
                    sc.spec.initial_speed);
  spawner_.reset(*backend_, rng_, ego_->pose(), route_edges.front());
  // two SUMO steps: the first inserts everybody, the second reports the ego's surroundings
  backend_->step();
  backend_->move_ego(ego_->pose(), ego_->forward_speed(), params.chassis_length);
  if (sc.log) {
    replay_.reset(scenario_);
    replay_.update(*backend_, 0, ego_->pose());
  }
  backend_->step();

  route_.reset(p);
  last_heading_ = pose.heading;
  yaw_change_ = 0.0;
  driven_ = 0.0;
  state_ = EnvState{};
  state_.last_action = Action{};
  std::vector<float> obs;
  observe(&obs);
  return obs;
}

void DrivingEnv::teleport_ego(const Pose2& pose, double speed) {
  driven_ += std::hypot(pose.x - state_.ego_pose.x, pose.y - state_.ego_pose.y);
  ego_->reset(pose, speed);
  last_heading_ = pose.heading;
  state_.ego_pose = ego_->pose();
  state_.ego_box = ego_->footprint();
  route_.reset(Eigen::Vector2d(pose.x, pose.y));
  backend_->move_ego(pose, speed, ego_->params().chassis_length);
}

void DrivingEnv::step_traffic_only() {
  if (backend_->ego_in_network()) backend_->remove_ego();
  backend_->step();
  spawner_.replace(*backend_, rng_, backend_->arrived_last_step());
}

int DrivingEnv::ego_edge() const {
  const int lane = route_.current_lane();
  return lane >= 0 ? scenario_->map->lane(lane).edge : -1;
}

StepResult DrivingEnv::step(const Action& action) {
  action.check_finite("DrivingEnv::step");
  if (done_) throw std::logic_error("DrivingEnv::step called after the episode ended; call reset() first");
  const Action a{std::clamp(action.acc, -1.0, 1.0), std::clamp(action.steer, -1.0, 1.0)};
  StepResult out;
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  // ego physics: the action is held for every substep
  ego_->apply(a);
  for (int k = 0; k < options_.physics_substeps; ++k) ego_->substep();
  state_.last_action = a;
  ++steps_;
  if (!ego_->is_finite()) {
    ++physics_errors_;
    spdlog::warn("ego physics state became non-finite at step {} (seed {}); episode cut", steps_, seed_);
    done_ = true;
    out.obs.assign(static_cast<size_t>(spec_.dim()), 0.5f);
    out.terminated = true;
    out.info.reason = TerminationReason::kPhysicsError;
    out.info.step = steps_;
    return out;
  }
  const auto t1 = Clock::now();
  // SUMO: the ego is placed first, so the traffic reacts to where it is now
  const Pose2 pose = ego_->pose();
  backend_->move_ego(pose, std::max(0.0, ego_->forward_speed()), ego_->params().chassis_length);
  if (scenario_->log) replay_.update(*backend_, steps_, pose);
  spawner_.wake(*backend_, ego_edge());
  backend_->step();
  spawner_.replace(*backend_, rng_, backend_->arrived_last_step());
  const auto t2 = Clock::now();

  // localisation and dense reward (both positions on the same reference lane)
  const Eigen::Vector2d prev(state_.ego_pose.x, state_.ego_pose.y);
  const Eigen::Vector2d now(pose.x, pose.y);
  driven_ += (now - prev).norm();
  out.info.current_lane = route_.update(now);
  const int road = route_.current_segment();
  const int ref = route_.reference_route_lane();
  const double progress = route_.project(road, ref, now).s - route_.project(road, ref, prev).s;
  const double speed_kmh = std::max(0.0, ego_->forward_speed()) * 3.6;
  const auto& rw = scenario_->spec.reward;
  out.info.dense_reward = rw.driving * progress + rw.speed * (speed_kmh / kMaxSpeedKmh);
  out.info.speed_kmh = speed_kmh;
  out.info.step = steps_;
  yaw_change_ = std::abs(wrap_angle(pose.heading - last_heading_));
  last_heading_ = pose.heading;

  observe(&out.obs);
  const auto t3 = Clock::now();
  evaluate_termination(&out.info);
  out.info.route_completion = scenario_->log ? reference_completion(now) : route_.route_completion();
  out.reward = out.info.dense_reward;
  if (out.info.success) {
    out.reward = rw.success;
    out.info.reason = TerminationReason::kSuccess;
  } else if (out.info.out_of_road) {
    out.reward = -rw.out_of_road;
    out.info.reason = TerminationReason::kOutOfRoad;
  } else if (out.info.crash_vehicle) {
    out.reward = -rw.crash_vehicle;
    out.info.reason = TerminationReason::kCrashVehicle;
  }
  out.terminated = out.info.reason != TerminationReason::kNone;
  if (!out.terminated && steps_ >= scenario_->spec.horizon) {
    out.truncated = true;
    out.info.reason = TerminationReason::kHorizon;
  }
  done_ = out.terminated || out.truncated;
  const auto t4 = Clock::now();
  profile_.physics += std::chrono::duration<double>(t1 - t0).count();
  profile_.traffic += std::chrono::duration<double>(t2 - t1).count();
  profile_.sensors += std::chrono::duration<double>(t3 - t2).count();
  profile_.task += std::chrono::duration<double>(t4 - t3).count();
  ++profile_.steps;
  return out;
}

void DrivingEnv::evaluate_termination(StepInfo* info) {
  const Scenario& sc = *scenario_;
  const RoadMap& map = *sc.map;
  const Eigen::Vector2d c(state_.ego_pose.x, state_.ego_pose.y);
  // success
  if (sc.spec.success == SuccessRule::kRouteEnd) {
    const int last_road = static_cast<int>(route_.segments().size()) - 1;
    const auto& last = route_.segment(last_road);
    if (!last.junction) {
      const int final_lane = static_cast<int>(last.route_lanes.size()) - 1;  // rightmost lane of the final road
      const LaneCoord lc = route_.project(last_road, final_lane, c);
      const double L = last.route_lanes.back().length;
      const double w = last.route_lanes.back().width;
      const double n = static_cast<double>(last.route_lanes.size());
      info->success = lc.s > L - kSuccessBand && lc.s < L + kSuccessBand && lc.lateral >= (0.5 - n) * w && lc.lateral <= 0.5 * w;
    }
  } else {
    const double rc = sc.log ? reference_completion(c) : route_.route_completion();
    info->success = rc > sc.spec.success_route_completion;
  }
  // a log whose reference is (nearly) complete at the spawn must not count before the ego drove
  if (driven_ < kMinDrivenForSuccess) info->success = false;
  // out of road
  if (sc.spec.out_of_road == OutOfRoadRule::kRoadSurface) {
    bool off = !map.is_drivable(c);
    if (!off) {
      const auto& seg = route_.segment(route_.current_segment());
      for (const auto& corner : state_.ego_box.corners()) {
        map.lanes_at(corner, &scratch_lanes_);
        const bool in_junction = map.in_junction(corner);
        if (scratch_lanes_.empty() && !in_junction) {
          off = true;  // over the outer road edge
          break;
        }
        if (!seg.junction && !in_junction && !scratch_lanes_.empty()) {
          // over the solid centre line: the corner lies only on lanes of the opposite direction
          const auto& opp = map.opposite_edges(seg.edge);
          bool only_opposite = true;
          for (int l : scratch_lanes_)
            if (std::find(opp.begin(), opp.end(), map.lane(l).edge) == opp.end()) only_opposite = false;
          if (only_opposite && !opp.empty()) {
            off = true;
            break;
          }
        }
      }
    }
    info->out_of_road = off;
  } else if (sc.log) {
    // ScenarioEnv: farther than max_lateral_dist from the logged ego path, or behind its start
    const LaneCoord lc = project_polyline(sc.reference_path, sc.reference_cum_s, c);
    info->out_of_road = std::abs(lc.lateral) > sc.spec.max_lateral_dist || reference_completion(c) < -0.1;
  } else {
    const double lateral = route_.project(route_.current_segment(), 0, c).lateral;
    info->out_of_road = std::abs(lateral) > sc.spec.max_lateral_dist || route_.route_completion() < -0.1;
  }
  // crash: the ego's box overlaps a vehicle's box (our own test, not SUMO's)
  for (const auto& v : state_.vehicles)
    if (boxes_overlap(state_.ego_box, v.box)) {
      info->crash_vehicle = true;
      break;
    }
}

void DrivingEnv::observe(std::vector<float>* obs) {
  const RoadMap& map = *scenario_->map;
  state_.ego_pose = ego_->pose();
  state_.ego_speed = ego_->forward_speed();
  state_.ego_box = ego_->footprint();
  if (scenario_->log) {
    replay_.vehicles(backend_->nearby_vehicles(), Eigen::Vector2d(state_.ego_pose.x, state_.ego_pose.y),
                     options_.context_radius, &state_.vehicles);
  } else {
    state_.vehicles = backend_->nearby_vehicles();
  }
  obs->assign(static_cast<size_t>(spec_.dim()), 0.0f);
  float* o = obs->data();
  const Pose2& pose = state_.ego_pose;
  const Eigen::Vector2d c(pose.x, pose.y);
  const auto& seg = route_.segment(route_.current_segment());

  // ego state (MetaDrive order)
  const int road = route_.current_segment();
  const double left_dist = route_.project(road, 0, c).lateral + 0.5 * seg.route_lanes.front().width;
  o[0] = clip01(left_dist / kTotalWidth);
  o[1] = clip01((seg.total_width - left_dist) / kTotalWidth);
  const int last_lane = static_cast<int>(seg.route_lanes.size()) - 1;
  const double lane_heading = route_.project(road, last_lane, c).heading;
  o[2] = clip01(std::cos(pose.heading - (lane_heading - M_PI / 2)) / 2.0 + 0.5);
  const double v_kmh = std::max(0.0, ego_->forward_speed()) * 3.6;
  o[3] = clip01((v_kmh + 1.0) / (kMaxSpeedKmh + 1.0));
  // MetaDrive divides the normalised steering action by 60 here (a quirk that pins the entry
  // near 0.5); we report the intended quantity: the front-wheel angle over the maximum angle
  const double max_steer = ego_->params().max_steering_deg * M_PI / 180.0;
  o[4] = clip01((ego_->steering_angle() / max_steer + 1.0) / 2.0);
  o[5] = clip01((state_.last_action.steer + 1.0) / 2.0);
  o[6] = clip01((state_.last_action.acc + 1.0) / 2.0);
  o[7] = clip01(std::acos(std::clamp(std::cos(yaw_change_), 0.0, 1.0)) / 0.1);
  const int cur = route_.current_lane() >= 0 ? route_.current_lane() : route_.reference_lane();
  o[8] = clip01((map.project(cur, c).lateral * 2.0 / kLateralScale + 1.0) / 2.0);

  // navigation: the ends of the current and the next road
  const int n_seg = static_cast<int>(route_.segments().size());
  const int k0 = route_.current_segment();
  const int ks[2] = {k0, std::min(k0 + 1, n_seg - 1)};
  const Eigen::Vector2d fwd(std::cos(pose.heading), std::sin(pose.heading));
  const Eigen::Vector2d left(-fwd.y(), fwd.x());
  for (int i = 0; i < 2; ++i) {
    const auto& s = route_.segment(ks[i]);
    Eigen::Vector2d d = s.end_point - c;
    if (d.norm() > kNaviPointDist) d *= kNaviPointDist / d.norm();
    float* nav = o + ObservationSpec::kEgoDim + 5 * i;
    nav[0] = clip01((d.dot(fwd) / kNaviPointDist + 1.0) / 2.0);
    nav[1] = clip01((d.dot(left) / kNaviPointDist + 1.0) / 2.0);
    nav[2] = s.bend_radius > 0.0 ? clip01(s.bend_radius / (kMaxCurveRadius + s.total_width)) : 0.0f;
    nav[3] = clip01((s.bend_direction + 1.0) / 2.0);
    nav[4] = clip01((s.bend_angle_deg / kMaxCurveAngle + 1.0) / 2.0);
  }

  // LiDAR against the nearby vehicles' boxes
  boxes_.clear();
  for (const auto& v : state_.vehicles) boxes_.push_back(v.box);
  lidar_.scan(pose, boxes_, &rng_, o + ObservationSpec::kEgoDim + ObservationSpec::kNavigationDim);
}

double DrivingEnv::reference_completion(const Eigen::Vector2d& p) const {
  const Scenario& sc = *scenario_;
  const double total = sc.reference_cum_s.back();
  if (total < 2.0) return 1.0;  // ScenarioEnv: a reference shorter than 2 m is complete
  return project_polyline(sc.reference_path, sc.reference_cum_s, p).s / total;
}

uint64_t hash_observation(const std::vector<float>& obs) {
  uint64_t h = 1469598103934665603ull;
  const auto* bytes = reinterpret_cast<const unsigned char*>(obs.data());
  for (size_t i = 0; i < obs.size() * sizeof(float); ++i) {
    h ^= bytes[i];
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace lidarad::cosim
