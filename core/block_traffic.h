// Which SUMO edges of a procedural map get background traffic, block by block: the part of
// MetaDrive's traffic manager (manager/traffic_manager.py) that depends on the map's blocks. The
// block generator (networks/) writes it; the traffic spawner (cosim/) reads it. Edge ids are SUMO
// edge ids of the generated net; every lane of a listed edge counts.
#pragma once

#include <string>
#include <vector>

namespace lidarad {

/// The traffic lanes of one placed block.
struct BlockTraffic {
  char type = 'I';  ///< block letter (I for the first block)
  int index = 0;    ///< position in the map, 0 = I
  /// The edge ending at the block's entry socket (MetaDrive's pre_block_socket.positive_road, a
  /// road of the previous block). Trigger mode wakes the block's cars when the ego enters it.
  /// Empty for the first block.
  std::string trigger_edge;
  /// Trigger/hybrid candidates (MetaDrive's get_intermediate_spawn_lanes): the block's forward
  /// edges plus its respawn edges; X and T blocks only their respawn edges; O its respawn edges
  /// plus its ring; r without the edge at its exit socket.
  std::vector<std::string> spawn_edges;
  /// MetaDrive's respawn roads: the inbound edges of the unused exit arms of X, T and O, the
  /// on-ramp of r, the 40 m road of I. Respawn/basic candidates and respawn entries.
  std::vector<std::string> respawn_edges;
  /// Opposite-direction edges of S, C, r and R blocks (need_inverse_traffic).
  std::vector<std::string> inverse_edges;
};

}  // namespace lidarad
