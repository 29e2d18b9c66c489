// Scenarios: the editable ScenarioSpec (a YAML file, docs/scenarios.md) and the immutable,
// compiled Scenario the env runs (net + road map + candidate routes + traffic + task settings).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/block_traffic.h"
#include "cosim/road_map.h"
#include "core/track_log.h"
#include "cosim/traffic_backend.h"

namespace lidarad::cosim {

/// How background traffic is maintained during an episode (MetaDrive's traffic_mode).
enum class TrafficMode {
  kAuto,     ///< kTrigger on the blocks placement, kRespawn on sumo_edges (the file's default)
  kTrigger,  ///< MetaDrive's default: a block's cars wait, frozen, until the ego enters the block's entry road; never replaced
  kRespawn,  ///< vehicles that leave are replaced on a random respawn lane (density kept steady)
  kBasic,    ///< spawned once at reset (like respawn), never replaced
  kHybrid,   ///< trigger-style creation, and vehicles that leave are replaced as in respawn
};

/// "auto", "trigger", "respawn", "basic" or "hybrid" (the scenario file's spelling).
const char* to_string(TrafficMode mode);

/// Where background traffic is placed.
enum class TrafficPlacement {
  kAuto,       ///< kBlocks on procedural maps, kSumoEdges on net files
  kBlocks,     ///< MetaDrive's traffic manager: per-block spawn lanes and respawn lanes (procedural maps only)
  kSumoEdges,  ///< lidarad before issue 11: every normal edge, 10 m slots, respawns at network entries
};

/// When an episode counts as a success.
enum class SuccessRule {
  kRouteEnd,         ///< MetaDrive: within ±5 m of the end of the final route edge, across its width
  kRouteCompletion,  ///< ScenarioEnv: route completion above a threshold
};

/// When the ego counts as out of road.
enum class OutOfRoadRule {
  kRoadSurface,      ///< MetaDrive: off every lane/junction surface, over the centre line or road edge
  kLateralFromPath,  ///< ScenarioEnv: farther than a lateral distance from the reference path
};

/// MetaDrive's reward coefficients (spec/metadrive-task.md §3).
struct RewardOptions {
  double driving = 1.0;        ///< per metre of progress along the reference lane
  double speed = 0.1;          ///< times speed / 80 km/h, per step
  double success = 10.0;       ///< terminal value on success (replaces the dense reward)
  double out_of_road = 5.0;    ///< terminal penalty (the reward becomes -out_of_road)
  double crash_vehicle = 5.0;  ///< terminal penalty (the reward becomes -crash_vehicle)
};

/// Map section: exactly one of net_file, blocks, num_blocks is set.
struct MapSpec {
  std::string net_file;     ///< absolute path of a SUMO .net.xml ("" when procedural)
  std::string blocks;       ///< procedural: block letters after the implicit first block
  int num_blocks = 0;       ///< procedural: number of random blocks
  int lanes = 3;            ///< procedural: lanes per direction; 0 = random {2, 3}
  double lane_width = 3.5;  ///< procedural: m; 0 = random U[3.0, 4.5]
  bool traffic_lights = false;  ///< procedural: traffic lights on X/T junctions
  std::string scenarionet;  ///< a ScenarioNet scenario (.pkl) or folder of them, imported on load
  bool procedural() const { return net_file.empty() && scenarionet.empty(); }
};

/// A scenario file as written (validated, paths resolved). Editable; compile() it to run it.
struct ScenarioSpec {
  std::string file;          ///< the YAML file it came from ("" if built in code)
  std::string name;          ///< scenario name
  std::string description;   ///< one line
  MapSpec map;
  std::vector<std::string> route_edges;  ///< fixed route (empty = choose per seed)
  std::string route_from;    ///< start edge (empty = any network entry)
  std::string route_to;      ///< end edge (empty = any exit reachable from the start)
  int spawn_lane = -1;       ///< SUMO lane index on the first route edge; -1 = random per seed
  double spawn_position = 5.0;  ///< m from the start of the first route edge
  double initial_speed = 0.0;   ///< m/s
  double density = 0.1;         ///< MetaDrive traffic density in [0, 1]
  TrafficMode traffic_mode = TrafficMode::kAuto;
  TrafficPlacement traffic_placement = TrafficPlacement::kAuto;
  bool need_inverse_traffic = false;  ///< blocks placement: opposite lanes of S, C, r, R get traffic too
  double desired_speed_kmh = 30.0;  ///< background vehicles' IDM target speed (MetaDrive: 30 km/h)
  std::string replay_file;      ///< tracks JSON for log replay ("" = none)
  bool reactive = false;        ///< replay: hand log vehicles to SUMO's IDM
  int horizon = 1000;           ///< env steps before truncation
  RewardOptions reward;
  SuccessRule success = SuccessRule::kRouteEnd;
  double success_route_completion = 0.95;
  OutOfRoadRule out_of_road = OutOfRoadRule::kRoadSurface;
  double max_lateral_dist = 4.0;  ///< m, for OutOfRoadRule::kLateralFromPath
  uint64_t train_seed_start = 0;  ///< training seeds [start, start + count)
  uint64_t train_seed_count = 1000;
  std::vector<uint64_t> eval_seeds = {10000, 10001, 10002, 10003, 10004};

  /// Checks every field's range; throws InputError naming the file and field.
  void validate() const;
};

/// Reads and validates a scenario YAML file. Unknown keys, wrong types and out-of-range values
/// are InputErrors "file:line: what was expected".
ScenarioSpec load_scenario_spec(const std::string& path);

/// A background vehicle class (MetaDrive's S/M/L/XL cars) and its sampling probability.
struct TrafficVehicleClass {
  VehicleTypeSpec type;
  double probability = 0.25;
};

/// One block's traffic lanes resolved on the net (road-map lane indices; every lane of each edge).
struct TrafficBlockLanes {
  char type = 'I';
  int index = 0;                  ///< block position, 0 = I
  int trigger_edge = -1;          ///< road-map edge whose entry by the ego wakes the block (-1: none)
  std::vector<int> spawn_lanes;   ///< trigger/hybrid candidates
  std::vector<int> respawn_lanes; ///< respawn/basic candidates, respawn entries
  std::vector<int> inverse_lanes; ///< need_inverse_traffic candidates
};

/// The compiled scenario for one net: immutable, shared by every env that runs it.
struct Scenario {
  ScenarioSpec spec;
  std::string net_file;                      ///< absolute path of the SUMO net
  std::shared_ptr<const RoadMap> map;        ///< the net's road map
  std::vector<std::vector<int>> routes;      ///< candidate ego routes (edge indices); reset picks one
  std::vector<std::vector<int>> traffic_routes;  ///< routes for background vehicles (entry -> exit)
  std::vector<TrafficVehicleClass> vehicle_classes;  ///< background vehicle mix
  /// Resolved traffic mode and placement (never kAuto) and, for kBlocks, the blocks' lanes
  /// (blocks[0] = I).
  TrafficMode traffic_mode = TrafficMode::kRespawn;
  TrafficPlacement traffic_placement = TrafficPlacement::kSumoEdges;
  std::vector<TrafficBlockLanes> traffic_blocks;
  VehicleTypeSpec ego_type;                  ///< the ego's SUMO type (size of the ODE car)
  std::shared_ptr<const TrackLog> log;       ///< logged tracks to replay (null = none)
  /// The logged ego (SDC) path for replay scenarios: the reference of route completion and of
  /// the lateral out-of-road test (m, world frame; cumulative arc length alongside).
  std::vector<Eigen::Vector2d> reference_path;
  std::vector<double> reference_cum_s;

  /// Compiles `spec` on `net_file` (a SUMO net; for procedural specs the generated one, with the
  /// generator's `blocks`). Throws InputError when a route edge is unknown, the route does not
  /// connect, a block edge is not in the net, traffic.placement is `blocks` without blocks, or
  /// traffic.mode is trigger or hybrid on the sumo_edges placement (it has no blocks to trigger).
  static std::shared_ptr<const Scenario> compile(const ScenarioSpec& spec, const std::string& net_file,
                                                 const std::vector<BlockTraffic>& blocks = {});
};

/// Gives the compiled scenario for an episode seed (procedural maps differ per seed).
using ScenarioProvider = std::function<std::shared_ptr<const Scenario>(uint64_t seed)>;

/// A provider for a spec with a fixed net: the same Scenario for every seed.
ScenarioProvider fixed_net_provider(const ScenarioSpec& spec);

}  // namespace lidarad::cosim
