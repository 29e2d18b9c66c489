#include "networks/block_generator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#include "core/error.h"

namespace lidarad::networks {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Fixed geometry of the block types (metres / degrees), after MetaDrive's pg_space.py.
constexpr double kFirstSpawnLength = 10.0;   // I: spawn road
constexpr double kFirstMainLength = 40.0;    // I: road after the spawn road
constexpr double kJunctionCornerRadius = 10.0;  // X/T corner radius
constexpr double kExitPartLength = 35.0;     // X/T/O: exit road length outside the junction
constexpr double kApproachSlack = 5.0;       // X/T/O: entry road length outside the junction
constexpr double kRampLength = 40.0;         // r/R: ramp road length
constexpr double kRampAngleDeg = 10.0;       // r/R: ramp angle to the main road
constexpr double kRampSocketGap = 10.0;      // r/R: main road between a ramp's free end and the socket
constexpr double kBottleneckLeadLength = 20.0;  // y/Y: road before and after the changed part
constexpr double kLaneChangeRadius = 2.0;  // r/R/y/Y: corner radius of lane-count-change nodes
constexpr double kMaxChord = 2.0;            // arc sampling: chord length, metres
constexpr double kFootprintStep = 4.0;       // overlap test: segment length, metres

// Deterministic draws from mt19937_64 (whose output sequence is fixed by the standard; the
// <random> distributions are not).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  int index(int n) { return std::min(n - 1, static_cast<int>(uniform01() * n)); }

 private:
  std::mt19937_64 engine_;
};

Vec2 add(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
Vec2 sub(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
Vec2 scale(Vec2 a, double s) { return {a.x * s, a.y * s}; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
double norm(Vec2 a) { return std::hypot(a.x, a.y); }
Vec2 unit(double heading) { return {std::cos(heading), std::sin(heading)}; }

double wrap_angle(double a) {
  while (a > kPi) a -= 2.0 * kPi;
  while (a <= -kPi) a += 2.0 * kPi;
  return a;
}

double polyline_length(const std::vector<Vec2>& pts) {
  double len = 0.0;
  for (size_t i = 1; i < pts.size(); ++i) len += norm(sub(pts[i], pts[i - 1]));
  return len;
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = sub(b, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0.0 ? std::clamp(dot(sub(p, a), ab) / l2, 0.0, 1.0) : 0.0;
  return norm(sub(p, add(a, scale(ab, t))));
}

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

double segment_distance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(sub(b, a), sub(c, a));
  const double d2 = cross(sub(b, a), sub(d, a));
  const double d3 = cross(sub(d, c), sub(a, c));
  const double d4 = cross(sub(d, c), sub(b, c));
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return 0.0;
  }
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                   point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

// A road footprint for the overlap test: a polyline (split into <= kFootprintStep segments) swept
// by a disc of radius half_width.
struct Capsule {
  std::vector<Vec2> points;
  double half_width = 0.0;
  Vec2 lo, hi;  // bounding box of points, metres
  std::string road;
};

std::vector<Vec2> densify(const std::vector<Vec2>& pts, double step) {
  std::vector<Vec2> out{pts.front()};
  for (size_t i = 1; i < pts.size(); ++i) {
    const Vec2 a = pts[i - 1];
    const Vec2 b = pts[i];
    const int n = std::max(1, static_cast<int>(std::ceil(norm(sub(b, a)) / step)));
    for (int k = 1; k <= n; ++k) out.push_back(add(a, scale(sub(b, a), double(k) / n)));
  }
  return out;
}

// The geometry of one block before it is accepted.
struct Draft {
  BlockParameters params;
  std::vector<Node> nodes;
  std::vector<Road> roads;
  std::vector<BlockExit> exits;
  std::vector<std::string> roundabout;
  std::vector<LaneConnection> connections;
  std::vector<ForbiddenTurn> forbidden;
  std::vector<Capsule> footprint;
  BlockTraffic traffic;  // spawn / respawn / inverse edges known when the block is built
  // X, T, O: the inbound edges of the exits the next block does not use are respawn edges (and
  // spawn edges), added when the map is assembled (MetaDrive removes a socket's road on use)
  bool respawn_at_free_exits = false;
};

// Builds one block's nodes and roads in the frame of its entry socket (x forward, y left).
class BlockBuilder {
 public:
  BlockBuilder(char type, int index, const Pose& entry, std::string entry_node, int lanes,
               double lane_width)
      : prefix_(std::string(1, type) + std::to_string(index)),
        index_(index),
        entry_(entry),
        entry_node_(std::move(entry_node)),
        lanes_(lanes),
        width_(lane_width) {}

  Vec2 local(double x, double y) const {
    const Vec2 d = unit(entry_.heading_rad);
    const Vec2 n{-d.y, d.x};
    return add(entry_.position, add(scale(d, x), scale(n, y)));
  }
  double heading(double local_heading) const { return wrap_angle(entry_.heading_rad + local_heading); }
  const std::string& entry_node() const { return entry_node_; }
  int lanes() const { return lanes_; }
  double width() const { return width_; }

  std::string node(const std::string& name, Vec2 position, bool traffic_light = false,
                   double radius = -1.0) {
    Node n;
    n.id = prefix_ + "_" + name;
    n.position = position;
    n.traffic_light = traffic_light;
    n.radius_m = radius;
    draft_.nodes.push_back(n);
    return n.id;
  }

  std::string road(const std::string& name, const std::string& from, const std::string& to,
                   std::vector<Vec2> shape, int forward_lanes, int backward_lanes, int priority = 1,
                   bool spread_center = false) {
    Road r;
    r.id = prefix_ + "_" + name;
    r.from = from;
    r.to = to;
    r.shape = std::move(shape);
    r.forward_lanes = forward_lanes;
    r.backward_lanes = backward_lanes;
    r.priority = priority;
    r.spread_center = spread_center;
    r.block = index_;
    Capsule c;
    c.points = densify(r.shape, kFootprintStep);
    c.half_width = spread_center ? 0.5 * forward_lanes * width_
                                 : std::max(forward_lanes, backward_lanes) * width_;
    c.road = r.id;
    c.lo = c.hi = c.points.front();
    for (const Vec2& q : c.points) {
      c.lo = {std::min(c.lo.x, q.x), std::min(c.lo.y, q.y)};
      c.hi = {std::max(c.hi.x, q.x), std::max(c.hi.y, q.y)};
    }
    draft_.footprint.push_back(std::move(c));
    draft_.roads.push_back(std::move(r));
    return draft_.roads.back().id;
  }

  void exit(Pose pose, const std::string& node, std::vector<std::string> path) {
    BlockExit e;
    e.pose = pose;
    e.node = node;
    e.edge = path.back();
    for (const Road& r : draft_.roads)
      if (r.id == e.edge && r.backward_lanes > 0) e.inbound_edge = "-" + r.id;
    e.path = std::move(path);
    draft_.exits.push_back(std::move(e));
  }

  Draft& draft() { return draft_; }
  // MetaDrive's positive lanes (trigger candidates) and, for need_inverse_traffic, the opposite
  // edges of the given forward roads
  void spawn_on(const std::vector<std::string>& roads, bool with_inverse) {
    for (const std::string& id : roads) {
      draft_.traffic.spawn_edges.push_back(id);
      if (!with_inverse) continue;
      for (const Road& r : draft_.roads)
        if (r.id == id && r.backward_lanes > 0) draft_.traffic.inverse_edges.push_back("-" + id);
    }
  }

 private:
  std::string prefix_;
  int index_;
  Pose entry_;
  std::string entry_node_;
  int lanes_;
  double width_;
  Draft draft_;
};

// Points of a circular arc in the entry frame: starting at local (x0, y0) with local heading h0,
// turning by `angle` (radians, > 0) towards `turn` (+1 left, -1 right) on radius `radius`.
std::vector<Vec2> local_arc(const BlockBuilder& b, double x0, double y0, double h0, double radius,
                            double angle, int turn) {
  const int n = std::max(4, static_cast<int>(std::ceil(angle * radius / kMaxChord)));
  const Vec2 start{x0, y0};
  const Vec2 centre = add(start, scale(Vec2{-std::sin(h0), std::cos(h0)}, turn * radius));
  std::vector<Vec2> pts;
  for (int k = 0; k <= n; ++k) {
    const double phi = h0 - turn * kPi / 2.0 + turn * angle * k / n;  // angle of centre->point
    const Vec2 p = add(centre, scale(unit(phi), radius));
    pts.push_back(b.local(p.x, p.y));
  }
  return pts;
}

// Explicit connections lane k -> lane k for every lane of two roads of b.lanes() lanes (SUMO
// index 0 = rightmost, so MetaDrive's lane i -> lane i too).
void connect_all_lanes(BlockBuilder& b, const std::string& from, const std::string& to) {
  for (int k = 0; k < b.lanes(); ++k) b.draft().connections.push_back({from, to, k, k});
}

void build_straight(BlockBuilder& b, Rng& rng) {
  BlockParameters& p = b.draft().params;
  p.length_m = rng.uniform(40.0, 80.0);
  const int n = b.lanes();
  const std::string end = b.node("end", b.local(p.length_m, 0.0));
  const std::string road =
      b.road("road", b.entry_node(), end, {b.local(0, 0), b.local(p.length_m, 0)}, n, n);
  b.exit({b.local(p.length_m, 0.0), b.heading(0.0)}, end, {road});
  b.spawn_on({road}, true);
}

void build_curve(BlockBuilder& b, Rng& rng) {
  BlockParameters& p = b.draft().params;
  p.radius_m = rng.uniform(25.0, 60.0);
  p.angle_deg = rng.uniform(45.0, 135.0);
  p.turn = rng.uniform01() < 0.5 ? 1 : -1;
  p.length_m = rng.uniform(40.0, 80.0);
  const int n = b.lanes();
  const double a = p.angle_deg * kDeg;
  std::vector<Vec2> arc = local_arc(b, 0.0, 0.0, 0.0, p.radius_m, a, p.turn);
  const std::string arc_end = b.node("arc_end", arc.back());
  const std::string arc_road = b.road("arc", b.entry_node(), arc_end, arc, n, n);
  const double h = b.heading(p.turn * a);
  const Vec2 end_pos = add(arc.back(), scale(unit(h), p.length_m));
  const std::string end = b.node("end", end_pos);
  const std::string straight = b.road("straight", arc_end, end, {arc.back(), end_pos}, n, n);
  b.exit({end_pos, h}, end, {arc_road, straight});
  b.spawn_on({arc_road, straight}, true);
}

// X (missing_arm < 0) and T (missing_arm 0 right, 1 straight, 2 left).
void build_intersection(BlockBuilder& b, int missing_arm, bool traffic_light) {
  const int n = b.lanes();
  const double hw = n * b.width();
  const double approach = hw + kJunctionCornerRadius + kApproachSlack;
  const double arm_length = hw + kJunctionCornerRadius + kExitPartLength;
  const Vec2 centre = b.local(approach, 0.0);
  const std::string junction = b.node("junction", centre, traffic_light, kJunctionCornerRadius);
  const bool has_straight = missing_arm != 1;
  const std::string in = b.road("in", b.entry_node(), junction, {b.local(0, 0), centre}, n, n,
                                has_straight ? 3 : 2);
  static const char* kArmNames[3] = {"right", "straight", "left"};
  std::vector<std::string> arms{in};  // roads at the junction; `in` ends there, the arms start there
  for (int arm = 0; arm < 3; ++arm) {
    if (arm == missing_arm) continue;
    const double h = b.heading((arm - 1) * kPi / 2.0);
    const Vec2 end_pos = add(centre, scale(unit(h), arm_length));
    const std::string end = b.node(std::string(kArmNames[arm]) + "_end", end_pos);
    const bool through = has_straight ? arm == 1 : true;
    const std::string road =
        b.road(kArmNames[arm], junction, end, {centre, end_pos}, n, n, through ? 3 : 2);
    b.exit({end_pos, h}, end, {in, road});
    arms.push_back(road);
  }
  // MetaDrive (intersection.py) builds the left turn, the straight road and the right turn of
  // every entry with all the entry's lanes, lane i into lane i: every lane may turn either way
  auto incoming = [&](size_t k) { return k == 0 ? arms[0] : "-" + arms[k]; };
  auto outgoing = [&](size_t k) { return k == 0 ? "-" + arms[0] : arms[k]; };
  for (size_t from = 0; from < arms.size(); ++from)
    for (size_t to = 0; to < arms.size(); ++to)
      if (to != from) connect_all_lanes(b, incoming(from), outgoing(to));
  // traffic only on the inbound lanes of the free arms (never inside the junction)
  b.draft().respawn_at_free_exits = true;
}

void build_roundabout(BlockBuilder& b, Rng& rng) {
  BlockParameters& p = b.draft().params;
  p.radius_m = rng.uniform(15.0, 45.0);
  const double drawn_exit_radius = rng.uniform(5.0, 15.0);
  const int n = b.lanes();
  const double ring_half = 0.5 * n * b.width();
  const double rm = p.radius_m + ring_half;  // ring centre line radius
  // Each ring junction cuts about (arm half width + corner radius) off both neighbouring quarter
  // arcs; keep at least 5 m of every quarter arc outside the junctions.
  const double fit = (rm * kPi / 2.0 - 5.0) / 2.0 - n * b.width();
  p.exit_radius_m = std::clamp(drawn_exit_radius, 1.0, std::max(1.0, fit));
  const double entry_length = ring_half + p.exit_radius_m + kApproachSlack;
  const double arm_length = ring_half + p.exit_radius_m + kExitPartLength;
  const Vec2 centre_local{entry_length + rm, 0.0};
  std::string ring_nodes[4];
  Vec2 ring_pos[4];
  for (int k = 0; k < 4; ++k) {
    const double phi = kPi + k * kPi / 2.0;  // local angle of centre -> ring node k
    const Vec2 lp = add(centre_local, scale(unit(phi), rm));
    ring_pos[k] = b.local(lp.x, lp.y);
    ring_nodes[k] = b.node("ring" + std::to_string(k), ring_pos[k], false, p.exit_radius_m);
  }
  const std::string entry =
      b.road("entry", b.entry_node(), ring_nodes[0], {b.local(0, 0), ring_pos[0]}, n, n, 2);
  std::string ring[4];
  for (int k = 0; k < 4; ++k) {
    // counter-clockwise quarter arc from ring node k to ring node k+1: start heading phi - 90 deg
    const double phi = kPi + k * kPi / 2.0;
    const Vec2 lp = add(centre_local, scale(unit(phi), rm));
    std::vector<Vec2> arc = local_arc(b, lp.x, lp.y, phi + kPi / 2.0, rm, kPi / 2.0, 1);
    arc.back() = ring_pos[(k + 1) % 4];
    ring[k] = b.road("ring" + std::to_string(k), ring_nodes[k], ring_nodes[(k + 1) % 4], arc, n,
                     0, 3, true);
    b.draft().roundabout.push_back(ring[k]);
  }
  std::string arm_in[4] = {entry, "", "", ""};        // road entering the ring at node k
  std::string arm_out[4] = {"-" + entry, "", "", ""};  // road leaving the ring at node k
  for (int k = 1; k < 4; ++k) {
    const double h = b.heading(kPi + k * kPi / 2.0);
    const Vec2 end_pos = add(ring_pos[k], scale(unit(h), arm_length));
    const std::string end = b.node("arm" + std::to_string(k) + "_end", end_pos);
    const std::string arm =
        b.road("arm" + std::to_string(k), ring_nodes[k], end, {ring_pos[k], end_pos}, n, n, 2);
    std::vector<std::string> path{entry};
    for (int j = 0; j < k; ++j) path.push_back(ring[j]);
    path.push_back(arm);
    b.exit({end_pos, h}, end, path);
    arm_in[k] = "-" + arm;
    arm_out[k] = arm;
  }
  // MetaDrive (roundabout.py) builds the ring parts and the exits with all the lanes of the part
  // before them: every lane of an entry enters the ring, every ring lane may go on or leave
  for (int k = 0; k < 4; ++k) {
    const std::string& ring_before = ring[(k + 3) % 4];
    connect_all_lanes(b, arm_in[k], ring[k]);
    connect_all_lanes(b, ring_before, ring[k]);
    connect_all_lanes(b, ring_before, arm_out[k]);
  }
  // traffic on the inbound lanes of the free arms and on the ring (MetaDrive: one ring part per
  // exit; here the four quarter arcs)
  b.draft().respawn_at_free_exits = true;
  b.spawn_on({ring[0], ring[1], ring[2], ring[3]}, false);
}

void build_ramp(BlockBuilder& b, Rng& rng, bool on_ramp) {
  BlockParameters& p = b.draft().params;
  p.accel_length_m = rng.uniform(20.0, 40.0);
  p.extension_length_m = rng.uniform(20.0, 40.0);
  const int n = b.lanes();
  const double w = b.width();
  const double ramp_dx = kRampLength * std::cos(kRampAngleDeg * kDeg);
  const double ramp_dy = kRampLength * std::sin(kRampAngleDeg * kDeg);
  const double lane_y = -(n + 0.5) * w;  // centre of the added lane
  // main road: on-ramp = pre (ramp beside it) | accel (n+1) | extension;
  //            off-ramp = extension | decel (n+1) | post (ramp beside it); the ramp's free end
  //            stays kRampSocketGap from the block's socket, so that ramps of consecutive blocks
  //            do not touch
  const double l1 = on_ramp ? kRampSocketGap + ramp_dx : p.extension_length_m;
  const double l2 = l1 + p.accel_length_m;
  const double l3 = l2 + (on_ramp ? p.extension_length_m : ramp_dx + kRampSocketGap);
  const std::string n1 = b.node(on_ramp ? "merge" : "widen", b.local(l1, 0), false, kLaneChangeRadius);
  const std::string n2 = b.node(on_ramp ? "lane_drop" : "diverge", b.local(l2, 0), false,
                                kLaneChangeRadius);
  const std::string end = b.node("end", b.local(l3, 0));
  const std::string a = b.road(on_ramp ? "pre" : "extension", b.entry_node(), n1,
                               {b.local(0, 0), b.local(l1, 0)}, n, n, 2);
  const std::string c = b.road(on_ramp ? "accel" : "decel", n1, n2,
                               {b.local(l1, 0), b.local(l2, 0)}, n + 1, n, 2);
  const std::string d = b.road(on_ramp ? "extension" : "post", n2, end,
                               {b.local(l2, 0), b.local(l3, 0)}, n, n, 2);
  // the ramp's shape ends/starts at the edge of the main road (the junction border), in line with
  // the added lane; explicit connections make the added lane the rightmost one (index 0)
  std::vector<LaneConnection>& con = b.draft().connections;
  if (on_ramp) {
    const Vec2 start = b.local(kRampSocketGap, lane_y - ramp_dy);
    const std::string q = b.node("ramp_start", start);
    const std::string ramp = b.road("ramp", q, n1, {start, b.local(l1, lane_y)}, 1, 0, 1, true);
    con.push_back({ramp, c, 0, 0});
    for (int k = 0; k < n; ++k) con.push_back({a, c, k, k + 1});
    for (int k = 0; k < n; ++k) con.push_back({c, d, k + 1, k});  // the acceleration lane ends
    // MetaDrive: the on-ramp is a respawn road; the road at the exit socket gets no traffic
    b.spawn_on({a, c, ramp}, false);
    b.draft().traffic.respawn_edges.push_back(ramp);
  } else {
    const Vec2 stop = b.local(l2 + ramp_dx, lane_y - ramp_dy);
    const std::string q = b.node("ramp_end", stop);
    const std::string ramp = b.road("ramp", n2, q, {b.local(l2, lane_y), stop}, 1, 0, 1, true);
    con.push_back({a, c, 0, 0});
    for (int k = 0; k < n; ++k) con.push_back({a, c, k, k + 1});
    con.push_back({c, ramp, 0, 0});
    for (int k = 0; k < n; ++k) con.push_back({c, d, k + 1, k});
    b.draft().forbidden.push_back({"-" + d, ramp});  // no left turn from the opposite direction
    b.spawn_on({a, c, d, ramp}, false);
  }
  for (const std::string& id : {a, c, d}) b.draft().traffic.inverse_edges.push_back("-" + id);
  b.exit({b.local(l3, 0), b.heading(0)}, end, {a, c, d});
}

void build_bottleneck(BlockBuilder& b, Rng& rng, int lane_delta) {
  BlockParameters& p = b.draft().params;
  p.bottleneck_length_m = rng.uniform(20.0, 40.0);
  const int n = b.lanes();
  p.bottleneck_lanes = n + lane_delta;
  const double l1 = kBottleneckLeadLength;
  const double l2 = l1 + p.bottleneck_length_m;
  const double l3 = l2 + kBottleneckLeadLength;
  const std::string n1 = b.node("neck_start", b.local(l1, 0), false, kLaneChangeRadius);
  const std::string n2 = b.node("neck_end", b.local(l2, 0), false, kLaneChangeRadius);
  const std::string end = b.node("end", b.local(l3, 0));
  const std::string a = b.road("in", b.entry_node(), n1, {b.local(0, 0), b.local(l1, 0)}, n, n);
  const std::string c = b.road("neck", n1, n2, {b.local(l1, 0), b.local(l2, 0)},
                               p.bottleneck_lanes, p.bottleneck_lanes);
  const std::string d = b.road("out", n2, end, {b.local(l2, 0), b.local(l3, 0)}, n, n);
  b.exit({b.local(l3, 0), b.heading(0)}, end, {a, c, d});
  b.spawn_on({a, c, d}, false);  // not a MetaDrive v2 block: its forward lanes, no inverse traffic
}

Draft build_block(char type, int index, const BlockExit& socket, int lanes, double width,
                  bool traffic_lights, Rng& rng) {
  BlockBuilder b(type, index, socket.pose, socket.node, lanes, width);
  switch (type) {
    case 'S': build_straight(b, rng); break;
    case 'C': build_curve(b, rng); break;
    case 'X': build_intersection(b, -1, traffic_lights); break;
    case 'T': {
      const int missing = rng.index(3);
      b.draft().params.t_missing_arm = missing;
      build_intersection(b, missing, traffic_lights);
      break;
    }
    case 'O': build_roundabout(b, rng); break;
    case 'r': build_ramp(b, rng, true); break;
    case 'R': build_ramp(b, rng, false); break;
    case 'y': build_bottleneck(b, rng, -1); break;
    case 'Y': build_bottleneck(b, rng, +1); break;
    default: break;  // letters are validated before
  }
  return std::move(b.draft());
}

Draft build_first_block(int lanes, double width) {
  BlockBuilder b('I', 0, Pose{}, "", lanes, width);
  const std::string start = b.node("start", {0, 0});
  const std::string spawn_end = b.node("spawn_end", {kFirstSpawnLength, 0});
  const double total = kFirstSpawnLength + kFirstMainLength;
  const std::string end = b.node("end", {total, 0});
  const std::string spawn =
      b.road("spawn", start, spawn_end, {{0, 0}, {kFirstSpawnLength, 0}}, lanes, lanes);
  const std::string main =
      b.road("main", spawn_end, end, {{kFirstSpawnLength, 0}, {total, 0}}, lanes, lanes);
  b.exit({{total, 0}, 0.0}, end, {spawn, main});
  b.draft().params.length_m = total;
  b.draft().traffic.respawn_edges.push_back(main);  // MetaDrive's other_v_spawn_road
  return std::move(b.draft());
}

std::string allowed_letters_text() {
  std::string s;
  for (const char* c = kBlockLetters; *c; ++c) {
    if (!s.empty()) s += ' ';
    s += *c;
  }
  return s;
}

void check_letter(char c, const std::string& where) {
  if (c != '\0' && std::strchr(kBlockLetters, c) != nullptr) return;
  std::ostringstream msg;
  msg << "unknown block letter '" << c << "' " << where << "; allowed: " << allowed_letters_text()
      << " (the first block I is implicit; MetaDrive's f F P $ B U are not supported)";
  throw InputError(msg.str());
}

void check_options(const BlockGeneratorOptions& o) {
  if (!o.random_lanes && (o.lanes < 2 || o.lanes > 3)) {
    throw InputError("block generator: lanes must be 2 or 3 per direction, got " +
                     std::to_string(o.lanes));
  }
  if (!o.random_lane_width && !(o.lane_width_m >= 2.5 && o.lane_width_m <= 5.0)) {
    throw InputError("block generator: lane_width must be in [2.5, 5.0] m, got " +
                     std::to_string(o.lane_width_m));
  }
  if (!(o.speed_limit_kmh > 0.0 && std::isfinite(o.speed_limit_kmh))) {
    throw InputError("block generator: speed_limit_kmh must be > 0, got " +
                     std::to_string(o.speed_limit_kmh));
  }
  if (o.max_retries < 1 || o.max_total_attempts < 1) {
    throw InputError("block generator: max_retries and max_total_attempts must be >= 1");
  }
  if (!(o.footprint_margin_m >= 0.0) || !(o.max_extent_m >= 0.0)) {
    throw InputError("block generator: footprint_margin_m and max_extent_m must be >= 0");
  }
}

// Overlap test of a new block against the accepted ones. Pairs of a new segment and a segment of
// the parent road (the road ending at the socket) that are both near the socket are exempt: that
// is where the block legitimately continues its parent road.
bool overlaps(const std::vector<Capsule>& placed, const Draft& d, const BlockExit& socket,
              double margin) {
  const Vec2 at = socket.pose.position;
  for (const Capsule& c : d.footprint) {
    for (const Capsule& o : placed) {
      const double clearance = c.half_width + o.half_width + margin;
      if (c.lo.x - o.hi.x > clearance || o.lo.x - c.hi.x > clearance ||
          c.lo.y - o.hi.y > clearance || o.lo.y - c.hi.y > clearance) {
        continue;
      }
      const double exempt = clearance + kFootprintStep;
      const bool parent = o.road == socket.edge;
      for (size_t i = 1; i < c.points.size(); ++i) {
        const bool c_near =
            parent && point_segment_distance(at, c.points[i - 1], c.points[i]) < exempt;
        for (size_t j = 1; j < o.points.size(); ++j) {
          if (c_near && point_segment_distance(at, o.points[j - 1], o.points[j]) < exempt) {
            continue;
          }
          if (segment_distance(c.points[i - 1], c.points[i], o.points[j - 1], o.points[j]) <
              clearance) {
            return true;
          }
        }
      }
    }
  }
  return false;
}

bool outside_extent(const Draft& d, double max_extent) {
  if (max_extent <= 0.0) return false;
  for (const Capsule& c : d.footprint) {
    for (const Vec2& p : c.points) {
      if (norm(p) + c.half_width > max_extent) return true;
    }
  }
  return false;
}

char draw_letter(const std::map<char, double>& probs, Rng& rng) {
  double total = 0.0;
  for (const auto& [c, p] : probs) total += p;
  double u = rng.uniform01() * total;
  char last = 'S';
  for (const auto& [c, p] : probs) {
    if (p <= 0.0) continue;
    last = c;
    if (u < p) return c;
    u -= p;
  }
  return last;
}

struct PlacedDraft {
  char type;
  int parent_exit;
  Draft draft;
};

GeneratedMap generate(const std::string& letters, int num_random, std::uint64_t seed,
                      const BlockGeneratorOptions& options) {
  check_options(options);
  const bool random_mode = num_random >= 0;
  if (random_mode) {
    double total = 0.0;
    for (const auto& [c, p] : options.block_probabilities) {
      check_letter(c, "in block_probabilities");
      if (!(p >= 0.0) || !std::isfinite(p)) {
        throw InputError(std::string("block generator: probability of '") + c +
                         "' must be a finite number >= 0");
      }
      total += p;
    }
    if (!(total > 0.0)) {
      throw InputError("block generator: block_probabilities must have a positive sum");
    }
  } else {
    for (size_t i = 0; i < letters.size(); ++i) {
      check_letter(letters[i], "at position " + std::to_string(i) + " of \"" + letters + "\"");
    }
  }
  const int num_blocks = random_mode ? num_random : static_cast<int>(letters.size());

  Rng rng(seed);
  GeneratedMap map;
  map.seed = seed;
  map.lanes = options.random_lanes ? 2 + rng.index(2) : options.lanes;
  map.lane_width_m = options.random_lane_width ? rng.uniform(3.0, 4.5) : options.lane_width_m;
  map.speed_limit_mps = options.speed_limit_kmh / 3.6;
  map.traffic_lights = options.traffic_lights;

  std::vector<PlacedDraft> placed;
  placed.push_back({'I', -1, build_first_block(map.lanes, map.lane_width_m)});
  std::vector<int> tries(num_blocks + 1, 0);
  int total_attempts = 0;
  int last_failed = -1;
  int most_placed = 0;
  char last_failed_type = '?';
  while (static_cast<int>(placed.size()) <= num_blocks) {
    const int i = static_cast<int>(placed.size());
    if (total_attempts >= options.max_total_attempts) {
      std::ostringstream msg;
      msg << "block generator: cannot place the block sequence \""
          << (random_mode ? std::to_string(num_blocks) + " random blocks" : letters)
          << "\" (seed " << seed << ") without overlaps";
      if (options.max_extent_m > 0.0) msg << " within max_extent " << options.max_extent_m << " m";
      msg << ": gave up after " << total_attempts << " placement tries (max_total_attempts); "
          << "at most " << most_placed << " of " << num_blocks << " blocks were placed, block "
          << last_failed << " ('" << last_failed_type << "') failed last";
      throw InputError(msg.str());
    }
    ++total_attempts;
    const char type = random_mode ? draw_letter(options.block_probabilities, rng) : letters[i - 1];
    const Draft& parent = placed.back().draft;
    const int parent_exit = rng.index(static_cast<int>(parent.exits.size()));
    const BlockExit& socket = parent.exits[parent_exit];
    Draft d = build_block(type, i, socket, map.lanes, map.lane_width_m, map.traffic_lights, rng);
    std::vector<Capsule> others;
    for (const PlacedDraft& p : placed) {
      others.insert(others.end(), p.draft.footprint.begin(), p.draft.footprint.end());
    }
    const bool bad = outside_extent(d, options.max_extent_m) ||
                     overlaps(others, d, socket, options.footprint_margin_m);
    if (!bad) {
      placed.push_back({type, parent_exit, std::move(d)});
      most_placed = std::max(most_placed, i);
      if (i + 1 <= num_blocks) tries[i + 1] = 0;
      continue;
    }
    last_failed = i;
    last_failed_type = type;
    if (++tries[i] >= options.max_retries && i > 1) {
      // backtrack: drop the previous block and draw it again
      placed.pop_back();
      tries[i] = 0;
    }
  }

  // assemble the description
  map.block_string.clear();
  for (size_t i = 0; i < placed.size(); ++i) {
    const PlacedDraft& p = placed[i];
    Block blk;
    blk.type = p.type;
    blk.index = static_cast<int>(i);
    blk.parent_exit = p.parent_exit;
    blk.entry = i == 0 ? Pose{} : placed[i - 1].draft.exits[p.parent_exit].pose;
    blk.params = p.draft.params;
    blk.exits = p.draft.exits;
    blk.traffic = p.draft.traffic;
    blk.traffic.type = p.type;
    blk.traffic.index = static_cast<int>(i);
    if (i > 0) blk.traffic.trigger_edge = placed[i - 1].draft.exits[p.parent_exit].edge;
    if (p.draft.respawn_at_free_exits) {
      const int used = i + 1 < placed.size() ? placed[i + 1].parent_exit : -1;
      std::vector<std::string> free_inbound;
      for (size_t k = 0; k < p.draft.exits.size(); ++k)
        if (static_cast<int>(k) != used && !p.draft.exits[k].inbound_edge.empty())
          free_inbound.push_back(p.draft.exits[k].inbound_edge);
      blk.traffic.respawn_edges.insert(blk.traffic.respawn_edges.end(), free_inbound.begin(), free_inbound.end());
      blk.traffic.spawn_edges.insert(blk.traffic.spawn_edges.begin(), free_inbound.begin(), free_inbound.end());
    }
    map.block_string += p.type;
    map.nodes.insert(map.nodes.end(), p.draft.nodes.begin(), p.draft.nodes.end());
    map.roads.insert(map.roads.end(), p.draft.roads.begin(), p.draft.roads.end());
    if (!p.draft.roundabout.empty()) map.roundabouts.push_back(p.draft.roundabout);
    map.connections.insert(map.connections.end(), p.draft.connections.begin(),
                           p.draft.connections.end());
    map.forbidden_turns.insert(map.forbidden_turns.end(), p.draft.forbidden.begin(),
                               p.draft.forbidden.end());
    map.blocks.push_back(std::move(blk));
  }
  // route: through every block to the socket the next block uses, then a random exit of the last
  for (size_t i = 0; i < map.blocks.size(); ++i) {
    const int exit_index = i + 1 < map.blocks.size()
                               ? map.blocks[i + 1].parent_exit
                               : rng.index(static_cast<int>(map.blocks[i].exits.size()));
    const std::vector<std::string>& path = map.blocks[i].exits[exit_index].path;
    map.route_edges.insert(map.route_edges.end(), path.begin(), path.end());
  }
  map.spawn_edge = map.route_edges.front();
  for (const std::string& e : map.route_edges) map.route_length_m += polyline_length(find_road(map, e)->shape);
  return map;
}

}  // namespace

std::map<char, double> metadrive_v2_block_probabilities() {
  return {{'C', 0.3}, {'S', 0.1}, {'r', 0.1}, {'R', 0.1}, {'X', 0.15}, {'T', 0.15}, {'O', 0.1}};
}

GeneratedMap generate_map(const std::string& blocks, std::uint64_t seed,
                          const BlockGeneratorOptions& options) {
  return generate(blocks, -1, seed, options);
}

GeneratedMap generate_map(int num_blocks, std::uint64_t seed, const BlockGeneratorOptions& options) {
  if (num_blocks < 0) {
    throw InputError("block generator: num_blocks must be >= 0, got " + std::to_string(num_blocks));
  }
  return generate("", num_blocks, seed, options);
}

std::vector<BlockTraffic> block_traffic(const GeneratedMap& map) {
  std::vector<BlockTraffic> out;
  for (const Block& b : map.blocks) out.push_back(b.traffic);
  return out;
}

const Road* find_road(const GeneratedMap& map, const std::string& edge_id) {
  const bool backward = !edge_id.empty() && edge_id[0] == '-';
  const std::string id = backward ? edge_id.substr(1) : edge_id;
  for (const Road& r : map.roads) {
    if (r.id == id && (!backward || r.backward_lanes > 0)) return &r;
  }
  return nullptr;
}

}  // namespace lidarad::networks
