// Routes over an imported net's connection graph: user routes, the longest automatic route (networks/import_support.h).
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <tuple>
#include <sstream>
#include <unordered_map>
#include <utility>

#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "core/error.h"
#include "networks/import_support.h"

namespace lidarad::networks::detail {

bool routable(const Net& net, int e) {
  return net.edges[e].passenger && net.edge_curvature[e] <= net.max_route_curvature &&
         net.edges[e].length >= net.min_route_edge_length;
}

ShortestPaths dijkstra(const Net& net, int source, bool priority_first) {
  const double inf = std::numeric_limits<double>::infinity();
  ShortestPaths sp{std::vector<double>(net.edges.size(), inf), std::vector<int>(net.edges.size(), -1),
                   std::vector<int>(net.edges.size(), std::numeric_limits<int>::max())};
  // (turns that give way, length, edge), compared in that order; without priority_first the
  // count stays 0 and this is plain Dijkstra on length
  using Item = std::tuple<int, double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  sp.dist[source] = net.edges[source].length;
  sp.yields[source] = 0;
  queue.push({0, sp.dist[source], source});
  while (!queue.empty()) {
    const auto [y, d, e] = queue.top();
    queue.pop();
    if (y > sp.yields[e] || (y == sp.yields[e] && d > sp.dist[e])) continue;
    for (const NetLink& link : net.out[e]) {
      if (!routable(net, link.to) || link.curvature > net.max_route_curvature) continue;
      const int ny = y + (priority_first && link.yields ? 1 : 0);
      const double nd = d + link.via_length + net.edges[link.to].length;
      if (ny < sp.yields[link.to] || (ny == sp.yields[link.to] && nd < sp.dist[link.to])) {
        sp.yields[link.to] = ny;
        sp.dist[link.to] = nd;
        sp.prev[link.to] = e;
        queue.push({ny, nd, link.to});
      }
    }
  }
  return sp;
}

std::vector<int> path_to(const ShortestPaths& sp, int target) {
  std::vector<int> path;
  for (int e = target; e >= 0; e = sp.prev[e]) path.push_back(e);
  std::reverse(path.begin(), path.end());
  return path;
}

int edge_index_or_throw(const Net& net, const std::string& id, const std::string& net_file,
                        const char* which) {
  const auto it = net.index.find(id);
  if (it == net.index.end()) {
    throw InputError(std::string("ImportOptions.") + which + " '" + id +
                     "': not an edge of the imported net " + net_file);
  }
  if (!net.edges[it->second].passenger) {
    throw InputError(std::string("ImportOptions.") + which + " '" + id + "': edge of " + net_file +
                     " does not allow passenger cars");
  }
  return it->second;
}

Route user_route(const Net& net, const ImportOptions& o, const std::string& net_file) {
  const int from = edge_index_or_throw(net, o.from_edge, net_file, "from_edge");
  const int to = edge_index_or_throw(net, o.to_edge, net_file, "to_edge");
  const ShortestPaths sp = dijkstra(net, from);
  if (!std::isfinite(sp.dist[to])) {
    throw InputError("route from edge '" + o.from_edge + "' to edge '" + o.to_edge +
                     "' does not connect in " + net_file +
                     " (no path over the net's connections; turnarounds, edges shorter than "
                     "ImportOptions.min_route_edge_length_m and edges or junction turns tighter "
                     "than ImportOptions.min_turn_radius_m are not used)");
  }
  return {path_to(sp, to), sp.dist[to]};
}

bool has_reversal(const Net& net, const std::vector<int>& path) {
  std::set<std::pair<std::string, std::string>> seen;
  for (int e : path) seen.insert({net.edges[e].from, net.edges[e].to});
  for (int e : path) {
    if (seen.count({net.edges[e].to, net.edges[e].from})) return true;
  }
  return false;
}

Route longest_route(const Net& net, int max_sources, double max_length, double min_end_length,
                    double yield_penalty) {
  const auto end_ok = [&](int e) { return net.edges[e].length >= min_end_length; };
  std::vector<int> sources;
  for (int i = 0; i < static_cast<int>(net.edges.size()); ++i) {
    if (routable(net, i) && end_ok(i)) sources.push_back(i);
  }
  std::sort(sources.begin(), sources.end(),
            [&](int a, int b) { return net.edges[a].id < net.edges[b].id; });
  if (static_cast<int>(sources.size()) > max_sources) {
    std::vector<int> sampled;
    for (int k = 0; k < max_sources; ++k) {
      sampled.push_back(sources[static_cast<std::size_t>(k) * sources.size() / max_sources]);
    }
    sources = sampled;
  }
  Route best;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int s : sources) {
    const ShortestPaths sp = dijkstra(net, s, true);
    const auto score = [&](int e) { return sp.dist[e] - yield_penalty * sp.yields[e]; };
    std::vector<int> targets;
    for (int e = 0; e < static_cast<int>(net.edges.size()); ++e) {
      if (std::isfinite(sp.dist[e]) && score(e) > best_score + 1e-9 && sp.dist[e] <= max_length && end_ok(e)) {
        targets.push_back(e);
      }
    }
    std::sort(targets.begin(), targets.end(), [&](int a, int b) {
      if (score(a) != score(b)) return score(a) > score(b);
      return net.edges[a].id < net.edges[b].id;
    });
    for (int t : targets) {
      std::vector<int> path = path_to(sp, t);
      if (!has_reversal(net, path)) {
        best = {std::move(path), sp.dist[t]};
        best_score = score(t);
        break;
      }
    }
  }
  if (best.edges.empty() && !sources.empty()) {
    best = {{sources.front()}, net.edges[sources.front()].length};
  }
  return best;
}

std::vector<std::string> route_ids(const Net& net, const Route& route) {
  std::vector<std::string> ids;
  for (int e : route.edges) ids.push_back(net.edges[e].id);
  return ids;
}

std::string yaml_edge_list(const std::vector<std::string>& ids) {
  std::string s = "[";
  for (std::size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + yaml_quote(ids[i]);
  return s + "]";
}

void fill_net_counts(const Net& net, ImportResult& r) {
  r.num_edges = static_cast<int>(net.edges.size());
  r.num_junctions = net.num_junctions;
  r.num_roundabouts = net.num_roundabouts;
  r.num_traffic_lights = net.num_traffic_lights;
  r.num_connections = net.num_connections;
}

}  // namespace lidarad::networks::detail
