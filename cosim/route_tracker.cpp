#include "cosim/route_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cosim/geometry.h"

namespace lidarad::cosim {
namespace {

// a road's bend from its reference lane's total heading change (lanes are polylines, so the
// radius is length / |angle|); below 10 degrees a road counts as straight
void fill_bend(const RoadMap& map, RouteSegment* seg) {
  const Lane& l = map.lane(seg->lanes.front());
  const double turn = lane_turn_angle(l);
  const double deg = std::abs(turn) * 180.0 / M_PI;
  if (deg < 10.0 || l.length < 1e-6) return;
  seg->bend_angle_deg = deg;
  seg->bend_radius = l.length / std::abs(turn);
  seg->bend_direction = turn < 0.0 ? 1.0 : -1.0;
}

}  // namespace

RouteTracker::RouteTracker(const RoadMap* map, const std::vector<int>& edges) : map_(map), edges_(edges) {
  for (size_t i = 0; i < edges.size(); ++i) {
    RouteSegment seg;
    seg.edge = edges[i];
    const auto& lanes = map->edge(edges[i]).lanes;
    seg.lanes.assign(lanes.rbegin(), lanes.rend());
    segments_.push_back(seg);
    if (i + 1 < edges.size()) {
      RouteSegment j;
      j.junction = true;
      j.lanes = map->connection_lanes(edges[i], edges[i + 1]);
      // leftmost first: internal lanes with the higher SUMO index lie to the left
      std::sort(j.lanes.begin(), j.lanes.end(), [&](int a, int b) {
        const Lane& la = map->lane(a);
        const Lane& lb = map->lane(b);
        if (la.edge != lb.edge) return la.edge < lb.edge;
        return la.index > lb.index;
      });
      if (!j.lanes.empty()) segments_.push_back(j);
    }
  }
  for (auto& seg : segments_) {
    Eigen::Vector2d end = Eigen::Vector2d::Zero();
    for (int l : seg.lanes) {
      seg.total_width += map->lane(l).width;
      end += map->lane(l).shape.back();
    }
    seg.end_point = end / static_cast<double>(seg.lanes.size());
    seg.length = map->lane(seg.lanes.front()).length;
    fill_bend(*map, &seg);
    total_length_ += seg.length;
  }
}

bool RouteTracker::lane_on_route() const {
  if (lane_ < 0) return false;
  const auto& lanes = segments_[static_cast<size_t>(current_)].lanes;
  return std::find(lanes.begin(), lanes.end(), lane_) != lanes.end();
}

int RouteTracker::reference_lane() const {
  return lane_on_route() ? lane_ : segments_[static_cast<size_t>(current_)].lanes.front();
}

void RouteTracker::reset(const Eigen::Vector2d& p) {
  current_ = 0;
  travelled_ = 0.0;
  lane_ = -1;
  update(p);
  travelled_ = 0.0;
  last_long_ = map_->project(segments_[static_cast<size_t>(current_)].lanes.front(), p).s;
}

int RouteTracker::update(const Eigen::Vector2d& p) {
  map_->lanes_at(p, &scratch_);
  auto in_segment = [&](int seg, int lane) {
    const auto& lanes = segments_[static_cast<size_t>(seg)].lanes;
    return std::find(lanes.begin(), lanes.end(), lane) != lanes.end();
  };
  // advance to a later road (at most two ahead, so a short junction lane may be skipped) when
  // the ego is on one of its lanes near its start (MetaDrive: within 5 m)
  const int n = static_cast<int>(segments_.size());
  bool switched = false;
  for (int ahead = 1; ahead <= 2 && current_ + ahead < n && !switched; ++ahead) {
    for (int l : scratch_) {
      if (!in_segment(current_ + ahead, l)) continue;
      if (map_->project(l, p).s < 5.0 || map_->lane(l).length < 5.0) {
        current_ += ahead;
        switched = true;
        break;
      }
    }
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
  // route completion: progress on the current road's lane 0, baseline reset on a road switch
  const double now = map_->project(segments_[static_cast<size_t>(current_)].lanes.front(), p).s;
  if (!switched) travelled_ += now - last_long_;
  last_long_ = now;
  return lane_;
}

}  // namespace lidarad::cosim
