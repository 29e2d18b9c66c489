// Internal to the importers (networks/import_*.cpp, networks/importers.cpp): what their stages
// share. 2-D geometry, names and files, the process runner and netconvert, the reader of the
// produced SUMO net and routes over it. Not a public header: lidarad::networks::detail.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>
#include <tinyxml2.h>

#include "core/error.h"
#include "networks/importers.h"

namespace lidarad::networks::detail {

namespace fs = std::filesystem;
using Json = nlohmann::json;

inline constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// Small geometry helpers (net frame, metres).

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double norm(Vec2 a) { return std::hypot(a.x, a.y); }
using Polyline = std::vector<Vec2>;

/// Closest point of a polyline to p: distance (m), arc length of the foot point from the
/// polyline's start (m) and the heading of that segment (rad CCW from +x).
struct Projection {
  double distance = std::numeric_limits<double>::infinity();
  double s = 0.0;
  double heading = 0.0;
};

Projection project(const Polyline& line, Vec2 p);

double polyline_length(const Polyline& line);

/// Absolute difference of two headings, wrapped into [0, pi].
double heading_difference(double a, double b);

/// Douglas-Peucker simplification with tolerance tol (m); keeps both ends.
Polyline simplify(const Polyline& in, double tol);

/// Replaces every interior vertex that turns by more than min_turn (rad) with a circular arc
/// tangent to both of its segments. Each arc uses the whole of an end segment and half of a
/// segment it shares with another arc, so the arcs never overlap and the ends (and their
/// headings) stay where they are. Arcs are sampled every 5 deg at most. *replaced counts the
/// vertices that became arcs.
Polyline fillet_corners(const Polyline& in, double min_turn, int* replaced);

inline constexpr double kBendWindow = 4.0;  // m of path over which a heading change counts as a bend

/// The sharpest bend of pieces driven one after the other (their headings, not their positions,
/// are joined): the largest heading change across kBendWindow metres of path, over kBendWindow
/// (1/m), for windows centred between s_from and s_to (m along the joined pieces).
double max_curvature(const std::vector<const Polyline*>& pieces, double s_from, double s_to);


// ---------------------------------------------------------------------------------------------
// Files, names, processes.

std::string sanitize_name(const std::string& raw);

void check_name(const std::string& name);

void check_input_file(const std::string& path, const std::string& what);

/// Checks that `path` (a `what` file handed to netconvert: "OpenStreetMap", "OpenDRIVE") is
/// well-formed XML whose root element is `root`, so that a truncated, empty or garbage file is the
/// user's input error (InputError "file:line: ...", exit 2) before netconvert runs, not a
/// netconvert failure (BackendError, exit 3).
void check_xml_input(const std::string& path, const std::string& what, const char* root);

void check_common_options(const ImportOptions& o);

void make_out_dir(const std::string& dir);

/// The import's output folder (ImportOptions.out_dir), created when missing. Destroyed before
/// commit() (the import threw), it removes every entry the import added to the folder (with
/// keep_intermediate, the <name>.import folders stay), and the folder itself when the import
/// created it and it is empty then: a refused input leaves nothing behind. Entries that were there
/// before are kept.
class OutputFolder {
 public:
  explicit OutputFolder(const ImportOptions& options);
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;
  void commit() { committed_ = true; }

 private:
  fs::path dir_;
  bool keep_intermediate_ = false;
  bool created_ = false;
  bool committed_ = false;
  std::vector<fs::path> before_;
};

std::string read_text(const fs::path& path);

void write_text(const fs::path& path, const std::string& text);

/// The folder for intermediate files: a fresh temporary folder removed on destruction, or
/// <out_dir>/<name>.import when the options keep them.
class WorkDir {
 public:
  WorkDir(const ImportOptions& options, const std::string& name) {
    if (options.keep_intermediate) {
      path_ = fs::path(options.out_dir) / (name + ".import");
      fs::create_directories(path_);
      return;
    }
    std::string templ = (fs::temp_directory_path() / "lidarad_import_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) {
      throw BackendError("cannot create a temporary folder under " +
                         fs::temp_directory_path().string() + ": " + std::strerror(errno));
    }
    path_ = templ;
    remove_ = true;
  }
  ~WorkDir() {
    if (remove_) {
      std::error_code ec;
      fs::remove_all(path_, ec);
    }
  }
  WorkDir(const WorkDir&) = delete;
  WorkDir& operator=(const WorkDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool remove_ = false;
};

struct ProcessResult {
  int exit_code = -1;      ///< the program's exit status; -1 when it could not be started
  std::string output;      ///< stdout and stderr together
  std::string start_error; ///< why it could not be started
};

/// SUMO_HOME for netconvert (it needs the type maps and XSDs): the environment's, else the
/// share/sumo folder next to the netconvert binary.
std::string sumo_home();

/// Runs argv[0] (searched on PATH) with stdout and stderr going to log_file.
ProcessResult run_process(const std::vector<std::string>& argv, const fs::path& log_file);

std::vector<std::string> split_lines(const std::string& text);

/// Runs netconvert; returns the number of "Warning:" lines. Throws BackendError with netconvert's
/// own error lines when it fails.
int run_netconvert(std::vector<std::string> args, const std::string& input,
                   const fs::path& log_file);

std::string yaml_quote(const std::string& s);

// The scenario library's 20 held-out evaluation seeds (scenarios/*.yaml).
inline const char* const kEvalSeedsYaml =
    "seeds:\n  eval: [10000, 10001, 10002, 10003, 10004, 10005, 10006, 10007, 10008, 10009,\n"
    "         10010, 10011, 10012, 10013, 10014, 10015, 10016, 10017, 10018, 10019]\n";

std::string xml_escape(const std::string& s);

std::string fmt(double v, int digits);


// ---------------------------------------------------------------------------------------------
// The produced SUMO net.

struct NetEdge {
  std::string id;
  std::string from, to;        ///< junction ids
  double length = 0.0;         ///< lane 0 length, m
  bool passenger = false;      ///< some lane allows vClass passenger
  std::vector<Polyline> lanes; ///< lane centre lines by index
};

struct NetLink {
  int to = 0;                  ///< index into Net::edges
  double via_length = 0.0;     ///< internal (junction) lane length, m
  /// 1/m, the sharpest bend from the from-lane's last metres through the junction lanes into the
  /// to-lane's first metres (the most drivable of the edge pair's lane connections)
  double curvature = 0.0;
  /// the turn gives way at an unsignalised junction: SUMO state m, =, s or w on every lane
  /// connection of the edge pair
  bool yields = false;
};

struct Net {
  std::vector<NetEdge> edges;                    ///< non-internal, non-pedestrian edges
  std::vector<double> edge_curvature;            ///< 1/m, sharpest bend of each edge's lane 0
  /// 1/m: routes use no edge or link that bends more sharply (infinity: every one)
  double max_route_curvature = std::numeric_limits<double>::infinity();
  double min_route_edge_length = 0.0;  ///< m: routes use no shorter edge
  std::unordered_map<std::string, int> index;    ///< edge id -> index
  std::vector<std::vector<NetLink>> out;         ///< per edge, deduplicated by target
  int num_junctions = 0;
  int num_roundabouts = 0;
  int num_traffic_lights = 0;
  int num_connections = 0;
  Vec2 net_offset;                               ///< added to input coordinates by netconvert
};

Polyline parse_shape(const char* text);

bool lane_allows_passenger(const tinyxml2::XMLElement* lane);

Net parse_net(const std::string& path);


// ---------------------------------------------------------------------------------------------
// Routes over the net's connection graph (passenger edges, no turnarounds).

struct ShortestPaths {
  std::vector<double> dist;  ///< route length from the source's start to each edge's end, m
  std::vector<int> prev;     ///< predecessor edge, -1 for the source / unreachable
  std::vector<int> yields;   ///< junction turns that give way on each path (NetLink::yields)
};

/// An edge routes may use: passenger cars allowed, within the net's bend and length limits.
bool routable(const Net& net, int e);

/// Shortest paths from `source`. With priority_first, each path is the one with the fewest turns
/// that give way (NetLink::yields) and, among those, the shortest.
ShortestPaths dijkstra(const Net& net, int source, bool priority_first = false);

std::vector<int> path_to(const ShortestPaths& sp, int target);

struct Route {
  std::vector<int> edges;
  double length = 0.0;
};

int edge_index_or_throw(const Net& net, const std::string& id, const std::string& net_file,
                        const char* which);

Route user_route(const Net& net, const ImportOptions& o, const std::string& net_file);

/// True when the path uses an edge and its reverse (from/to swapped): a U-turn through a loop.
bool has_reversal(const Net& net, const std::vector<int>& path);

/// The best automatic route among the sampled sources: paths without reversal, at most
/// max_length long, starting and ending on edges at least min_end_length long, each the path
/// with the fewest turns that give way (dijkstra, priority_first); the one with the largest
/// length - yield_penalty x those turns wins (ties: first source and target by id).
Route longest_route(const Net& net, int max_sources, double max_length, double min_end_length,
                    double yield_penalty);

std::vector<std::string> route_ids(const Net& net, const Route& route);

std::string yaml_edge_list(const std::vector<std::string>& ids);

void fill_net_counts(const Net& net, ImportResult& r);

// ---------------------------------------------------------------------------------------------
// The ScenarioNet importer's C++ side (networks/scenarionet_import.cpp), apart so that the
// reader's output can be fuzzed without netconvert (fuzz/fuzz_scenarionet_dump.cpp).

/// Checks the reader's dump (networks/scenarionet_reader.py `dump`) for every key and type the
/// importer reads: finite numbers, a track's arrays of one length. A dump that fails is the
/// reader's fault, so a BackendError naming `input` and the JSON path.
void check_reader_dump(const Json& d, const std::string& input);

/// The SDC's travelled distance over its valid frames, m (0 without the track).
double sdc_moving_distance(const Json& d);

/// The plain-XML net of a checked dump: each lane with a centre line (>= 2 points, >= 0.5 m) a
/// one-lane edge, joined where the log's topology (or, without it, the geometry) links lanes.
struct ScenarioNetPlainNet {
  std::string nodes;        ///< <nodes> file
  std::string edges;        ///< <edges> file
  std::string connections;  ///< <connections> file
};
/// Throws InputError naming `file` when no drivable lane is left; adds notes to *notes.
ScenarioNetPlainNet scenarionet_plain_net(const Json& d, const ImportOptions& o, const std::string& file,
                                          std::vector<std::string>* notes);

}  // namespace lidarad::networks::detail
