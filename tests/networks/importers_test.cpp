// Tests of the importers (networks/importers.h): real netconvert on the real third-party files of
// ../shared/data (see its MANIFEST.md). Without that folder the tests skip, or fail when CI=true.
#include "networks/importers.h"

#include <gtest/gtest.h>
#include <tinyxml2.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/action.h"
#include "cosim/driving_env.h"
#include "core/error.h"

namespace lidarad::networks {
namespace {

namespace fs = std::filesystem;

const fs::path kDataDir = LIDARAD_SHARED_DATA_DIR;
const fs::path kOsm = kDataDir / "osm" / "monaco_place_darmes_roundabout.osm";
const fs::path kXodr = kDataDir / "opendrive" / "smarts_od_newmarket.xodr";
const fs::path kPkl = kDataDir / "scenarionet" / "sd_waymo_v1.2_eb4b91b10ca94ff2.pkl";

#define REQUIRE_SHARED_DATA()                                                             \
  do {                                                                                    \
    if (!fs::is_directory(kDataDir)) {                                                    \
      const char* ci = std::getenv("CI");                                                 \
      if (ci != nullptr && std::string(ci) == "true") {                                   \
        FAIL() << "shared test data folder missing: " << kDataDir;                        \
      }                                                                                   \
      GTEST_SKIP() << "shared test data folder missing (" << kDataDir                     \
                   << "); the importer tests need ../shared/data";                        \
    }                                                                                     \
  } while (0)

/// A fresh folder per test, removed afterwards.
class ImportersTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("lidarad_importers_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    options_.out_dir = (dir_ / "out").string();
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Runs a Python snippet (numpy + pickle) with /usr/bin/python3; SRC and DST are bound to the
  /// real pickle and `dst` inside the temp folder.
  fs::path python_pickle(const std::string& name, const std::string& body) {
    const fs::path dst = dir_ / name;
    const fs::path script = dir_ / (name + ".py");
    std::ofstream(script) << "import pickle, numpy as np\nSRC = " << '"' << kPkl.string() << '"'
                          << "\nDST = " << '"' << dst.string() << '"' << "\n" << body << "\n";
    const std::string cmd = "/usr/bin/python3 " + script.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return dst;
  }

  fs::path dir_;
  ImportOptions options_;
};

/// Imports with default options that several tests read (never modify), done once per process
/// into a folder removed at the end.
class SharedImports : public ::testing::Environment {
 public:
  static const ImportResult& osm() {
    return get(osm_, [] { return import_osm(kOsm.string(), options()); });
  }
  static const ImportResult& waymo() {
    return get(waymo_, [] { return import_scenarionet(kPkl.string(), options()).at(0); });
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir(), ec);
  }

 private:
  static fs::path dir() {
    return fs::temp_directory_path() / ("lidarad_importers_shared_" + std::to_string(::getpid()));
  }
  static ImportOptions options() {
    ImportOptions o;
    o.out_dir = dir().string();
    return o;
  }
  template <typename F>
  static const ImportResult& get(std::unique_ptr<ImportResult>& slot, F&& make) {
    if (!slot) slot = std::make_unique<ImportResult>(make());
    return *slot;
  }
  static inline std::unique_ptr<ImportResult> osm_;
  static inline std::unique_ptr<ImportResult> waymo_;
};

[[maybe_unused]] ::testing::Environment* const kSharedImports =
    ::testing::AddGlobalTestEnvironment(new SharedImports);

using Polyline = std::vector<std::pair<double, double>>;

Polyline parse_shape(const char* text) {
  Polyline line;
  std::istringstream in(text ? text : "");
  for (std::string pt; in >> pt;) {
    const auto c = pt.find(',');
    line.push_back({std::stod(pt.substr(0, c)), std::stod(pt.substr(c + 1))});
  }
  return line;
}

double distance_to(const Polyline& l, double x, double y) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < l.size(); ++i) {
    const double ax = l[i].first, ay = l[i].second;
    const double bx = l[i + 1].first - ax, by = l[i + 1].second - ay;
    const double len2 = bx * bx + by * by;
    const double t = len2 > 0 ? std::clamp(((x - ax) * bx + (y - ay) * by) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(x - ax - t * bx, y - ay - t * by));
  }
  return best;
}

/// The net as the tests see it, read independently of the importer.
struct NetView {
  std::set<std::string> edges;                          // non-internal edge ids
  std::map<std::string, double> widths;                 // lane 0 width of each edge, m
  std::set<std::pair<std::string, std::string>> links;  // edge-to-edge connections
  std::vector<Polyline> lanes;                          // every lane, internal ones included
  int roundabouts = 0;
  std::string proj;
};

NetView read_net(const std::string& path) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(path.c_str()), tinyxml2::XML_SUCCESS) << path;
  NetView v;
  const auto* net = doc.FirstChildElement("net");
  if (net == nullptr) return v;
  if (const auto* loc = net->FirstChildElement("location")) {
    v.proj = loc->Attribute("projParameter") ? loc->Attribute("projParameter") : "";
  }
  for (const auto* e = net->FirstChildElement("edge"); e; e = e->NextSiblingElement("edge")) {
    if (e->Attribute("function") == nullptr) {
      v.edges.insert(e->Attribute("id"));
      if (const auto* l = e->FirstChildElement("lane")) {
        v.widths[e->Attribute("id")] = l->DoubleAttribute("width", 3.2);
      }
    }
    for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      v.lanes.push_back(parse_shape(l->Attribute("shape")));
    }
  }
  for (const auto* c = net->FirstChildElement("connection"); c;
       c = c->NextSiblingElement("connection")) {
    v.links.insert({c->Attribute("from"), c->Attribute("to")});
  }
  for (const auto* r = net->FirstChildElement("roundabout"); r;
       r = r->NextSiblingElement("roundabout")) {
    ++v.roundabouts;
  }
  return v;
}

void expect_route_connects(const NetView& net, const std::vector<std::string>& route) {
  ASSERT_FALSE(route.empty());
  for (const auto& e : route) EXPECT_TRUE(net.edges.count(e)) << "route edge " << e;
  for (std::size_t i = 0; i + 1 < route.size(); ++i) {
    EXPECT_TRUE(net.links.count({route[i], route[i + 1]}))
        << "route edges " << route[i] << " -> " << route[i + 1] << " are not connected";
  }
}

/// Drives one car along the route in SUMO (LIDARAD_SUMO_BINARY) and returns its tripinfo
/// routeLength (m), or -1 when it did not arrive.
double sumo_route_length(const std::string& net_file, const std::vector<std::string>& route,
                         const fs::path& dir) {
  const fs::path rou = dir / "check.rou.xml";
  const fs::path trip = dir / "check.tripinfo.xml";
  std::string edges;
  for (const auto& e : route) edges += (edges.empty() ? "" : " ") + e;
  std::ofstream(rou) << "<routes><vehicle id=\"car\" depart=\"0\"><route edges=\"" << edges
                     << "\"/></vehicle></routes>\n";
  const std::string cmd = std::string(LIDARAD_SUMO_BINARY) + " --xml-validation never -n " +
                          net_file + " -r " + rou.string() + " --tripinfo-output " +
                          trip.string() + " --end 3600 --no-step-log > " +
                          (dir / "sumo.log").string() + " 2>&1";
  if (std::system(cmd.c_str()) != 0) return -1.0;
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(trip.string().c_str()) != tinyxml2::XML_SUCCESS) return -1.0;
  const auto* info = doc.FirstChildElement("tripinfos");
  info = info ? info->FirstChildElement("tripinfo") : nullptr;
  return info ? info->DoubleAttribute("routeLength", -1.0) : -1.0;
}

std::vector<std::string> yaml_route(const YAML::Node& y) {
  return y["route"]["edges"].as<std::vector<std::string>>();
}

template <typename F>
std::string error_message(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected lidarad::InputError";
  return {};
}

TEST_F(ImportersTest, OsmMonacoHasBothRoundaboutsAndAConnectedRoute) {
  REQUIRE_SHARED_DATA();
  const ImportResult& r = SharedImports::osm();
  EXPECT_EQ(r.name, "monaco_place_darmes_roundabout");
  // Passenger roads only, joined junctions and removed geometry nodes: fewer than the 133 edges
  // of a plain import.
  EXPECT_GE(r.num_edges, 30);
  EXPECT_LE(r.num_edges, 133);
  EXPECT_GE(r.num_junctions, 20);
  EXPECT_LE(r.num_junctions, 110);
  EXPECT_EQ(r.num_roundabouts, 2);
  const NetView net = read_net(r.net_file);
  EXPECT_EQ(net.roundabouts, 2);
  EXPECT_EQ(static_cast<int>(net.edges.size()), r.num_edges);
  expect_route_connects(net, r.route_edges);
  // The longest route that fits the 1000-step horizon at planning_speed_mps (4 m/s).
  EXPECT_GT(r.route_length_m, 300.0);
  EXPECT_LE(r.route_length_m, 1000 * 0.1 * 4.0);
  // SUMO drives it to the end (its routeLength counts junction lanes slightly differently).
  EXPECT_NEAR(sumo_route_length(r.net_file, r.route_edges, dir_), r.route_length_m,
              0.05 * r.route_length_m);
  const YAML::Node y = YAML::LoadFile(r.scenario_file);
  EXPECT_EQ(y["name"].as<std::string>(), r.name);
  EXPECT_EQ(fs::path(r.scenario_file).parent_path() / y["map"]["net"].as<std::string>(),
            fs::path(r.net_file));
  EXPECT_EQ(yaml_route(y), r.route_edges);
}

TEST_F(ImportersTest, OsmUserRouteIsShortestPathAndBadEdgesAreRejected) {
  REQUIRE_SHARED_DATA();
  const ImportResult& automatic = SharedImports::osm();
  ImportOptions o = options_;
  o.from_edge = automatic.route_edges.front();
  o.to_edge = automatic.route_edges.back();
  const ImportResult user = import_osm(kOsm.string(), o);
  EXPECT_EQ(user.route_edges, automatic.route_edges);  // the longest route is a shortest path
  EXPECT_NEAR(user.route_length_m, automatic.route_length_m, 1e-6);

  o.to_edge = "no_such_edge";
  EXPECT_NE(error_message([&] { import_osm(kOsm.string(), o); }).find("no_such_edge"),
            std::string::npos);
  o.to_edge.clear();
  EXPECT_THROW(import_osm(kOsm.string(), o), InputError);  // from without to
}

TEST_F(ImportersTest, OsmMissingAndBrokenFiles) {
  const std::string missing = (dir_ / "missing.osm").string();
  EXPECT_NE(error_message([&] { import_osm(missing, options_); }).find(missing),
            std::string::npos);
  // a truncated file is the user's input error, named with its line, before netconvert runs
  const fs::path broken = dir_ / "broken.osm";
  std::ofstream(broken) << "<?xml version=\"1.0\"?>\n<osm version=\"0.6\">\n<node id=\"1\" lat=";
  try {
    import_osm(broken.string(), options_);
    FAIL() << "expected lidarad::InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(broken.string() + ":3: not a well-formed OpenStreetMap file"), std::string::npos) << msg;
  }
  const fs::path empty = dir_ / "empty.xodr";
  std::ofstream(empty).flush();
  EXPECT_NE(error_message([&] { import_opendrive(empty.string(), options_); }).find("empty OpenDRIVE file"),
            std::string::npos);
}

TEST_F(ImportersTest, OpenDriveNewmarketImportsWithLocalCoordinates) {
  REQUIRE_SHARED_DATA();
  const ImportResult r = import_opendrive(kXodr.string(), options_);
  EXPECT_GE(r.num_edges, 100);
  EXPECT_LE(r.num_edges, 400);
  EXPECT_GE(r.num_junctions, 30);
  EXPECT_LE(r.num_junctions, 300);
  const NetView net = read_net(r.net_file);
  EXPECT_EQ(net.proj, "!");  // the file's (wrong) geoReference is not used
  expect_route_connects(net, r.route_edges);
  EXPECT_GT(r.route_length_m, 300.0);
  EXPECT_LE(r.route_length_m, 1000 * 0.1 * 4.0);
  EXPECT_NEAR(sumo_route_length(r.net_file, r.route_edges, dir_), r.route_length_m,
              0.05 * r.route_length_m);
  EXPECT_EQ(yaml_route(YAML::LoadFile(r.scenario_file)), r.route_edges);
}

/// Largest heading change at one vertex of any normal lane of the net, degrees.
double sharpest_vertex_turn_deg(const std::string& net_file) {
  tinyxml2::XMLDocument doc;
  EXPECT_EQ(doc.LoadFile(net_file.c_str()), tinyxml2::XML_SUCCESS) << net_file;
  double worst = 0.0;
  const auto* net = doc.FirstChildElement("net");
  for (const auto* e = net ? net->FirstChildElement("edge") : nullptr; e;
       e = e->NextSiblingElement("edge")) {
    if (e->Attribute("function") != nullptr) continue;
    for (const auto* l = e->FirstChildElement("lane"); l; l = l->NextSiblingElement("lane")) {
      const Polyline p = parse_shape(l->Attribute("shape"));
      for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        const double h0 = std::atan2(p[i].second - p[i - 1].second, p[i].first - p[i - 1].first);
        const double h1 = std::atan2(p[i + 1].second - p[i].second, p[i + 1].first - p[i].first);
        worst = std::max(worst, std::fabs(std::remainder(h1 - h0, 2.0 * M_PI)) * 180.0 / M_PI);
      }
    }
  }
  return worst;
}

TEST_F(ImportersTest, OsmPolylineKinksBecomeArcs) {
  REQUIRE_SHARED_DATA();
  // Monaco's OSM ways turn by up to 117 deg at single vertices; netconvert keeps them.
  ImportOptions raw = options_;
  raw.name = "raw";
  raw.smooth_min_turn_deg = 0.0;
  const ImportResult unsmoothed = import_osm(kOsm.string(), raw);
  EXPECT_EQ(unsmoothed.smoothed_vertices, 0);
  EXPECT_GT(sharpest_vertex_turn_deg(unsmoothed.net_file), 60.0);
  // Smoothed: every turn is an arc sampled every 5 deg (lane offsets of an arc add a little).
  const ImportResult& r = SharedImports::osm();
  EXPECT_GT(r.smoothed_vertices, 50);
  EXPECT_LT(sharpest_vertex_turn_deg(r.net_file), 7.0);
  // The arcs keep the edges' ends: the same edges, junctions and connections.
  EXPECT_EQ(read_net(r.net_file).links, read_net(unsmoothed.net_file).links);
  EXPECT_EQ(r.num_junctions, unsmoothed.num_junctions);
}

TEST_F(ImportersTest, RouteFitsTheHorizonOrTheHorizonTheRoute) {
  REQUIRE_SHARED_DATA();
  ImportOptions o = options_;
  o.horizon_steps = 300;  // 30 s: 120 m at 4 m/s
  const ImportResult fit = import_osm(kOsm.string(), o);
  EXPECT_GT(fit.route_length_m, 60.0);
  EXPECT_LE(fit.route_length_m, 120.0);
  EXPECT_EQ(fit.horizon_steps, 300);
  EXPECT_EQ(YAML::LoadFile(fit.scenario_file)["task"]["horizon"].as<int>(), 300);

  o.route_fit = RouteFit::kHorizonFromRoute;
  o.name = "from_route";
  const ImportResult longest = import_osm(kOsm.string(), o);
  EXPECT_GT(longest.route_length_m, 400.0);  // the longest drivable route of the net (706 m)
  const double spawn = YAML::LoadFile(longest.scenario_file)["ego"]["spawn_position"].as<double>();
  const int needed = static_cast<int>(std::ceil((longest.route_length_m - spawn) / 4.0 / 0.1));
  EXPECT_EQ(longest.horizon_steps, needed);
  EXPECT_EQ(YAML::LoadFile(longest.scenario_file)["task"]["horizon"].as<int>(), needed);

  o.planning_speed_mps = 0.0;
  EXPECT_NE(error_message([&] { import_osm(kOsm.string(), o); }).find("planning_speed_mps"),
            std::string::npos);
}

TEST_F(ImportersTest, OpenDriveLeftHandRuleGivesALeftHandNet) {
  REQUIRE_SHARED_DATA();
  // Newmarket with every road marked rule="LHT" (OpenDRIVE 1.5's traffic rule).
  std::ifstream in(kXodr);
  std::stringstream text;
  text << in.rdbuf();
  std::string xodr = text.str();
  int marked = 0;
  for (std::size_t at = xodr.find("<road "); at != std::string::npos;
       at = xodr.find("<road ", at + 1)) {
    xodr.insert(at + 6, "rule=\"LHT\" ");
    ++marked;
  }
  ASSERT_GT(marked, 100);
  const fs::path lht = dir_ / "newmarket_lht.xodr";
  std::ofstream(lht) << xodr;
  const ImportResult r = import_opendrive(lht.string(), options_);
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.find("left-hand traffic") != std::string::npos;
  }));
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.LoadFile(r.net_file.c_str()), tinyxml2::XML_SUCCESS);
  EXPECT_TRUE(doc.FirstChildElement("net")->BoolAttribute("lefthand", false));
  expect_route_connects(read_net(r.net_file), r.route_edges);
  // The unmarked file stays right-hand.
  ImportOptions o = options_;
  o.name = "rht";
  tinyxml2::XMLDocument rht;
  ASSERT_EQ(rht.LoadFile(import_opendrive(kXodr.string(), o).net_file.c_str()),
            tinyxml2::XML_SUCCESS);
  EXPECT_FALSE(rht.FirstChildElement("net")->BoolAttribute("lefthand", false));
}

TEST_F(ImportersTest, ScenarioNetWaymoBuildsNetTracksAndReplayScenario) {
  REQUIRE_SHARED_DATA();
  const ImportResult& r = SharedImports::waymo();
  EXPECT_GE(r.num_edges, 90);  // 107 lanes, 5 of them single points
  EXPECT_LE(r.num_edges, 107);
  EXPECT_GT(r.num_connections, 50);

  const TrackLog log = load_track_log(r.tracks_file);
  EXPECT_EQ(log.num_steps, 199);
  EXPECT_NEAR(log.dt, 0.1, 1e-3);
  EXPECT_EQ(log.sdc_id, "51");
  EXPECT_EQ(log.tracks.size(), 45u);
  EXPECT_TRUE(std::all_of(log.tracks.begin(), log.tracks.end(),
                          [](const Track& t) { return t.type == "VEHICLE"; }));
  const Track& sdc = log.sdc();
  ASSERT_TRUE(sdc.valid[0]);
  // With --offset.disable-normalization the net frame is the log's frame.
  EXPECT_NEAR(sdc.x[0], 8312.637, 1e-3);
  EXPECT_NEAR(sdc.y[0], 8904.899, 1e-3);
  EXPECT_NEAR(sdc.heading[0], -1.6152, 1e-3);

  // The SDC drives on the imported lanes: share of its valid positions within 3 m of a lane
  // centre line (measured: 100 %, largest distance 0.19 m).
  const NetView net = read_net(r.net_file);
  int valid = 0, near = 0;
  for (int k = 0; k < log.num_steps; ++k) {
    if (!sdc.valid[k]) continue;
    ++valid;
    double d = std::numeric_limits<double>::infinity();
    for (const auto& lane : net.lanes) d = std::min(d, distance_to(lane, sdc.x[k], sdc.y[k]));
    near += d <= 3.0;
  }
  ASSERT_GT(valid, 0);
  EXPECT_GE(static_cast<double>(near) / valid, 0.9) << near << " of " << valid;

  expect_route_connects(net, r.route_edges);
  EXPECT_NEAR(sumo_route_length(r.net_file, r.route_edges, dir_), r.route_length_m,
              0.05 * r.route_length_m);
  const YAML::Node y = YAML::LoadFile(r.scenario_file);
  EXPECT_EQ(yaml_route(y), r.route_edges);
  EXPECT_EQ(fs::path(r.scenario_file).parent_path() / y["traffic"]["replay"].as<std::string>(),
            fs::path(r.tracks_file));
  EXPECT_FALSE(y["traffic"]["reactive"].as<bool>());
  EXPECT_EQ(y["task"]["success"].as<std::string>(), "route_completion");
  EXPECT_NEAR(y["task"]["success_route_completion"].as<double>(), 0.95, 1e-9);
  EXPECT_EQ(y["task"]["out_of_road"].as<std::string>(), "lateral_from_path");
  EXPECT_NEAR(y["task"]["max_lateral_dist"].as<double>(), 4.0, 1e-9);
  EXPECT_EQ(y["task"]["horizon"].as<int>(), 199);
  EXPECT_NEAR(y["ego"]["initial_speed"].as<double>(), std::hypot(sdc.vx[0], sdc.vy[0]), 1e-2);
}

TEST_F(ImportersTest, ScenarioNetUnconnectedUserRouteIsRejected) {
  REQUIRE_SHARED_DATA();
  const ImportResult& r = SharedImports::waymo();
  const NetView net = read_net(r.net_file);
  std::set<std::string> with_successor;
  for (const auto& [from, to] : net.links) with_successor.insert(from);
  std::string dead_end;
  for (const auto& e : net.edges) {
    if (!with_successor.count(e)) dead_end = e;
  }
  ASSERT_FALSE(dead_end.empty());
  const std::string other =
      *net.edges.begin() == dead_end ? *net.edges.rbegin() : *net.edges.begin();
  ImportOptions o = options_;
  o.from_edge = dead_end;
  o.to_edge = other;
  EXPECT_NE(error_message([&] { import_scenarionet(kPkl.string(), o); }).find("does not connect"),
            std::string::npos);
}

TEST_F(ImportersTest, ScenarioNetTruncatedPickleNamesTheFile) {
  REQUIRE_SHARED_DATA();
  const fs::path cut = dir_ / "truncated.pkl";
  {
    std::ifstream in(kPkl, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const std::string msg = error_message([&] { import_scenarionet(cut.string(), options_); });
  EXPECT_NE(msg.find(cut.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt or truncated pickle"), std::string::npos) << msg;
}

TEST_F(ImportersTest, ScenarioNetRejectsNonScenarioAndMissingEgo) {
  REQUIRE_SHARED_DATA();
  const fs::path no_keys = python_pickle(
      "no_keys.pkl", "pickle.dump({'id': 'x', 'tracks': {}}, open(DST, 'wb'))");
  std::string msg = error_message([&] { import_scenarionet(no_keys.string(), options_); });
  EXPECT_NE(msg.find("missing keys length, metadata, map_features"), std::string::npos) << msg;

  const fs::path no_sdc = python_pickle("no_sdc.pkl",
                                        "d = pickle.load(open(SRC, 'rb'))\n"
                                        "del d['metadata']['sdc_id']\n"
                                        "pickle.dump(d, open(DST, 'wb'))");
  msg = error_message([&] { import_scenarionet(no_sdc.string(), options_); });
  EXPECT_NE(msg.find("no ego (sdc) track"), std::string::npos) << msg;

  const fs::path bad_sdc = python_pickle("bad_sdc.pkl",
                                         "d = pickle.load(open(SRC, 'rb'))\n"
                                         "del d['tracks'][d['metadata']['sdc_id']]\n"
                                         "pickle.dump(d, open(DST, 'wb'))");
  msg = error_message([&] { import_scenarionet(bad_sdc.string(), options_); });
  EXPECT_NE(msg.find("not a key of 'tracks'"), std::string::npos) << msg;

  const std::string missing = (dir_ / "missing.pkl").string();
  msg = error_message([&] { import_scenarionet(missing, options_); });
  EXPECT_NE(msg.find(missing), std::string::npos) << msg;
}

TEST_F(ImportersTest, ScenarioNetStandingSdcIsRefused) {
  REQUIRE_SHARED_DATA();
  // The real scene with its SDC held at its first valid pose for the whole log.
  const fs::path standing = python_pickle(
      "standing.pkl",
      "d = pickle.load(open(SRC, 'rb'))\n"
      "s = d['tracks'][d['metadata']['sdc_id']]['state']\n"
      "k = int(np.argmax(s['valid']))\n"
      "s['position'][:] = s['position'][k]; s['heading'][:] = s['heading'][k]\n"
      "s['velocity'][:] = 0.0\n"
      "pickle.dump(d, open(DST, 'wb'))");
  const std::string msg = error_message([&] { import_scenarionet(standing.string(), options_); });
  EXPECT_EQ(msg.rfind(standing.string(), 0), 0u) << msg;  // names the file first
  EXPECT_NE(msg.find("moves only 0.00 m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sdc_moving_dist"), std::string::npos) << msg;
  // The real log's SDC moves 59 m.
  EXPECT_GT(SharedImports::waymo().sdc_moving_dist_m, 50.0);

  ImportOptions o = options_;
  o.min_sdc_moving_dist_m = 0.0;
  const ImportResult r = import_scenarionet(standing.string(), o)[0];
  EXPECT_DOUBLE_EQ(r.sdc_moving_dist_m, 0.0);
  // Imported anyway, its logged path is complete at the spawn: still no success before the ego
  // has driven (it stands still here).
  const cosim::ScenarioSpec spec = cosim::load_scenario_spec(r.scenario_file);
  cosim::DrivingEnv env(cosim::fixed_net_provider(spec), cosim::EnvOptions{});
  env.reset(1);
  for (int k = 0; k < 5; ++k) {
    const cosim::StepResult step = env.step(Action{-1.0, 0.0});
    EXPECT_FALSE(step.info.success) << "step " << k + 1;
    if (step.terminated || step.truncated) break;
  }
}

TEST_F(ImportersTest, ScenarioNetPickleOfMetaDriveClassesLoadsWithoutMetaDrive) {
  REQUIRE_SHARED_DATA();
  // Some ScenarioNet versions pickle MetaDrive's ScenarioDescription (a dict subclass).
  const std::string fake_module =
      "import sys, types\n"
      "for m in ('metadrive', 'metadrive.scenario', 'metadrive.scenario.scenario_description'):\n"
      "    sys.modules[m] = types.ModuleType(m)\n"
      "class ScenarioDescription(dict): pass\n"
      "ScenarioDescription.__module__ = 'metadrive.scenario.scenario_description'\n"
      "sys.modules['metadrive.scenario.scenario_description'].ScenarioDescription = "
      "ScenarioDescription\n";
  const fs::path sd = python_pickle("scenario_description.pkl",
                                    fake_module +
                                        "d = ScenarioDescription(pickle.load(open(SRC, 'rb')))\n"
                                        "pickle.dump(d, open(DST, 'wb'))");
  ImportOptions o = options_;
  o.name = "scenario_description";
  EXPECT_EQ(load_track_log(import_scenarionet(sd.string(), o)[0].tracks_file).tracks.size(), 45u);

  const fs::path other = python_pickle("other_class.pkl",
                                       fake_module +
                                           "class Other(dict): pass\n"
                                           "Other.__module__ = ScenarioDescription.__module__\n"
                                           "sys.modules[Other.__module__].Other = Other\n"
                                           "pickle.dump(Other(), open(DST, 'wb'))");
  const std::string msg = error_message([&] { import_scenarionet(other.string(), o); });
  EXPECT_NE(msg.find("metadrive.scenario.scenario_description.Other"), std::string::npos) << msg;
}

TEST_F(ImportersTest, ScenarioNetMirroredLogIsLeftHandTraffic) {
  REQUIRE_SHARED_DATA();
  // x -> -x turns the right-hand Waymo scene into a left-hand one.
  const fs::path mirrored = python_pickle(
      "mirrored.pkl",
      "d = pickle.load(open(SRC, 'rb'))\n"
      "for f in d['map_features'].values():\n"
      "    for k in ('polyline', 'polygon'):\n"
      "        if k in f: f[k] = f[k] * np.array([-1.0] + [1.0] * (f[k].shape[1] - 1), "
      "dtype=f[k].dtype)\n"
      "    if 'width' in f: f['width'] = f['width'][:, ::-1].copy()\n"
      "for t in d['tracks'].values():\n"
      "    s = t['state']\n"
      "    s['position'][:, 0] *= -1; s['velocity'][:, 0] *= -1\n"
      "    s['heading'] = (np.pi - s['heading']).astype(s['heading'].dtype)\n"
      "pickle.dump(d, open(DST, 'wb'))");
  const ImportResult r = import_scenarionet(mirrored.string(), options_)[0];
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.find("traffic side detected: left") != std::string::npos;
  }));
  const NetView net = read_net(r.net_file);
  expect_route_connects(net, r.route_edges);
  const TrackLog log = load_track_log(r.tracks_file);
  EXPECT_NEAR(log.sdc().x[0], -8312.637, 1e-3);
}

TEST_F(ImportersTest, ScenarioNetWithoutLaneTopologyConnectsByGeometry) {
  REQUIRE_SHARED_DATA();
  const fs::path bare = python_pickle("no_topology.pkl",
                                      "d = pickle.load(open(SRC, 'rb'))\n"
                                      "for f in d['map_features'].values():\n"
                                      "    f.pop('entry_lanes', None); f.pop('exit_lanes', None)\n"
                                      "pickle.dump(d, open(DST, 'wb'))");
  const ImportResult r = import_scenarionet(bare.string(), options_)[0];
  EXPECT_TRUE(std::any_of(r.notes.begin(), r.notes.end(), [](const std::string& n) {
    return n.find("no lane topology") != std::string::npos;
  }));
  // On this file the geometric rule finds exactly the log's 89 lane links.
  auto lane_links = [](const NetView& v) {
    std::set<std::pair<std::string, std::string>> out;
    for (const auto& l : v.links) {
      if (l.first[0] != ':') out.insert(l);
    }
    return out;
  };
  const NetView net = read_net(r.net_file);
  EXPECT_EQ(lane_links(net), lane_links(read_net(SharedImports::waymo().net_file)));
  EXPECT_EQ(r.num_connections, SharedImports::waymo().num_connections);
  expect_route_connects(net, r.route_edges);
  EXPECT_GE(r.route_edges.size(), 2u);  // the SDC's lane and its successor, found by geometry
}

TEST_F(ImportersTest, ScenarioNetWithoutWidthsEstimatesThemFromNeighbours) {
  REQUIRE_SHARED_DATA();
  const NetView with = read_net(SharedImports::waymo().net_file);
  const fs::path bare = python_pickle("no_width.pkl",
                                      "d = pickle.load(open(SRC, 'rb'))\n"
                                      "for f in d['map_features'].values(): f.pop('width', None)\n"
                                      "pickle.dump(d, open(DST, 'wb'))");
  ImportOptions o = options_;
  o.name = "no_width";
  o.default_lane_width_m = 3.0;
  const NetView without = read_net(import_scenarionet(bare.string(), o)[0].net_file);
  ASSERT_EQ(with.widths.size(), without.widths.size());
  std::vector<double> diff;
  int defaults = 0;
  for (const auto& [id, w] : without.widths) {
    if (std::fabs(w - 3.0) < 1e-9) {
      ++defaults;
    } else {
      diff.push_back(std::fabs(w - with.widths.at(id)));
    }
  }
  // Measured: 85 lanes estimated (80 from neighbours, 5 from road edges), median |error| 0.21 m
  // against the data's own widths; 17 lanes keep the default.
  ASSERT_GT(diff.size(), with.widths.size() / 2);
  std::nth_element(diff.begin(), diff.begin() + diff.size() / 2, diff.end());
  EXPECT_LT(diff[diff.size() / 2], 0.5);
  EXPECT_LT(defaults, static_cast<int>(with.widths.size()) / 2);
}

TEST_F(ImportersTest, ScenarioNetDatasetFolderImportsEachScenario) {
  REQUIRE_SHARED_DATA();
  const fs::path dataset = dir_ / "dataset";
  fs::create_directories(dataset / "part0");
  fs::create_symlink(kPkl, dataset / "part0" / kPkl.filename());
  python_pickle("dataset/dataset_summary.pkl",
                "pickle.dump({'" + kPkl.filename().string() + "': {'id': 'x'}}, open(DST, 'wb'))");
  python_pickle("dataset/dataset_mapping.pkl",
                "pickle.dump({'" + kPkl.filename().string() + "': 'part0'}, open(DST, 'wb'))");
  ImportOptions o = options_;
  o.name = "overpass";
  const auto results = import_scenarionet(dataset.string(), o);
  ASSERT_EQ(results.size(), 1u);
  EXPECT_EQ(results[0].name, "overpass_sd_waymo_v1_2_eb4b91b10ca94ff2");
  EXPECT_TRUE(fs::is_regular_file(results[0].scenario_file));
  EXPECT_EQ(load_track_log(results[0].tracks_file).tracks.size(), 45u);

  const fs::path plain = dir_ / "plain";  // a folder of scenario pickles, no summary
  fs::create_directories(plain);
  fs::create_symlink(kPkl, plain / "b.pkl");
  const auto plain_results = import_scenarionet(plain.string(), options_);
  ASSERT_EQ(plain_results.size(), 1u);
  EXPECT_EQ(plain_results[0].name, "b");

  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  const std::string msg = error_message([&] { import_scenarionet(empty.string(), o); });
  EXPECT_NE(msg.find("no scenario pickles"), std::string::npos) << msg;
}

TEST_F(ImportersTest, LoadTrackLogRejectsBadFiles) {
  const std::string missing = (dir_ / "none.json").string();
  EXPECT_NE(error_message([&] { load_track_log(missing); }).find(missing), std::string::npos);
  const fs::path short_track = dir_ / "short.json";
  std::ofstream(short_track)
      << R"({"dt": 0.1, "num_steps": 2, "sdc_id": "1", "tracks": [{"id": "1", "type": "VEHICLE",
      "length": 4.5, "width": 2.0, "valid": [true], "x": [0], "y": [0], "heading": [0],
      "vx": [0], "vy": [0]}]})";
  EXPECT_NE(error_message([&] { load_track_log(short_track.string()); }).find("num_steps = 2"),
            std::string::npos);
  const fs::path no_sdc = dir_ / "no_sdc.json";
  std::ofstream(no_sdc) << R"({"dt": 0.1, "num_steps": 0, "sdc_id": "7", "tracks": []})";
  EXPECT_NE(error_message([&] { load_track_log(no_sdc.string()); }).find("sdc_id '7'"),
            std::string::npos);
}

}  // namespace
}  // namespace lidarad::networks
