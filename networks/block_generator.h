// Procedural road networks from MetaDrive's block vocabulary (PG maps), as an immutable description
// that plain_xml.h turns into SUMO plain XML and net_cache.h into a cached .net.xml.
//
// Frame: the world frame of the generated map is the SUMO net frame (netconvert runs with
// --offset.disable-normalization), x/y in metres, headings in radians counter-clockwise from +x.
// The first block I starts at the origin heading east (+x). Right-hand traffic.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/block_traffic.h"

namespace lidarad::networks {

/// A point in the world frame, metres.
struct Vec2 {
  double x = 0.0;  ///< metres
  double y = 0.0;  ///< metres
};

/// A position and a heading (radians CCW from +x) in the world frame.
struct Pose {
  Vec2 position;             ///< metres
  double heading_rad = 0.0;  ///< radians CCW from +x
};

/// The block letters generate_map accepts after the implicit first block I:
/// S straight, C curve, X 4-way intersection, T T-intersection, O roundabout, r on-ramp,
/// R off-ramp, y merge (bottleneck: one lane less per direction), Y split (one lane more).
inline constexpr const char* kBlockLetters = "SCXTOrRyY";

/// MetaDrive's v2 random block distribution (blocks_prob_dist.py): C .3 S .1 r .1 R .1 X .15
/// T .15 O .1, y/Y 0.
std::map<char, double> metadrive_v2_block_probabilities();

/// Options of generate_map. Every field has a default; units in the field comments.
struct BlockGeneratorOptions {
  int lanes = 3;                   ///< lanes per direction, 2..3 (MetaDrive default 3)
  bool random_lanes = false;       ///< draw lanes per map from {2, 3} with the seed; overrides lanes
  double lane_width_m = 3.5;       ///< metres, in [2.5, 5.0] (MetaDrive default 3.5)
  bool random_lane_width = false;  ///< draw the lane width per map from U[3.0, 4.5] m (seeded)
  bool traffic_lights = false;     ///< traffic lights (static programs) on the X and T junctions
  double speed_limit_kmh = 80.0;   ///< speed limit of every edge, km/h, > 0
  /// Placement tries of one block (new parameters and a new parent socket each try) before the
  /// previous block is removed and drawn again (backtracking), as MetaDrive's BIG does.
  int max_retries = 5;
  /// Total placement tries of one map before generate_map gives up with an InputError, so that an
  /// impossible composition fails instead of searching forever.
  int max_total_attempts = 2000;
  /// Extra clearance between the footprints of different blocks, metres (>= 0).
  double footprint_margin_m = 2.0;
  /// Every road footprint must lie within this distance of the origin, metres; 0 = unlimited.
  double max_extent_m = 0.0;
  /// Probabilities of the block letters drawn for generate_map(num_blocks, ...); keys from
  /// kBlockLetters, values >= 0 with a positive sum (normalised). Default MetaDrive v2.
  std::map<char, double> block_probabilities = metadrive_v2_block_probabilities();
};

/// The parameters drawn for one block. Fields a block type does not use stay 0 (or -1).
struct BlockParameters {
  double length_m = 0.0;       ///< S: length (40–80); C: straight after the arc (40–80)
  double radius_m = 0.0;       ///< C: arc radius of the road centre line (25–60); O: inner radius of the ring (15–45)
  double angle_deg = 0.0;      ///< C: arc angle, degrees (45–135)
  int turn = 0;                ///< C: +1 left (CCW), -1 right
  int t_missing_arm = -1;      ///< T: the arm left out: 0 right, 1 straight, 2 left
  double exit_radius_m = 0.0;  ///< O: corner radius of the ring junctions (5–15, clamped to fit)
  double accel_length_m = 0.0;      ///< r: acceleration lane length; R: deceleration lane (20–40)
  double extension_length_m = 0.0;  ///< r: main road after the lane drop; R: before the added lane (20–40)
  double bottleneck_length_m = 0.0; ///< y/Y: length of the part with the changed lane count (20–40)
  int bottleneck_lanes = 0;         ///< y/Y: lanes per direction in that part (lanes - 1 / lanes + 1)
};

/// One exit socket of a block: where a following block may attach.
struct BlockExit {
  Pose pose;                       ///< end of the exit road, heading out of the block
  std::string node;                ///< SUMO node id at the socket
  std::string edge;                ///< forward SUMO edge ending at the socket
  std::vector<std::string> path;   ///< forward edges from the block's entry to this socket, in order
  std::string inbound_edge;        ///< edge entering the block at this socket ("" for a one-way exit)
};

/// One placed block.
struct Block {
  char type = 'I';                 ///< block letter (I for the first block)
  int index = 0;                   ///< position in the map, 0 = I
  int parent_exit = -1;            ///< index into the previous block's exits it attaches to (-1 for I)
  Pose entry;                      ///< entry socket pose (the previous block's exit)
  BlockParameters params;          ///< drawn parameters
  std::vector<BlockExit> exits;    ///< exit sockets (S/C/r/R/y/Y: 1, X/O: 3, T: 2)
  BlockTraffic traffic;            ///< MetaDrive's traffic lanes of the block (core/block_traffic.h)
};

/// A SUMO node.
struct Node {
  std::string id;
  Vec2 position;                   ///< metres
  bool traffic_light = false;      ///< type traffic_light instead of priority
  double radius_m = -1.0;          ///< junction corner radius, metres; < 0 = netconvert's default
};

/// A road between two nodes: a forward edge `id` and, when backward_lanes > 0, the opposite edge
/// "-id" with the reversed shape, so that the shape is the centre line of a two-way road.
struct Road {
  std::string id;                  ///< forward SUMO edge id
  std::string from;                ///< node id at shape.front()
  std::string to;                  ///< node id at shape.back()
  std::vector<Vec2> shape;         ///< centre line, metres, from -> to (at least 2 points)
  int forward_lanes = 0;           ///< lanes of the forward edge, >= 1
  int backward_lanes = 0;          ///< lanes of the opposite edge, 0 = one-way road
  int priority = 1;                ///< SUMO edge priority (higher = right of way at priority nodes)
  bool spread_center = false;      ///< lanes centred on the shape (one-way ring and ramps)
  int block = 0;                   ///< index of the block that owns the road
};

/// An explicit lane-to-lane connection (SUMO .con.xml), lanes counted from the right (0).
struct LaneConnection {
  std::string from;   ///< incoming edge id
  std::string to;     ///< outgoing edge id
  int from_lane = 0;  ///< lane index on `from`
  int to_lane = 0;    ///< lane index on `to`
};

/// An edge pair that must not be connected (a .con.xml <delete>), e.g. a left turn into a ramp.
struct ForbiddenTurn {
  std::string from;  ///< incoming edge id
  std::string to;    ///< outgoing edge id
};

/// The generated map: blocks with their drawn parameters, the SUMO geometry and a route.
struct GeneratedMap {
  std::string block_string;        ///< letters of the placed blocks, 'I' first (e.g. "ISCXO")
  std::uint64_t seed = 0;          ///< seed it was generated from
  int lanes = 3;                   ///< lanes per direction
  double lane_width_m = 3.5;       ///< metres
  double speed_limit_mps = 0.0;    ///< m/s
  bool traffic_lights = false;     ///< X/T junctions are traffic lights
  std::vector<Block> blocks;       ///< blocks[0] is I
  std::vector<Node> nodes;
  std::vector<Road> roads;
  std::vector<std::vector<std::string>> roundabouts;  ///< ring edge ids of each roundabout, in driving order
  /// Explicit connections: ramps (the added lane is the rightmost one), and MetaDrive's lane
  /// connections in X, T and O blocks (every lane of an entry may go every way, lane k into lane
  /// k). An incoming edge listed here gets exactly these connections; the others are left to
  /// netconvert.
  std::vector<LaneConnection> connections;
  std::vector<ForbiddenTurn> forbidden_turns;  ///< connections removed after netconvert's guess
  std::string spawn_edge;          ///< the first block's 10 m spawn road (route_edges.front())
  std::vector<std::string> route_edges;  ///< spawn edge ... a seeded random exit of the last block
  double route_length_m = 0.0;     ///< centre-line length of route_edges (before netconvert trims junctions)
};

/// Generates the map "I" + blocks (letters from kBlockLetters, e.g. "SCXO"), drawing parameters,
/// parent sockets, lane count/width (when random) and the route's exit from `seed`.
/// Throws lidarad::InputError for an unknown letter (naming it and the allowed set), for invalid
/// options, and when the composition cannot be placed without overlaps.
GeneratedMap generate_map(const std::string& blocks, std::uint64_t seed,
                          const BlockGeneratorOptions& options = {});

/// Generates "I" + num_blocks (>= 0) blocks drawn from options.block_probabilities.
GeneratedMap generate_map(int num_blocks, std::uint64_t seed,
                          const BlockGeneratorOptions& options = {});

/// The traffic lanes of every block of `map`, blocks[0] (I) first.
std::vector<BlockTraffic> block_traffic(const GeneratedMap& map);

/// The road (forward edge id or "-" + id) of `map` an edge id belongs to; nullptr if none.
const Road* find_road(const GeneratedMap& map, const std::string& edge_id);

}  // namespace lidarad::networks
