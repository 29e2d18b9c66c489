// The MetaDrive-equivalent driving task on the SUMO co-simulation (spec/metadrive-task.md):
// one step = 0.1 s = one SUMO step + 5 ODE substeps of 0.02 s.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/action.h"
#include "core/observation_spec.h"
#include "cosim/ego_vehicle.h"
#include "cosim/episode_metrics.h"
#include "cosim/lidar.h"
#include "cosim/log_replay.h"
#include "cosim/route_tracker.h"
#include "cosim/scenario.h"
#include "cosim/traffic_backend.h"
#include "cosim/traffic_spawner.h"

namespace lidarad::cosim {

/// Environment settings that are not part of a scenario. Defaults are the task's.
struct EnvOptions {
  BackendKind backend = BackendKind::kLibsumo;  ///< SUMO coupling
  bool gui = false;              ///< TraCI: run sumo-gui
  int attach_port = 0;           ///< TraCI: attach to a server listening on this port (> 0)
  int server_port = 0;           ///< TraCI: port for the server we start (0 = a free one)
  std::string sumo_binary;       ///< TraCI: server binary ("" = sumo / sumo-gui on PATH)
  LidarOptions lidar;            ///< 240 beams, 50 m, no noise (MetaDrive defaults)
  int physics_substeps = 5;      ///< ODE substeps of EgoVehicleParams::substep_dt per env step
  double context_radius = 80.0;  ///< m, vehicles reported around the ego (>= LiDAR range + 10)
  bool sample_ego_parameters = true;  ///< draw engine/brake forces per episode (MetaDrive)
  TrafficSpawnerOptions traffic;  ///< slot spacing 10 m; ego clearance of the sumo_edges placement
};

/// Everything the task reports about a step besides observation, reward and flags.
struct StepInfo {
  TerminationReason reason = TerminationReason::kNone;
  bool success = false;
  bool out_of_road = false;
  bool crash_vehicle = false;
  double route_completion = 0.0;  ///< MetaDrive's travelled / total route length
  double dense_reward = 0.0;      ///< driving + speed part (before a terminal replaces it)
  double speed_kmh = 0.0;         ///< ego speed
  int step = 0;                   ///< env steps since reset
  int current_lane = -1;          ///< road-map lane index the ego is on (-1: none)
};

/// What step() returns.
struct StepResult {
  std::vector<float> obs;   ///< [259], see ObservationSpec::metadrive()
  double reward = 0.0;      ///< MetaDrive reward (terminal values replace the dense part)
  bool terminated = false;  ///< success, out of road or crash (or a physics error)
  bool truncated = false;   ///< the horizon was reached
  StepInfo info;
};

/// The ego's and the traffic's state after the last step, for rule-based drivers and tests.
struct EnvState {
  Pose2 ego_pose;              ///< centre, world frame
  double ego_speed = 0.0;      ///< m/s, forward
  OrientedBox ego_box;         ///< footprint
  std::vector<TrafficVehicle> vehicles;  ///< within context_radius, ego excluded
  Action last_action;          ///< executed (clipped) action of the last step
};

/// Wall-clock seconds spent in each part of step() since the env was made (for benchmarks).
struct StepProfile {
  double physics = 0.0;  ///< ODE ego substeps
  double traffic = 0.0;  ///< moving the ego in SUMO, the SUMO step, respawns
  double sensors = 0.0;  ///< localisation, observation (LiDAR included)
  double task = 0.0;     ///< reward and termination
  long long steps = 0;   ///< env steps profiled
};

/// The driving environment. Owns one SUMO simulation, the ODE ego and its sensors.
class DrivingEnv {
 public:
  DrivingEnv(ScenarioProvider scenarios, const EnvOptions& options);
  ~DrivingEnv();
  DrivingEnv(const DrivingEnv&) = delete;
  DrivingEnv& operator=(const DrivingEnv&) = delete;

  /// Layout of the observation vector.
  const ObservationSpec& observation_spec() const { return spec_; }

  /// Starts an episode on scenario seed `seed`: SUMO reloaded with --seed seed, route, ego
  /// spawn, ego parameters and traffic drawn from it. Same seed -> same episode.
  std::vector<float> reset(uint64_t seed);

  /// Applies `action` for 0.1 s. Throws std::invalid_argument for a non-finite action (nothing
  /// is stepped) and std::logic_error when called after the episode ended.
  StepResult step(const Action& action);

  /// The scenario of the current episode.
  const Scenario& scenario() const { return *scenario_; }
  const RouteTracker& route() const { return route_; }
  const EnvState& state() const { return state_; }
  /// The scenario seed of the current episode (the argument of the latest reset()).
  uint64_t seed() const { return seed_; }
  const EgoVehicle& ego() const { return *ego_; }
  TrafficBackend& traffic() { return *backend_; }
  const TrafficBackend& traffic() const { return *backend_; }
  /// The background traffic's placement and trigger state of the current episode.
  const TrafficSpawner& spawner() const { return spawner_; }
  const EnvOptions& options() const { return options_; }
  /// Replay scenarios: the log frame shown at the last step.
  int replay_frame() const { return replay_.frame(); }
  /// Episodes cut short because the ego's physics state became non-finite (counted, logged).
  int physics_errors() const { return physics_errors_; }
  /// Time spent per part of step(), summed over all steps so far.
  const StepProfile& profile() const { return profile_; }

  /// Benchmarks: takes the ego out of SUMO (first call) and advances only SUMO and the traffic
  /// upkeep (respawns) by one step: SUMO's own cost on the same net and traffic.
  void step_traffic_only();

  /// Moves the ego to `pose` with `speed` (m/s) at rest on its wheels, for constructed test
  /// situations; the next step starts from there.
  void teleport_ego(const Pose2& pose, double speed);

 private:
  void observe(std::vector<float>* obs);
  void evaluate_termination(StepInfo* info);
  // the road-map edge the ego was localised on at the last step (-1: none)
  int ego_edge() const;
  double reference_completion(const Eigen::Vector2d& p) const;

  ScenarioProvider provider_;
  EnvOptions options_;
  ObservationSpec spec_;
  std::shared_ptr<const Scenario> scenario_;
  std::unique_ptr<TrafficBackend> backend_;
  std::unique_ptr<EgoVehicle> ego_;
  Lidar lidar_;
  RouteTracker route_;
  EnvState state_;
  std::mt19937_64 rng_;
  uint64_t seed_ = 0;
  int steps_ = 0;
  bool done_ = true;
  double last_heading_ = 0.0;
  double yaw_change_ = 0.0;   // rad, |heading change| over the last step
  double driven_ = 0.0;       // m the ego's centre moved since reset (teleports included)
  int physics_errors_ = 0;
  StepProfile profile_;
  TrafficSpawner spawner_;
  LogReplay replay_;
  std::vector<OrientedBox> boxes_;                   // scratch: nearby vehicle boxes
  std::vector<int> scratch_lanes_;
};

/// FNV-1a hash of an observation's bytes (determinism checks).
uint64_t hash_observation(const std::vector<float>& obs);

}  // namespace lidarad::cosim
