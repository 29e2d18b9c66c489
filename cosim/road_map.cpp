#include "cosim/road_map.h"

#include <tinyxml2.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <queue>
#include <sstream>

#include "core/error.h"

namespace lidarad::cosim {
namespace {

long long pair_key(int a, int b) { return (static_cast<long long>(a) << 32) | static_cast<unsigned>(b); }

// "x,y x,y ..." (SUMO shape attribute) -> points; throws InputError at file:line when malformed
std::vector<Eigen::Vector2d> parse_shape(const char* text, const std::string& file, int line) {
  std::vector<Eigen::Vector2d> pts;
  if (!text) return pts;
  std::istringstream ss(text);
  std::string tok;
  while (ss >> tok) {
    const auto c1 = tok.find(',');
    if (c1 == std::string::npos) throw InputError(at_location(file, line, "malformed shape point '" + tok + "' (expected x,y)"));
    try {
      const double x = std::stod(tok.substr(0, c1));
      const auto rest = tok.substr(c1 + 1);
      const double y = std::stod(rest.substr(0, rest.find(',')));
      if (!std::isfinite(x) || !std::isfinite(y)) throw std::invalid_argument("non-finite");
      pts.emplace_back(x, y);
    } catch (const std::exception&) {
      throw InputError(at_location(file, line, "malformed shape point '" + tok + "' (expected x,y)"));
    }
  }
  return pts;
}

const char* required(const tinyxml2::XMLElement* e, const char* attr, const std::string& file) {
  const char* v = e->Attribute(attr);
  if (!v)
    throw InputError(at_location(file, e->GetLineNum(), std::string("<") + e->Name() + "> has no '" + attr + "' attribute"));
  return v;
}

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  const size_t n = poly.size();
  for (size_t i = 0, j = n - 1; i < n; j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if (((a.y() > p.y()) != (b.y() > p.y())) &&
        (p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()))
      inside = !inside;
  }
  return inside;
}

}  // namespace

std::shared_ptr<const RoadMap> RoadMap::load(const std::string& net_file) {
  if (!std::filesystem::exists(net_file)) throw InputError(net_file + ": SUMO net file not found");
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(net_file.c_str()) != tinyxml2::XML_SUCCESS)
    throw InputError(at_location(net_file, doc.ErrorLineNum(), std::string("malformed XML: ") + doc.ErrorStr()));
  const auto* net = doc.FirstChildElement("net");
  if (!net) throw InputError(net_file + ": not a SUMO net (no <net> root element)");

  std::shared_ptr<RoadMap> map(new RoadMap());
  map->net_file_ = net_file;
  for (const auto* e = net->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    Edge edge;
    edge.id = required(e, "id", net_file);
    const char* fn = e->Attribute("function");
    edge.internal = fn && std::string(fn) == "internal";
    if (fn && !edge.internal && std::string(fn) != "normal") continue;  // walkingarea, crossing
    if (!edge.internal) {
      edge.from_node = required(e, "from", net_file);
      edge.to_node = required(e, "to", net_file);
    }
    const int edge_index = static_cast<int>(map->edges_.size());
    for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      Lane lane;
      lane.id = required(l, "id", net_file);
      lane.edge = edge_index;
      lane.index = l->IntAttribute("index", 0);
      lane.speed_limit = l->DoubleAttribute("speed", 13.89);
      lane.width = l->DoubleAttribute("width", 3.2);
      lane.internal = edge.internal;
      const char* allow = l->Attribute("allow");
      const char* disallow = l->Attribute("disallow");
      // lanes that passenger cars may not use (sidewalks, bike lanes) are not road surface
      if (allow && std::string(allow).find("passenger") == std::string::npos) continue;
      if (disallow && std::string(disallow).find("passenger") != std::string::npos) continue;
      lane.shape = parse_shape(required(l, "shape", net_file), net_file, l->GetLineNum());
      if (lane.shape.size() < 2) throw InputError(at_location(net_file, l->GetLineNum(), "lane " + lane.id + " has fewer than 2 shape points"));
      lane.cum_s.assign(1, 0.0);
      for (size_t i = 1; i < lane.shape.size(); ++i)
        lane.cum_s.push_back(lane.cum_s.back() + (lane.shape[i] - lane.shape[i - 1]).norm());
      lane.length = lane.cum_s.back();
      if (lane.length <= 1e-9) continue;  // degenerate internal lanes
      map->lane_by_id_[lane.id] = static_cast<int>(map->lanes_.size());
      edge.lanes.push_back(static_cast<int>(map->lanes_.size()));
      map->lanes_.push_back(std::move(lane));
    }
    std::sort(edge.lanes.begin(), edge.lanes.end(),
              [&](int a, int b) { return map->lanes_[a].index < map->lanes_[b].index; });
    if (edge.lanes.empty()) continue;
    map->edge_by_id_[edge.id] = edge_index;
    map->edges_.push_back(std::move(edge));
  }
  if (map->edges_.empty()) throw InputError(net_file + ": the net has no drivable edges");
  for (const auto* j = net->FirstChildElement("junction"); j; j = j->NextSiblingElement("junction")) {
    Junction junction;
    junction.id = required(j, "id", net_file);
    const char* type = j->Attribute("type");
    if (type && std::string(type) == "internal") continue;
    junction.shape = parse_shape(j->Attribute("shape"), net_file, j->GetLineNum());
    if (junction.shape.size() >= 3) map->junctions_.push_back(std::move(junction));
  }
  // lane successors from connections
  std::vector<std::pair<int, int>> normal_via;  // (from normal edge, via internal lane) to chase chains
  for (const auto* c = net->FirstChildElement("connection"); c; c = c->NextSiblingElement("connection")) {
    const std::string from = required(c, "from", net_file);
    const std::string to = required(c, "to", net_file);
    const std::string from_lane = from + "_" + required(c, "fromLane", net_file);
    const std::string to_lane = to + "_" + required(c, "toLane", net_file);
    const char* via = c->Attribute("via");
    const int fl = map->find_lane(from_lane);
    const int tl = map->find_lane(to_lane);
    if (fl < 0 || tl < 0) continue;  // a connection of a non-road lane
    // a zero-length internal lane was dropped at load: connect straight to the target lane
    int target = via ? map->find_lane(via) : tl;
    if (target < 0) target = tl;
    const bool via_kept = via && target != tl;
    auto& succ = map->lanes_[fl].successors;
    if (std::find(succ.begin(), succ.end(), target) == succ.end()) succ.push_back(target);
    const int fe = map->lanes_[fl].edge;
    const int te = map->lanes_[tl].edge;
    if (!map->edges_[fe].internal && !map->edges_[te].internal) {
      auto& es = map->edges_[fe].successors;
      if (std::find(es.begin(), es.end(), te) == es.end()) es.push_back(te);
      if (via_kept) normal_via.emplace_back(fe, target);
    }
  }
  for (size_t i = 0; i < map->lanes_.size(); ++i)
    for (int s : map->lanes_[i].successors) map->lanes_[s].predecessors.push_back(static_cast<int>(i));
  // internal lane chains: from a via lane follow internal successors until a normal lane
  for (const auto& [fe, via_lane] : normal_via) {
    std::vector<int> chain;
    int cur = via_lane;
    int guard = 0;
    while (cur >= 0 && map->lanes_[cur].internal && guard++ < 16) {
      chain.push_back(cur);
      int next = -1;
      for (int s : map->lanes_[cur].successors) next = s;
      cur = next;
    }
    if (cur < 0 || map->lanes_[cur].internal) continue;
    const long long key = pair_key(fe, map->lanes_[cur].edge);
    auto& lanes = map->connection_lanes_[key];
    for (int l : chain)
      if (std::find(lanes.begin(), lanes.end(), l) == lanes.end()) lanes.push_back(l);
    auto& chains = map->connection_chains_[key];
    if (std::find(chains.begin(), chains.end(), chain) == chains.end()) chains.push_back(chain);
  }
  // opposite directions
  map->opposite_.assign(map->edges_.size(), {});
  for (size_t a = 0; a < map->edges_.size(); ++a)
    for (size_t b = 0; b < map->edges_.size(); ++b)
      if (a != b && !map->edges_[a].internal && !map->edges_[b].internal &&
          map->edges_[a].from_node == map->edges_[b].to_node && map->edges_[a].to_node == map->edges_[b].from_node)
        map->opposite_[a].push_back(static_cast<int>(b));
  try {
    map->build_index();
  } catch (const InputError& e) {
    throw InputError(net_file + ": " + e.what());
  }
  return map;
}

int RoadMap::find_edge(const std::string& id) const {
  auto it = edge_by_id_.find(id);
  return it == edge_by_id_.end() ? -1 : it->second;
}

int RoadMap::find_lane(const std::string& id) const {
  auto it = lane_by_id_.find(id);
  return it == lane_by_id_.end() ? -1 : it->second;
}

LaneCoord project_polyline(const std::vector<Eigen::Vector2d>& shape, const std::vector<double>& cum_s,
                           const Eigen::Vector2d& p) {
  const size_t n = shape.size() - 1;
  double best_d2 = std::numeric_limits<double>::infinity();
  LaneCoord best;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = shape[i];
    const Eigen::Vector2d d = shape[i + 1] - a;
    const double len2 = d.squaredNorm();
    if (len2 < 1e-18) continue;
    double t = (p - a).dot(d) / len2;
    // extrapolate before the first and after the last segment
    const double lo = (i == 0) ? -std::numeric_limits<double>::infinity() : 0.0;
    const double hi = (i + 1 == n) ? std::numeric_limits<double>::infinity() : 1.0;
    t = std::clamp(t, lo, hi);
    const Eigen::Vector2d q = a + t * d;
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      const double len = std::sqrt(len2);
      const Eigen::Vector2d u = d / len;
      best.s = cum_s[i] + t * len;
      const Eigen::Vector2d r = p - a;
      best.lateral = -(u.x() * r.y() - u.y() * r.x());  // right of the direction is positive
      best.heading = std::atan2(u.y(), u.x());
    }
  }
  return best;
}

double polyline_turn_angle(const std::vector<Eigen::Vector2d>& shape) {
  double turn = 0.0;
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();  // last non-degenerate segment
  bool have_prev = false;
  for (size_t i = 1; i < shape.size(); ++i) {
    const Eigen::Vector2d d = shape[i] - shape[i - 1];
    if (d.norm() < 1e-9) continue;
    if (have_prev) {
      double a = std::atan2(d.y(), d.x()) - std::atan2(prev.y(), prev.x());
      while (a > M_PI) a -= 2.0 * M_PI;
      while (a <= -M_PI) a += 2.0 * M_PI;
      turn += a;
    }
    prev = d;
    have_prev = true;
  }
  return turn;
}

double lane_turn_angle(const Lane& l) { return polyline_turn_angle(l.shape); }

LaneCoord RoadMap::project(int lane_index, const Eigen::Vector2d& p) const {
  const Lane& lane = lanes_[static_cast<size_t>(lane_index)];
  return project_polyline(lane.shape, lane.cum_s, p);
}

Eigen::Vector2d RoadMap::point_at(int lane_index, double s, double lateral) const {
  const Lane& lane = lanes_[static_cast<size_t>(lane_index)];
  const size_t n = lane.shape.size() - 1;
  size_t i = 0;
  while (i + 1 < n && lane.cum_s[i + 1] < s) ++i;
  const Eigen::Vector2d a = lane.shape[i];
  const Eigen::Vector2d d = lane.shape[i + 1] - a;
  const double len = std::max(1e-12, d.norm());
  const Eigen::Vector2d u = d / len;
  const Eigen::Vector2d right(u.y(), -u.x());
  return a + (s - lane.cum_s[i]) * u + lateral * right;
}

double RoadMap::heading_at(int lane_index, double s) const {
  const Lane& lane = lanes_[static_cast<size_t>(lane_index)];
  const size_t n = lane.shape.size() - 1;
  size_t i = 0;
  while (i + 1 < n && lane.cum_s[i + 1] < s) ++i;
  const Eigen::Vector2d d = lane.shape[i + 1] - lane.shape[i];
  return std::atan2(d.y(), d.x());
}

void RoadMap::build_index() {
  Eigen::Vector2d lo(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& l : lanes_)
    for (const auto& p : l.shape) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  for (const auto& j : junctions_)
    for (const auto& p : j.shape) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  // a net of real roads spans kilometres: a larger extent is a broken file (and would make the
  // grid unbounded); cells grow past 10 m so that the grid keeps at most kMaxCells cells
  constexpr double kMaxExtent = 1.0e6;  // m
  constexpr double kMaxCells = 4.0e6;
  const Eigen::Vector2d size = hi - lo;
  if (!(size.x() >= 0.0 && size.y() >= 0.0 && size.x() <= kMaxExtent && size.y() <= kMaxExtent)) {
    throw InputError("the net's shapes span " + std::to_string(size.x()) + " x " + std::to_string(size.y()) +
                     " m, more than " + std::to_string(static_cast<int>(kMaxExtent / 1000.0)) +
                     " km (coordinates out of range)");
  }
  cell_ = std::max(10.0, std::sqrt((size.x() + 60.0) * (size.y() + 60.0) / kMaxCells));
  origin_ = lo - Eigen::Vector2d(20.0, 20.0);
  nx_ = static_cast<int>(std::ceil((hi.x() - origin_.x() + 20.0) / cell_)) + 1;
  ny_ = static_cast<int>(std::ceil((hi.y() - origin_.y() + 20.0) / cell_)) + 1;
  cells_.assign(static_cast<size_t>(nx_) * ny_, {});
  junction_cells_.assign(static_cast<size_t>(nx_) * ny_, {});
  auto cover = [&](Eigen::Vector2d a, Eigen::Vector2d b, double margin, auto&& fn) {
    const Eigen::Vector2d mn = a.cwiseMin(b) - Eigen::Vector2d(margin, margin) - origin_;
    const Eigen::Vector2d mx = a.cwiseMax(b) + Eigen::Vector2d(margin, margin) - origin_;
    const int x0 = std::max(0, static_cast<int>(mn.x() / cell_)), x1 = std::min(nx_ - 1, static_cast<int>(mx.x() / cell_));
    const int y0 = std::max(0, static_cast<int>(mn.y() / cell_)), y1 = std::min(ny_ - 1, static_cast<int>(mx.y() / cell_));
    for (int x = x0; x <= x1; ++x)
      for (int y = y0; y <= y1; ++y) fn(static_cast<size_t>(x) * ny_ + y);
  };
  for (size_t li = 0; li < lanes_.size(); ++li) {
    const auto& l = lanes_[li];
    for (size_t i = 0; i + 1 < l.shape.size(); ++i)
      cover(l.shape[i], l.shape[i + 1], 0.5 * l.width + 0.1,
            [&](size_t c) { cells_[c].push_back({static_cast<int>(li), static_cast<int>(i)}); });
  }
  for (size_t ji = 0; ji < junctions_.size(); ++ji) {
    const auto& s = junctions_[ji].shape;
    Eigen::Vector2d mn = s[0], mx = s[0];
    for (const auto& p : s) {
      mn = mn.cwiseMin(p);
      mx = mx.cwiseMax(p);
    }
    cover(mn, mx, 0.1, [&](size_t c) { junction_cells_[c].push_back(static_cast<int>(ji)); });
  }
}

int RoadMap::cell_of(const Eigen::Vector2d& p) const {
  const Eigen::Vector2d q = (p - origin_) / cell_;
  if (!(q.x() >= 0.0 && q.y() >= 0.0 && q.x() < nx_ && q.y() < ny_)) return -1;  // outside, or not finite
  return static_cast<int>(q.x()) * ny_ + static_cast<int>(q.y());
}

void RoadMap::lanes_at(const Eigen::Vector2d& p, std::vector<int>* out) const {
  out->clear();
  const int c = cell_of(p);
  if (c < 0) return;
  for (const auto& ref : cells_[static_cast<size_t>(c)]) {
    const Lane& l = lanes_[static_cast<size_t>(ref.lane)];
    const Eigen::Vector2d a = l.shape[static_cast<size_t>(ref.segment)];
    const Eigen::Vector2d d = l.shape[static_cast<size_t>(ref.segment) + 1] - a;
    const double len2 = d.squaredNorm();
    if (len2 < 1e-18) continue;
    const double t_raw = (p - a).dot(d) / len2;
    const bool first = ref.segment == 0;
    const bool last = static_cast<size_t>(ref.segment) + 2 == l.shape.size();
    // a lane's surface stops at an end where no lane joins it; where one does, the end is
    // rounded (radius width/2), which fills the wedge that a heading change between the two
    // leaves on the outer side of the bend (SUMO draws lanes with such joints)
    if ((first && t_raw < 0.0 && l.predecessors.empty()) || (last && t_raw > 1.0 && l.successors.empty())) continue;
    const double t = std::clamp(t_raw, 0.0, 1.0);
    const double dist = (p - (a + t * d)).norm();
    if (dist <= 0.5 * l.width + kLaneSurfaceTolerance) {
      if (std::find(out->begin(), out->end(), ref.lane) == out->end()) out->push_back(ref.lane);
    }
  }
}

bool RoadMap::in_junction(const Eigen::Vector2d& p) const {
  const int c = cell_of(p);
  if (c < 0) return false;
  for (int j : junction_cells_[static_cast<size_t>(c)])
    if (point_in_polygon(junctions_[static_cast<size_t>(j)].shape, p)) return true;
  return false;
}

bool RoadMap::is_drivable(const Eigen::Vector2d& p) const {
  thread_local std::vector<int> tmp;
  lanes_at(p, &tmp);
  return !tmp.empty() || in_junction(p);
}

std::vector<int> RoadMap::connection_lanes(int from, int to) const {
  auto it = connection_lanes_.find(pair_key(from, to));
  return it == connection_lanes_.end() ? std::vector<int>{} : it->second;
}

std::vector<std::vector<int>> RoadMap::connection_chains(int from, int to) const {
  auto it = connection_chains_.find(pair_key(from, to));
  return it == connection_chains_.end() ? std::vector<std::vector<int>>{} : it->second;
}

double RoadMap::edge_length(int e) const { return lanes_[static_cast<size_t>(edges_[static_cast<size_t>(e)].lanes.front())].length; }

std::vector<int> RoadMap::shortest_route(int from, int to) const {
  const size_t n = edges_.size();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q;
  dist[static_cast<size_t>(from)] = 0.0;
  q.push({0.0, from});
  while (!q.empty()) {
    auto [d, e] = q.top();
    q.pop();
    if (d > dist[static_cast<size_t>(e)]) continue;
    if (e == to) break;
    for (int s : edges_[static_cast<size_t>(e)].successors) {
      const double nd = d + edge_length(s);
      if (nd < dist[static_cast<size_t>(s)]) {
        dist[static_cast<size_t>(s)] = nd;
        prev[static_cast<size_t>(s)] = e;
        q.push({nd, s});
      }
    }
  }
  if (!std::isfinite(dist[static_cast<size_t>(to)])) return {};
  std::vector<int> route;
  for (int e = to; e >= 0; e = prev[static_cast<size_t>(e)]) {
    route.push_back(e);
    if (e == from) break;
  }
  std::reverse(route.begin(), route.end());
  return route;
}

std::vector<int> RoadMap::sink_edges() const {
  std::vector<int> out;
  for (size_t i = 0; i < edges_.size(); ++i)
    if (!edges_[i].internal && edges_[i].successors.empty()) out.push_back(static_cast<int>(i));
  return out;
}

std::vector<int> RoadMap::source_edges() const {
  std::vector<bool> has_pred(edges_.size(), false);
  for (const auto& e : edges_)
    for (int s : e.successors) has_pred[static_cast<size_t>(s)] = true;
  std::vector<int> out;
  for (size_t i = 0; i < edges_.size(); ++i)
    if (!edges_[i].internal && !has_pred[i]) out.push_back(static_cast<int>(i));
  return out;
}

}  // namespace lidarad::cosim
