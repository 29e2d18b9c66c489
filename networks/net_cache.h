// Building a generated map into a SUMO .net.xml with netconvert, cached by content hash, and
// checking that a route's edges connect in a net.
#pragma once

#include <string>
#include <vector>

#include "networks/block_generator.h"

namespace lidarad::networks {

/// Outcome of build_net.
struct NetBuildResult {
  std::string net_path;    ///< <cache_dir>/<hash>.net.xml
  std::string hash;        ///< 16 hex digits naming the net (see build_net)
  bool cache_hit = false;  ///< true when the net already existed and netconvert did not run
  double seconds = 0.0;    ///< wall time of build_net, seconds (netconvert included on a miss)
};

/// The netconvert options build_net passes besides the input/output files, in order:
///   --offset.disable-normalization true  keep the generator's frame (net x/y = map x/y)
///   --no-turnarounds true                no U-turn connections (MetaDrive has none)
///   --junctions.corner-detail 5          smooth junction corners (5 points per corner)
///   --default.junctions.radius 10        MetaDrive's X/T corner radius (ring nodes set their own)
///   --default.lanewidth <map lane width> same as the explicit edge widths
///   --roundabouts.guess false            only the generator's explicit <roundabout>s
///   --tls.default-type static            fixed-time programs where traffic_lights is on
///   --xml-validation never               no schema lookups (offline machines)
std::vector<std::string> netconvert_options(const GeneratedMap& map);

/// The first line of `netconvert --version` (e.g. "Eclipse SUMO netconvert Version 1.15.0"),
/// read once per process. Throws lidarad::BackendError when netconvert cannot be run.
const std::string& netconvert_version();

/// Writes the map's plain XML, runs netconvert (LIDARAD_NETCONVERT_BINARY) and returns the
/// .net.xml in cache_dir (created if missing). The file is named by a 64-bit FNV-1a hash of the
/// plain XML, the netconvert options and netconvert_version(), so an identical map is a cache hit
/// (no netconvert run). A miss builds in a private temporary folder inside cache_dir and renames
/// the result into place, so concurrent processes never see a partial file; the plain XML is kept
/// next to the net as <hash>.nod.xml / <hash>.edg.xml. On a miss the map's route_edges are checked
/// with require_route_connects.
/// Throws lidarad::BackendError when netconvert fails (its own output in the message) or files
/// cannot be written, lidarad::InputError when the route does not connect.
NetBuildResult build_net(const GeneratedMap& map, const std::string& cache_dir);

/// True when every edge of `edges` is a non-internal edge of the net at net_path and the net has a
/// <connection from=a to=b> for every consecutive pair (a, b). Throws lidarad::InputError when the
/// net cannot be read.
bool route_connects(const std::string& net_path, const std::vector<std::string>& edges);

/// Like route_connects but throws lidarad::InputError "route does not connect: A -> B (net ...)" or
/// "route edge 'A' is not in net ..." for the first failure; an empty route is an error too.
void require_route_connects(const std::string& net_path, const std::vector<std::string>& edges);

}  // namespace lidarad::networks
