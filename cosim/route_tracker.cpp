#include "cosim/route_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "cosim/geometry.h"

namespace lidarad::cosim {
namespace {

// One piece of the route before merging: a normal edge (one chain per lane) or the connection
// between two route edges (one chain of internal lanes per connection). Chains leftmost first.
struct Piece {
  bool junction = false;
  int edge = -1;
  std::vector<std::vector<int>> chains;
  double length = 0.0;  // m, length of chains[0]
};

double chain_length(const RoadMap& map, const std::vector<int>& chain) {
  double len = 0.0;
  for (int l : chain) len += map.lane(l).length;
  return len;
}

bool contains(const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); }

// SUMO index of the lane of `edge` that `lane` is connected from (`from` true) or to, or -1
int neighbour_index(const RoadMap& map, int lane, int edge, bool from) {
  int best = -1;
  const auto& links = from ? map.lane(lane).predecessors : map.lane(lane).successors;
  for (int l : links)
    if (map.lane(l).edge == edge) best = std::max(best, map.lane(l).index);
  return best;
}

std::vector<Piece> route_pieces(const RoadMap& map, const std::vector<int>& edges) {
  std::vector<Piece> pieces;
  for (size_t i = 0; i < edges.size(); ++i) {
    Piece e;
    e.edge = edges[i];
    const auto& lanes = map.edge(edges[i]).lanes;  // SUMO order: 0 = rightmost
    for (auto it = lanes.rbegin(); it != lanes.rend(); ++it) e.chains.push_back({*it});
    pieces.push_back(std::move(e));
    if (i + 1 == edges.size()) continue;
    Piece j;
    j.junction = true;
    j.chains = map.connection_chains(edges[i], edges[i + 1]);
    if (j.chains.empty()) continue;  // the connections have no internal lanes
    // leftmost first: by the SUMO index of the lane the chain leaves, then of the one it enters
    auto key = [&](const std::vector<int>& c) {
      return std::make_pair(neighbour_index(map, c.front(), edges[i], true),
                            neighbour_index(map, c.back(), edges[i + 1], false));
    };
    std::stable_sort(j.chains.begin(), j.chains.end(),
                     [&](const std::vector<int>& a, const std::vector<int>& b) { return key(a) > key(b); });
    pieces.push_back(std::move(j));
  }
  for (auto& p : pieces) p.length = chain_length(map, p.chains.front());
  return pieces;
}

// the chain of `piece` that continues `lanes` forward (its first lane follows lanes.back()) or
// backward (its last lane leads into lanes.front()); nullptr if none
const std::vector<int>* continuation(const RoadMap& map, const Piece& piece, const std::vector<int>& lanes, bool forward) {
  for (const auto& c : piece.chains) {
    if (forward && contains(map.lane(lanes.back()).successors, c.front())) return &c;
    if (!forward && contains(map.lane(c.back()).successors, lanes.front())) return &c;
  }
  return nullptr;
}

RouteLane make_route_lane(const RoadMap& map, std::vector<int> pieces) {
  RouteLane r;
  r.pieces = std::move(pieces);
  r.width = map.lane(r.pieces.front()).width;
  for (int l : r.pieces) {
    const Lane& lane = map.lane(l);
    r.piece_start.push_back(r.length);
    for (const auto& q : lane.shape) {
      if (!r.shape.empty() && (q - r.shape.back()).norm() < 1e-6) continue;
      r.cum_s.push_back(r.shape.empty() ? 0.0 : r.cum_s.back() + (q - r.shape.back()).norm());
      r.shape.push_back(q);
    }
    r.length = r.cum_s.back();
  }
  if (r.shape.size() < 2) {  // a degenerate lane: give it a direction so projections work
    const Lane& lane = map.lane(r.pieces.front());
    r.shape = {lane.shape.front(), lane.shape.back()};
    r.cum_s = {0.0, (lane.shape.back() - lane.shape.front()).norm()};
    r.length = r.cum_s.back();
  }
  return r;
}

// Joins the pieces [begin, end) into one navigation road.
RouteSegment merge(const RoadMap& map, const std::vector<Piece>& pieces, size_t begin, size_t end) {
  size_t primary = begin;
  for (size_t i = begin; i < end; ++i)
    if (pieces[i].length > pieces[primary].length) primary = i;
  RouteSegment seg;
  seg.junction = pieces[primary].junction;
  double longest_edge = -1.0;
  for (size_t i = begin; i < end; ++i) {
    if (pieces[i].junction) continue;
    seg.edges.push_back(pieces[i].edge);
    if (pieces[i].length > longest_edge) {
      longest_edge = pieces[i].length;
      seg.edge = pieces[i].edge;
    }
  }
  // the primary piece's lanes, continued through the merged pieces before and after it
  for (const auto& chain : pieces[primary].chains) {
    std::vector<int> lanes = chain;
    for (size_t i = primary + 1; i < end; ++i) {
      const auto* next = continuation(map, pieces[i], lanes, true);
      if (!next) break;
      lanes.insert(lanes.end(), next->begin(), next->end());
    }
    for (size_t i = primary; i-- > begin;) {
      const auto* prev = continuation(map, pieces[i], lanes, false);
      if (!prev) break;
      lanes.insert(lanes.begin(), prev->begin(), prev->end());
    }
    seg.route_lanes.push_back(make_route_lane(map, std::move(lanes)));
  }
  for (const auto& r : seg.route_lanes)
    for (size_t k = 0; k < r.pieces.size(); ++k)
      if (!contains(seg.lanes, r.pieces[k])) {
        seg.lanes.push_back(r.pieces[k]);
        seg.lane_start.push_back(r.piece_start[k]);
      }
  double offset = 0.0;  // m, start of piece i along the road (by the pieces' reference lanes)
  for (size_t i = begin; i < end; ++i) {
    for (const auto& chain : pieces[i].chains) {
      double s = offset;
      for (int l : chain) {
        if (!contains(seg.lanes, l)) {
          seg.lanes.push_back(l);
          seg.lane_start.push_back(s);
        }
        s += map.lane(l).length;
      }
    }
    offset += pieces[i].length;
  }

  const RouteLane& ref = seg.route_lanes.front();
  seg.length = ref.length;
  for (const auto& r : seg.route_lanes) seg.total_width += r.width;
  const size_t n = ref.shape.size();
  const Eigen::Vector2d dir = (ref.shape[n - 1] - ref.shape[n - 2]).normalized();
  const Eigen::Vector2d right(dir.y(), -dir.x());
  const double lanes = static_cast<double>(seg.route_lanes.size());
  seg.end_point = ref.shape.back() + (0.5 * lanes - 0.5) * ref.width * right;
  return seg;
}

double direction(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return std::atan2(b.y() - a.y(), b.x() - a.x()); }

// The bend of road i from the total heading change of its lane 0. SUMO samples junction lanes
// coarsely and their first and last chords are not tangent to the roads they join, so part of a
// turn is a heading jump at the road's ends. A jump between a junction road and a normal road
// belongs to the junction road (normal edges end straight at the junction border); a jump between
// two roads of the same kind is split between them. A 90 degree left turn then reads 90 degrees.
void fill_bend(std::vector<RouteSegment>* segs, size_t i, const RouteTrackerOptions& options) {
  RouteSegment& seg = (*segs)[i];
  const auto& shape = seg.route_lanes.front().shape;
  auto share = [&](size_t other) {
    const bool j = (*segs)[other].junction;
    return seg.junction == j ? 0.5 : (seg.junction ? 1.0 : 0.0);
  };
  double turn = polyline_turn_angle(shape);
  if (i > 0) {
    const auto& prev = (*segs)[i - 1].route_lanes.front().shape;
    turn += share(i - 1) * wrap_angle(direction(shape[0], shape[1]) - direction(prev[prev.size() - 2], prev.back()));
  }
  if (i + 1 < segs->size()) {
    const auto& next = (*segs)[i + 1].route_lanes.front().shape;
    turn += share(i + 1) * wrap_angle(direction(next[0], next[1]) - direction(shape[shape.size() - 2], shape.back()));
  }
  const double deg = std::abs(turn) * 180.0 / M_PI;
  if (deg < options.straight_below_deg || seg.length < 1e-6) return;
  seg.bend_angle_deg = deg;
  seg.bend_radius = seg.length / std::abs(turn);
  seg.bend_direction = turn < 0.0 ? 1.0 : -1.0;
}

}  // namespace

RouteTracker::RouteTracker(const RoadMap* map, const std::vector<int>& edges, const RouteTrackerOptions& options)
    : map_(map), options_(options), edges_(edges) {
  if (!(options.min_road_length >= 0.0) || !(options.switch_range >= 0.0) || !(options.straight_below_deg >= 0.0))
    throw std::invalid_argument("RouteTrackerOptions: min_road_length, switch_range and straight_below_deg must be >= 0");
  const std::vector<Piece> pieces = route_pieces(*map, edges);
  // greedy grouping: a short piece joins the road before it; a short first road takes the next piece
  size_t begin = 0;
  double group_length = 0.0;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const bool join = i > begin && (pieces[i].length < options.min_road_length || group_length < options.min_road_length);
    if (i > begin && !join) {
      segments_.push_back(merge(*map, pieces, begin, i));
      begin = i;
      group_length = 0.0;
    }
    group_length += pieces[i].length;
  }
  if (!pieces.empty()) segments_.push_back(merge(*map, pieces, begin, pieces.size()));
  for (size_t i = 0; i < segments_.size(); ++i) {
    fill_bend(&segments_, i, options);
    total_length_ += segments_[i].length;
  }
}

bool RouteTracker::lane_on_route() const {
  return lane_ >= 0 && contains(segments_[static_cast<size_t>(current_)].lanes, lane_);
}

int RouteTracker::reference_route_lane() const {
  if (!lane_on_route()) return 0;
  const auto& rls = segments_[static_cast<size_t>(current_)].route_lanes;
  for (size_t r = 0; r < rls.size(); ++r)
    if (contains(rls[r].pieces, lane_)) return static_cast<int>(r);
  return 0;
}

int RouteTracker::reference_lane() const {
  if (lane_on_route()) return lane_;
  const RouteLane& r = segments_[static_cast<size_t>(current_)].route_lanes.front();
  size_t k = 0;
  while (k + 1 < r.pieces.size() && r.piece_start[k + 1] <= last_long_) ++k;
  return r.pieces[k];
}

LaneCoord RouteTracker::project(int segment, int route_lane, const Eigen::Vector2d& p) const {
  const RouteLane& r = segments_.at(static_cast<size_t>(segment)).route_lanes.at(static_cast<size_t>(route_lane));
  return project_polyline(r.shape, r.cum_s, p);
}

// s of `p` along road `segment` when it is on `lane` (a lane of that road), m
double RouteTracker::road_position(int segment, int lane, const Eigen::Vector2d& p) const {
  const RouteSegment& seg = segments_[static_cast<size_t>(segment)];
  const size_t i = static_cast<size_t>(std::find(seg.lanes.begin(), seg.lanes.end(), lane) - seg.lanes.begin());
  return seg.lane_start[i] + map_->project(lane, p).s;
}

void RouteTracker::reset(const Eigen::Vector2d& p) {
  current_ = 0;
  travelled_ = 0.0;
  lane_ = -1;
  last_long_ = project(0, 0, p).s;
  update(p);
  travelled_ = 0.0;
  last_long_ = project(current_, 0, p).s;
}

int RouteTracker::update(const Eigen::Vector2d& p) {
  map_->lanes_at(p, &scratch_);
  auto in_segment = [&](int seg, int lane) { return contains(segments_[static_cast<size_t>(seg)].lanes, lane); };
  // advance to a later road (at most two ahead) when the ego is on one of its lanes near its
  // start (MetaDrive: within 5 m)
  const int n = static_cast<int>(segments_.size());
  const int before = current_;
  for (int ahead = 1; ahead <= 2 && current_ + ahead < n && current_ == before; ++ahead)
    for (int l : scratch_)
      if (in_segment(current_ + ahead, l) && road_position(current_ + ahead, l, p) < options_.switch_range) {
        current_ += ahead;
        break;
      }
  // the current lane: prefer the current road's lanes, then any lane under the ego
  lane_ = -1;
  for (int l : scratch_)
    if (in_segment(current_, l)) {
      lane_ = l;
      break;
    }
  if (lane_ < 0 && !scratch_.empty()) {
    double best = std::numeric_limits<double>::infinity();
    for (int l : scratch_) {
      const double d = std::abs(map_->project(l, p).lateral);
      if (d < best) {
        best = d;
        lane_ = l;
      }
    }
  }
  // route completion: progress on the current road's lane 0; on the step of a road switch the
  // rest of the roads left behind plus the progress on the new one
  const double now = project(current_, 0, p).s;
  if (current_ == before) {
    travelled_ += now - last_long_;
  } else {
    travelled_ += segments_[static_cast<size_t>(before)].length - last_long_ + now;
    for (int k = before + 1; k < current_; ++k) travelled_ += segments_[static_cast<size_t>(k)].length;
  }
  last_long_ = now;
  return lane_;
}

}  // namespace lidarad::cosim
