// Tests networks/block_generator.cpp: block vocabulary, parameters, placement, routes, and (with the
// real netconvert) the geometry of the built nets.
#include "networks/block_generator.h"

#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "networks/net_cache.h"
#include "networks/plain_xml.h"

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// A cache folder per test binary run, removed at exit.
class TempCache {
 public:
  TempCache() {
    dir_ = fs::temp_directory_path() /
           ("lidarad_block_generator_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  ~TempCache() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string path() const { return dir_.string(); }

 private:
  fs::path dir_;
};

const std::string& cache_dir() {
  static TempCache cache;
  static const std::string path = cache.path();
  return path;
}

std::vector<Vec2> parse_shape(const char* s) {
  std::vector<Vec2> pts;
  std::istringstream in(s);
  std::string tok;
  while (in >> tok) {
    const size_t comma = tok.find(',');
    pts.push_back({std::stod(tok.substr(0, comma)), std::stod(tok.substr(comma + 1))});
  }
  return pts;
}

// The lanes of the non-internal edges of a net: edge id -> lane index -> (shape, length).
struct NetLane {
  std::vector<Vec2> shape;
  double length = 0.0;
};
struct NetInfo {
  std::map<std::string, std::map<int, NetLane>> lanes;
  std::map<std::string, std::string> junction_types;
  std::vector<std::string> connection_states;  // "from|to|fromLane|toLane|state"
  std::vector<std::string> roundabout_edges;
};

NetInfo read_net(const std::string& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  NetInfo info;
  const tinyxml2::XMLElement* net = doc.FirstChildElement("net");
  for (auto* e = net->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    if (e->Attribute("function", "internal")) continue;
    for (auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      NetLane lane;
      lane.shape = parse_shape(l->Attribute("shape"));
      lane.length = l->DoubleAttribute("length");
      info.lanes[e->Attribute("id")][l->IntAttribute("index")] = lane;
    }
  }
  for (auto* j = net->FirstChildElement("junction"); j; j = j->NextSiblingElement("junction")) {
    info.junction_types[j->Attribute("id")] = j->Attribute("type");
  }
  for (auto* c = net->FirstChildElement("connection"); c; c = c->NextSiblingElement("connection")) {
    if (c->Attribute("from")[0] == ':') continue;
    info.connection_states.push_back(std::string(c->Attribute("from")) + "|" + c->Attribute("to") +
                                     "|" + c->Attribute("fromLane") + "|" +
                                     c->Attribute("toLane") + "|" + c->Attribute("state"));
  }
  for (auto* r = net->FirstChildElement("roundabout"); r; r = r->NextSiblingElement("roundabout")) {
    std::istringstream in(r->Attribute("edges"));
    std::string e;
    while (in >> e) info.roundabout_edges.push_back(e);
  }
  return info;
}

// Algebraic (Kasa) least-squares circle fit: returns {centre x, centre y, radius}.
std::array<double, 3> fit_circle(const std::vector<Vec2>& pts) {
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, sz = 0;
  const double n = static_cast<double>(pts.size());
  for (const Vec2& p : pts) {
    const double z = p.x * p.x + p.y * p.y;
    sx += p.x; sy += p.y; sxx += p.x * p.x; syy += p.y * p.y; sxy += p.x * p.y;
    sxz += p.x * z; syz += p.y * z; sz += z;
  }
  // solve [sxx sxy sx; sxy syy sy; sx sy n] [a b c]^T = [sxz syz sz]^T, x^2+y^2 = a x + b y + c
  double m[3][4] = {{sxx, sxy, sx, sxz}, {sxy, syy, sy, syz}, {sx, sy, n, sz}};
  for (int i = 0; i < 3; ++i) {
    for (int k = i + 1; k < 3; ++k) {
      const double f = m[k][i] / m[i][i];
      for (int j = i; j < 4; ++j) m[k][j] -= f * m[i][j];
    }
  }
  double sol[3];
  for (int i = 2; i >= 0; --i) {
    double v = m[i][3];
    for (int j = i + 1; j < 3; ++j) v -= m[i][j] * sol[j];
    sol[i] = v / m[i][i];
  }
  const double cx = sol[0] / 2, cy = sol[1] / 2;
  return {cx, cy, std::sqrt(sol[2] + cx * cx + cy * cy)};
}

double lane_heading_at_start(const NetLane& l) {
  return std::atan2(l.shape[1].y - l.shape[0].y, l.shape[1].x - l.shape[0].x);
}
double lane_heading_at_end(const NetLane& l) {
  const size_t n = l.shape.size();
  return std::atan2(l.shape[n - 1].y - l.shape[n - 2].y, l.shape[n - 1].x - l.shape[n - 2].x);
}
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

TEST(BlockGenerator, UnknownLetterNamesTheLetterAndTheAllowedSet) {
  try {
    generate_map("SCZX", 0);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'Z'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("position 2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("S C X T O r R y Y"), std::string::npos) << msg;
  }
  EXPECT_THROW(generate_map("I", 0), InputError);  // I is implicit
  EXPECT_THROW(generate_map(-1, 0), InputError);
  BlockGeneratorOptions bad_lanes;
  bad_lanes.lanes = 5;
  EXPECT_THROW(generate_map("S", 0, bad_lanes), InputError);
  BlockGeneratorOptions bad_probs;
  bad_probs.block_probabilities = {{'Q', 1.0}};
  EXPECT_THROW(generate_map(3, 0, bad_probs), InputError);
}

TEST(BlockGenerator, FirstBlockIsPrependedAndRouteStartsOnItsSpawnRoad) {
  const GeneratedMap map = generate_map("S", 7);
  EXPECT_EQ(map.block_string, "IS");
  ASSERT_EQ(map.blocks.size(), 2u);
  EXPECT_EQ(map.blocks[0].type, 'I');
  EXPECT_EQ(map.spawn_edge, map.route_edges.front());
  const Road* spawn = find_road(map, map.spawn_edge);
  ASSERT_NE(spawn, nullptr);
  EXPECT_NEAR(std::hypot(spawn->shape.back().x - spawn->shape.front().x,
                         spawn->shape.back().y - spawn->shape.front().y), 10.0, 1e-9);
  // I (10 + 40 m) then the straight
  EXPECT_NEAR(map.route_length_m, 50.0 + map.blocks[1].params.length_m, 1e-6);
  EXPECT_EQ(map.route_edges.size(), 3u);
  // an empty sequence is just I
  EXPECT_EQ(generate_map("", 1).block_string, "I");
}

TEST(BlockGenerator, SameSeedSameMapOtherSeedOtherMap) {
  const PlainXml a = to_plain_xml(generate_map("SCXOTrR", 11));
  const PlainXml b = to_plain_xml(generate_map("SCXOTrR", 11));
  const PlainXml c = to_plain_xml(generate_map("SCXOTrR", 12));
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.connections, b.connections);
  EXPECT_NE(a.edges, c.edges);
}

TEST(BlockGenerator, ParametersStayInMetaDriveRanges) {
  std::set<int> t_types;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    const GeneratedMap map = generate_map("SCXTOrRyY", seed);
    for (const Block& b : map.blocks) {
      const BlockParameters& p = b.params;
      switch (b.type) {
        case 'S':
          EXPECT_GE(p.length_m, 40.0); EXPECT_LE(p.length_m, 80.0);
          break;
        case 'C':
          EXPECT_GE(p.radius_m, 25.0); EXPECT_LE(p.radius_m, 60.0);
          EXPECT_GE(p.angle_deg, 45.0); EXPECT_LE(p.angle_deg, 135.0);
          EXPECT_TRUE(p.turn == 1 || p.turn == -1);
          EXPECT_GE(p.length_m, 40.0); EXPECT_LE(p.length_m, 80.0);
          break;
        case 'X': EXPECT_EQ(b.exits.size(), 3u); break;
        case 'T':
          EXPECT_EQ(b.exits.size(), 2u);
          t_types.insert(p.t_missing_arm);
          break;
        case 'O':
          EXPECT_GE(p.radius_m, 15.0); EXPECT_LE(p.radius_m, 45.0);
          EXPECT_EQ(b.exits.size(), 3u);
          break;
        case 'r': case 'R':
          EXPECT_GE(p.accel_length_m, 20.0); EXPECT_LE(p.accel_length_m, 40.0);
          EXPECT_GE(p.extension_length_m, 20.0); EXPECT_LE(p.extension_length_m, 40.0);
          break;
        case 'y': EXPECT_EQ(p.bottleneck_lanes, map.lanes - 1); break;
        case 'Y': EXPECT_EQ(p.bottleneck_lanes, map.lanes + 1); break;
        default: break;
      }
    }
  }
  EXPECT_EQ(t_types, (std::set<int>{0, 1, 2}));  // all three T orientations occur
}

TEST(BlockGenerator, RandomLaneCountAndWidthAreDrawnPerMap) {
  BlockGeneratorOptions o;
  o.random_lanes = true;
  o.random_lane_width = true;
  std::set<int> lanes;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const GeneratedMap map = generate_map("S", seed, o);
    lanes.insert(map.lanes);
    EXPECT_GE(map.lane_width_m, 3.0);
    EXPECT_LE(map.lane_width_m, 4.5);
  }
  EXPECT_EQ(lanes, (std::set<int>{2, 3}));
}

// Road surfaces as the union of flat-ended strips (half width hw) around the centre-line segments.
// True when `p` lies inside one by more than `depth` metres (at the road's two ends).
bool inside_surface(Vec2 p, const std::vector<Vec2>& shape, double hw, double depth) {
  for (size_t i = 1; i < shape.size(); ++i) {
    const Vec2 a = shape[i - 1], b = shape[i];
    const double dx = b.x - a.x, dy = b.y - a.y;
    const double len = std::hypot(dx, dy);
    const double s = ((p.x - a.x) * dx + (p.y - a.y) * dy) / len;  // along the segment, metres
    const double lateral = std::abs((p.x - a.x) * dy - (p.y - a.y) * dx) / len;
    const double lo = i == 1 ? depth : 0.0;
    const double hi = i + 1 == shape.size() ? len - depth : len;
    if (s > lo && s < hi && lateral < hw - depth) return true;
  }
  return false;
}

// Points on the surface of a road: every metre along the centre line, every metre across.
std::vector<Vec2> surface_samples(const std::vector<Vec2>& shape, double hw) {
  std::vector<Vec2> pts;
  for (size_t i = 1; i < shape.size(); ++i) {
    const Vec2 a = shape[i - 1], b = shape[i];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const Vec2 d{(b.x - a.x) / len, (b.y - a.y) / len};
    for (double s = 0.0; s <= len; s += 1.0) {
      for (double l = -hw; l <= hw; l += 1.0) {
        pts.push_back({a.x + d.x * s - d.y * l, a.y + d.y * s + d.x * l});
      }
    }
  }
  return pts;
}

double surface_half_width(const GeneratedMap& map, const Road& r) {
  return r.spread_center ? 0.5 * r.forward_lanes * map.lane_width_m
                         : std::max(r.forward_lanes, r.backward_lanes) * map.lane_width_m;
}

TEST(BlockGenerator, RoadSurfacesOfDifferentBlocksDoNotOverlap) {
  int checked_pairs = 0;
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    const GeneratedMap map = generate_map(6, seed);
    ASSERT_EQ(map.blocks.size(), 7u);
    for (const Road& a : map.roads) {
      const double ha = surface_half_width(map, a);
      const std::vector<Vec2> samples = surface_samples(a.shape, ha);
      for (const Road& b : map.roads) {
        if (a.block == b.block) continue;  // a block's own roads meet at its junctions
        const double hb = surface_half_width(map, b);
        double near = 1e300;  // cheap rejection: centre-line vertices far apart
        for (const Vec2& p : a.shape) {
          for (const Vec2& q : b.shape) near = std::min(near, std::hypot(p.x - q.x, p.y - q.y));
        }
        if (near > ha + hb + 100.0) continue;
        ++checked_pairs;
        int inside = 0;
        for (const Vec2& p : samples) inside += inside_surface(p, b.shape, hb, 1.0) ? 1 : 0;
        EXPECT_EQ(inside, 0) << "seed " << seed << " " << map.block_string << ": " << a.id
                             << " lies on " << b.id;
      }
    }
  }
  EXPECT_GT(checked_pairs, 100);
}

TEST(BlockGenerator, OverlapTestCanFail) {
  // the checker above detects a real overlap: two crossing roads
  const std::vector<Vec2> a{{0, 0}, {100, 0}};
  const std::vector<Vec2> b{{50, -50}, {50, 50}};
  int inside = 0;
  for (const Vec2& p : surface_samples(a, 7.0)) inside += inside_surface(p, b, 7.0, 1.0) ? 1 : 0;
  EXPECT_GT(inside, 0);
}

TEST(BlockGenerator, ImpossibleCompositionFailsWithAClearMessage) {
  BlockGeneratorOptions o;
  o.max_extent_m = 250.0;  // room for a few roundabouts, not for 16: retries and backtracking fail
  try {
    generate_map("OOOOOOOOOOOOOOOO", 3, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cannot place the block sequence \"OOOOOOOOOOOOOOOO\""), std::string::npos)
        << msg;
    EXPECT_NE(msg.find("max_extent 250"), std::string::npos) << msg;
    EXPECT_NE(msg.find("of 16 blocks were placed"), std::string::npos) << msg;
  }
  // the same sequence fits without the extent limit
  EXPECT_EQ(generate_map("OOOOOOOOOOOOOOOO", 3).blocks.size(), 17u);
  // wide roads and consecutive ramps are placeable
  BlockGeneratorOptions wide;
  wide.lane_width_m = 4.5;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    EXPECT_EQ(generate_map("RrXTORr", seed, wide).block_string, "IRrXTORr");
  }
  // a long sequence without an extent limit is still placed (retries and backtracking)
  const GeneratedMap long_map = generate_map("CCCCCCCCCCCC", 5);
  EXPECT_EQ(long_map.block_string, "ICCCCCCCCCCCC");
}

TEST(BlockGenerator, RandomMapsCoverTheDistributionAndEveryRouteConnects) {
  // 50 seeds of a 3-block random map (MetaDrive's default map=3), each built with netconvert.
  std::map<char, int> seen;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const GeneratedMap map = generate_map(3, seed);
    ASSERT_EQ(map.block_string.size(), 4u);
    for (char c : map.block_string.substr(1)) ++seen[c];
    const NetBuildResult net = build_net(map, cache_dir());  // checks the route on a miss
    EXPECT_TRUE(route_connects(net.net_path, map.route_edges))
        << "seed " << seed << " " << map.block_string;
  }
  for (const auto& [letter, p] : metadrive_v2_block_probabilities()) {
    EXPECT_GT(seen[letter], 0) << "block " << letter << " never drawn in 50 maps";
  }
  EXPECT_EQ(seen.count('y') + seen.count('Y'), 0u);  // probability 0 in v2
}

TEST(BlockGenerator, NetGeometryMatchesStraightCurveAndRoundaboutParameters) {
  BlockGeneratorOptions o;
  o.lanes = 2;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const GeneratedMap map = generate_map("SCO", seed, o);
    const NetInfo net = read_net(build_net(map, cache_dir()).net_path);
    const double w = map.lane_width_m;
    const int n = map.lanes;
    // straight: lane length = drawn length (netconvert trims ~0.15 m at the curve's junction)
    const BlockParameters& s = map.blocks[1].params;
    for (const auto& [index, lane] : net.lanes.at("S1_road")) {
      EXPECT_NEAR(lane.length, s.length_m, 0.3) << "lane " << index;
    }
    // curve: the arc lanes are circles of radius R +- offset of the lane from the centre line
    const BlockParameters& c = map.blocks[2].params;
    for (const auto& [k, lane] : net.lanes.at("C2_arc")) {
      const double offset = (n - k - 0.5) * w;  // lanes lie right of the centre line
      const double expected = c.radius_m + c.turn * offset;
      EXPECT_NEAR(fit_circle(lane.shape)[2], expected, 0.05 * w + 0.002 * expected)
          << "seed " << seed << " lane " << k;
    }
    // curve angle: heading change from the lane before the block to the lane after the arc
    const double turned = wrap(lane_heading_at_start(net.lanes.at("C2_straight").at(0)) -
                               lane_heading_at_end(net.lanes.at("S1_road").at(0)));
    EXPECT_NEAR(turned * 180.0 / kPi, c.turn * c.angle_deg, 0.5) << "seed " << seed;
    // roundabout: ring lanes are concentric circles; the inner edge is at the drawn radius
    const BlockParameters& r = map.blocks[3].params;
    std::vector<Vec2> inner;
    for (int q = 0; q < 4; ++q) {
      const auto& lane = net.lanes.at("O3_ring" + std::to_string(q)).at(n - 1);
      inner.insert(inner.end(), lane.shape.begin(), lane.shape.end());
    }
    EXPECT_NEAR(fit_circle(inner)[2] - 0.5 * w, r.radius_m, 0.1) << "seed " << seed;
  }
}

TEST(BlockGenerator, RoundaboutEntriesYieldAndRampsUseTheRightmostLane) {
  const GeneratedMap map = generate_map("OrR", 4);
  const NetInfo net = read_net(build_net(map, cache_dir()).net_path);
  EXPECT_EQ(net.roundabout_edges,
            (std::vector<std::string>{"O1_ring0", "O1_ring1", "O1_ring2", "O1_ring3"}));
  int entry_states = 0;
  for (const std::string& c : net.connection_states) {
    if (c.rfind("O1_entry|O1_ring0|", 0) == 0) {
      ++entry_states;
      EXPECT_EQ(c.back(), 'm') << c;  // minor link: entering traffic yields
    }
    if (c.rfind("O1_ring3|O1_ring0|", 0) == 0) {
      EXPECT_EQ(c.back(), 'M') << c;  // ring traffic has the right of way
    }
  }
  EXPECT_GT(entry_states, 0);
  std::set<std::string> from_ramp, into_off_ramp;
  for (const std::string& c : net.connection_states) {
    const std::string key = c.substr(0, c.rfind('|'));
    if (c.rfind("r2_ramp|", 0) == 0) from_ramp.insert(key);
    if (c.find("|R3_ramp|") != std::string::npos) into_off_ramp.insert(key);
  }
  EXPECT_EQ(from_ramp, (std::set<std::string>{"r2_ramp|r2_accel|0|0"}));
  EXPECT_EQ(into_off_ramp, (std::set<std::string>{"R3_decel|R3_ramp|0|0"}));
}

// The state letters of the connections from `from` to `to` ("M" major, "m" minor, ...).
std::string states(const NetInfo& net, const std::string& from, const std::string& to) {
  std::string out;
  for (const std::string& c : net.connection_states) {
    if (c.rfind(from + "|" + to + "|", 0) == 0) out += c.back();
  }
  return out;
}

TEST(BlockGenerator, IntersectionThroughRoadHasPriority) {
  // X: entry + straight arm are the major road, the side arms yield
  const NetInfo x = read_net(build_net(generate_map("X", 0), cache_dir()).net_path);
  EXPECT_EQ(states(x, "X1_in", "X1_straight"), "MMM");
  EXPECT_EQ(states(x, "-X1_straight", "-X1_in"), "MMM");
  EXPECT_EQ(states(x, "-X1_right", "X1_left"), "mmm");
  // T without a straight arm: left + right arms are the major road, the entry yields
  std::uint64_t seed = 0;
  while (generate_map("T", seed).blocks[1].params.t_missing_arm != 1) ++seed;
  const NetInfo t = read_net(build_net(generate_map("T", seed), cache_dir()).net_path);
  EXPECT_EQ(states(t, "-T1_right", "T1_left"), "MMM");
  for (const char s : states(t, "T1_in", "T1_left") + states(t, "T1_in", "T1_right")) {
    EXPECT_EQ(s, 'm');
  }
}

// The lane pairs "fromLane|toLane" of the connections from `from` to `to`.
std::set<std::string> lane_pairs(const NetInfo& net, const std::string& from, const std::string& to) {
  std::set<std::string> out;
  const std::string prefix = from + "|" + to + "|";
  for (const std::string& c : net.connection_states) {
    if (c.rfind(prefix, 0) == 0) out.insert(c.substr(prefix.size(), c.rfind('|') - prefix.size()));
  }
  return out;
}

TEST(BlockGenerator, EveryLaneOfAnIntersectionOrRoundaboutEntryMayTurn) {
  // MetaDrive's X/T/O blocks build every turn with all the lanes of the road before it
  const std::set<std::string> all{"0|0", "1|1", "2|2"};
  const NetInfo x = read_net(build_net(generate_map("X", 0), cache_dir()).net_path);
  for (const std::string from : {"X1_in", "-X1_right", "-X1_straight", "-X1_left"}) {
    for (const std::string to : {"-X1_in", "X1_right", "X1_straight", "X1_left"}) {
      if (from == "-" + to || to == "-" + from) continue;  // no U-turns
      EXPECT_EQ(lane_pairs(x, from, to), all) << from << " -> " << to;
    }
  }
  // T: each of the three orientations (missing right, straight, left arm)
  for (int missing = 0; missing < 3; ++missing) {
    std::uint64_t seed = 0;
    while (generate_map("T", seed).blocks[1].params.t_missing_arm != missing) ++seed;
    const NetInfo t = read_net(build_net(generate_map("T", seed), cache_dir()).net_path);
    std::vector<std::string> arms{"T1_in"};
    for (const char* a : {"T1_right", "T1_straight", "T1_left"}) {
      if (t.lanes.count(a)) arms.push_back(a);
    }
    ASSERT_EQ(arms.size(), 3u);
    for (size_t i = 0; i < arms.size(); ++i) {
      for (size_t j = 0; j < arms.size(); ++j) {
        if (i == j) continue;
        const std::string from = i == 0 ? arms[0] : "-" + arms[i];
        const std::string to = j == 0 ? "-" + arms[0] : arms[j];
        EXPECT_EQ(lane_pairs(t, from, to), all) << "missing " << missing << ": " << from << " -> " << to;
      }
    }
  }
  // O: every entry lane enters the ring; every ring lane goes on or leaves
  const NetInfo o = read_net(build_net(generate_map("O", 0), cache_dir()).net_path);
  EXPECT_EQ(lane_pairs(o, "O1_entry", "O1_ring0"), all);
  EXPECT_EQ(lane_pairs(o, "-O1_arm2", "O1_ring2"), all);
  EXPECT_EQ(lane_pairs(o, "O1_ring0", "O1_ring1"), all);
  EXPECT_EQ(lane_pairs(o, "O1_ring0", "O1_arm1"), all);
  EXPECT_EQ(lane_pairs(o, "O1_ring3", "-O1_entry"), all);
  // the connections are in the plain XML, so they are part of the net cache key
  EXPECT_NE(to_plain_xml(generate_map("X", 0)).connections.find(
                "from=\"X1_in\" to=\"X1_left\" fromLane=\"0\" toLane=\"0\""),
            std::string::npos);
}

TEST(BlockGenerator, TrafficLightsOptionMakesSignalisedIntersections) {
  BlockGeneratorOptions o;
  o.traffic_lights = true;
  const GeneratedMap map = generate_map("XT", 0, o);
  const NetInfo net = read_net(build_net(map, cache_dir()).net_path);
  EXPECT_EQ(net.junction_types.at("X1_junction"), "traffic_light");
  EXPECT_EQ(net.junction_types.at("T2_junction"), "traffic_light");
  const GeneratedMap plain = generate_map("XT", 0);
  const NetInfo plain_net = read_net(build_net(plain, cache_dir()).net_path);
  EXPECT_EQ(plain_net.junction_types.at("X1_junction"), "priority");
}

}  // namespace
}  // namespace lidarad::networks
