// Background traffic: where the episode's cars are placed at reset, when they are woken, and how
// those that leave are replaced. Two placements (Scenario::traffic_placement):
//   kBlocks     MetaDrive's traffic manager (spec/metadrive-task.md §5) on procedural maps: per
//               block except the first, floor(floor(sum of lane lengths / 10 m) * density) cars at
//               random 10 m slots of the block's spawn lanes (trigger, hybrid), or
//               ceil(density * floor(L / 10 m)) cars per respawn lane (respawn, basic); respawns
//               on a random respawn lane at a random point of its first half.
//   kSumoEdges  lidarad's placement before issue 11: 10 m slots on every normal edge, respawns
//               at the network's entries (net files, and old results rerun).
// Positions along lanes are in m from the lane start; SUMO is reached only through TrafficBackend.
#pragma once

#include <random>
#include <string>
#include <memory>
#include <vector>

#include "cosim/geometry.h"
#include "cosim/scenario.h"
#include "cosim/traffic_backend.h"

namespace lidarad::cosim {

/// Options of TrafficSpawner that are not part of a scenario.
struct TrafficSpawnerOptions {
  double slot_spacing = 10.0;            ///< m, MetaDrive's VEHICLE_GAP between candidate slots
  double spawn_clearance_behind = 10.0;  ///< m, kSumoEdges: no slot this far behind the ego at reset
  double spawn_clearance_ahead = 45.0;   ///< m, kSumoEdges: ... nor this far ahead (MetaDrive's 50 m first block)
};

/// The cars of one block (kBlocks placement).
struct BlockCars {
  int block = 0;               ///< index into Scenario::traffic_blocks
  int trigger_edge = -1;       ///< road-map edge that wakes them (trigger/hybrid)
  int metadrive_count = 0;     ///< MetaDrive's formula for this block and density
  std::vector<VehicleHandle> handles;  ///< the cars placed at reset
  bool awake = false;          ///< trigger/hybrid: the ego has entered the trigger edge
};

/// Places and maintains the background traffic of one env. Deterministic given the rng state.
class TrafficSpawner {
 public:
  explicit TrafficSpawner(const TrafficSpawnerOptions& options = {});

  /// Indexes the traffic routes of a new scenario (call when the env's scenario changes).
  void set_scenario(std::shared_ptr<const Scenario> scenario);

  /// Inserts the initial traffic of an episode: SUMO is started and the vehicle classes' types
  /// are added. `ego` is the ego's spawn pose (world frame, centre), `ego_start_edge` the first
  /// edge of its route (kSumoEdges keeps the slots around the ego free).
  void reset(TrafficBackend& backend, std::mt19937_64& rng, const Pose2& ego, int ego_start_edge);

  /// Before a SUMO step: wakes the next block (in block order, as MetaDrive) when the ego is on
  /// its trigger edge. `ego_edge` is the road-map edge the ego is on (-1: none).
  void wake(TrafficBackend& backend, int ego_edge);

  /// After a SUMO step: replaces `arrived` vehicles that left (respawn and hybrid modes).
  void replace(TrafficBackend& backend, std::mt19937_64& rng, int arrived);

  /// Cars requested at the last reset.
  int initial_count() const { return initial_count_; }
  /// kBlocks: MetaDrive's count for the map and density (sum over the blocks, or over the
  /// respawn lanes in respawn/basic mode); -1 for kSumoEdges.
  int metadrive_count() const { return metadrive_count_; }
  /// kBlocks trigger/hybrid: the cars of every block but the first, in block order.
  const std::vector<BlockCars>& blocks() const { return blocks_; }
  /// Cars that are still frozen (trigger/hybrid, not yet woken).
  int frozen_count() const;

 private:
  struct Slot {
    int lane = -1;        // road-map lane
    double centre = 0.0;  // m along the lane
  };
  // a background vehicle class drawn with the scenario's probabilities
  const VehicleTypeSpec& draw_type(std::mt19937_64& rng) const;
  // the SUMO route of traffic route `route_index`, added on first use in an episode
  RouteHandle route(TrafficBackend& backend, int route_index);
  // inserts a car centred `centre` m along road-map lane `lane`; none when no traffic route leaves its edge
  VehicleHandle add_car(TrafficBackend& backend, std::mt19937_64& rng, int lane, double centre);
  std::vector<Slot> slots_of(const std::vector<int>& lanes) const;
  double lanes_length(const std::vector<int>& lanes) const;
  void reset_blocks(TrafficBackend& backend, std::mt19937_64& rng);
  void reset_sumo_edges(TrafficBackend& backend, std::mt19937_64& rng, const Pose2& ego);

  TrafficSpawnerOptions options_;
  std::shared_ptr<const Scenario> scenario_;
  std::vector<std::vector<int>> routes_from_edge_;  // edge -> traffic route indices
  std::vector<int> entry_routes_;                    // kSumoEdges: routes starting at network entries
  std::vector<int> respawn_lanes_;                   // kBlocks: respawn lanes of blocks[1:]
  std::vector<RouteHandle> routes_;                  // route index -> SUMO route (invalid = not in SUMO yet)
  std::vector<BlockCars> blocks_;
  size_t next_block_ = 0;
  int ego_start_edge_ = -1;
  int initial_count_ = 0;
  int metadrive_count_ = -1;
};

}  // namespace lidarad::cosim
