// The one adapter around SUMO: libsumo (in process) and TraCI (a sumo server over a socket).
//
// SUMO string ids, navigational angles, front-bumper positions and INVALID_DOUBLE_VALUE stop at
// this boundary: everything above it sees vehicle centres, headings in radians counter-clockwise
// from +x (east), metres and m/s.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cosim/geometry.h"

namespace lidarad::cosim {

/// Which SUMO coupling to use.
enum class BackendKind {
  kLibsumo,  ///< in-process libsumo: fastest; one per process (a libsumo limit)
  kTraci,    ///< a sumo / sumo-gui server over TraCI (libtraci): several per process, GUI possible
};

/// Parses "libsumo" / "traci"; throws InputError naming the value otherwise.
BackendKind parse_backend_kind(const std::string& name);
std::string to_string(BackendKind kind);

/// How to start (or attach to) SUMO. Every field has the default the task uses.
struct SumoStartOptions {
  std::string net_file;            ///< SUMO .net.xml (required)
  unsigned long long seed = 0;     ///< SUMO --seed
  double step_length = 0.1;        ///< s, SUMO --step-length (one env step)
  bool gui = false;                ///< TraCI only: run sumo-gui instead of sumo
  int attach_port = 0;             ///< TraCI only: > 0 attaches to a server already listening here
  int server_port = 0;             ///< TraCI only: port for a server we start; 0 = a free port
  std::string sumo_binary;         ///< TraCI only: server binary; empty = `sumo` / `sumo-gui`
  /// With `gui`: the window's size (px), and the width of road the view shows (m) once the ego is
  /// in the network (SUMO's zoom is relative to the whole net, so the view is set by its extent
  /// around the ego instead); the view then follows the ego, which is drawn in red.
  int gui_width_px = 1280, gui_height_px = 960;
  double gui_view_width_m = 120.0;
  double context_radius = 80.0;    ///< m, radius around the ego within which vehicles are reported
  /// s, SUMO --lanechange.duration: how long a background car takes to move into the next lane;
  /// 0 = in one step. SUMO keeps the ego on one lane's centre line even while its body straddles
  /// two, so a car may jump into the half of the ego still in the lane it left (docs/task.md).
  /// 1, 2 and 3 s were measured and lose as many IDM+MOBIL episodes on other seeds as they win.
  double lane_change_duration = 0.0;
  std::vector<std::string> extra_args;  ///< appended to SUMO's command line
};

/// The live view of SUMO's GUI (TrafficBackend::gui_view).
struct GuiView {
  bool has_view = false;    ///< a GUI view exists
  double zoom = 0.0;        ///< SUMO's zoom, % (100 = the whole net)
  double width_m = 0.0;     ///< width of the world the view shows, m
  std::string tracked;      ///< the vehicle the view follows ("" = none)
  std::array<int, 4> ego_rgba{};  ///< the ego's colour
};

/// A SUMO vehicle type (size and IDM parameters; car-following is IDM, lane changing LC2013).
struct VehicleTypeSpec {
  std::string id;           ///< type id
  double length = 4.515;    ///< m
  double width = 1.852;     ///< m
  double max_speed = 8.33;  ///< m/s, desired (IDM v0) speed
  double accel = 2.6;       ///< m/s^2, IDM a
  double decel = 4.5;       ///< m/s^2, IDM b
  double tau = 1.0;         ///< s, IDM time headway T
  double min_gap = 2.5;     ///< m, IDM s0
};

/// A route that add_route made, to insert vehicles on; default-constructed = none. Handles are
/// valid until the next start().
struct RouteHandle {
  int index = -1;  ///< 0, 1, ... in the order add_route made them
  bool valid() const { return index >= 0; }
};

/// A background vehicle that add_vehicle or add_kinematic_vehicle made; default-constructed =
/// none. Handles are valid until the next start() and order vehicles by insertion (the stable
/// order everything downstream relies on).
struct VehicleHandle {
  int index = -1;  ///< 0, 1, ... in the order the backend inserted the vehicles
  bool valid() const { return index >= 0; }
  friend bool operator==(VehicleHandle a, VehicleHandle b) { return a.index == b.index; }
  friend bool operator!=(VehicleHandle a, VehicleHandle b) { return a.index != b.index; }
  friend bool operator<(VehicleHandle a, VehicleHandle b) { return a.index < b.index; }
};

/// A vehicle as the env sees it.
struct TrafficVehicle {
  VehicleHandle handle;  ///< the vehicle's handle (invalid for a vehicle the backend did not insert); the ego is never reported
  OrientedBox box;       ///< centre (m, world), heading (rad CCW from +x), length and width (m)
  double speed = 0.0;    ///< m/s along its heading
};

/// SUMO's right of way at one junction link, from its own junction model.
struct LinkRight {
  /// A car arriving at the link now may enter (SUMO's MSLink::opened for a car of SUMO's default
  /// type at the link's speed): no red light, and no foe it must give way to approaching in time.
  bool open = true;
  bool has_priority = true;  ///< a major link (SUMO state M, or green)
  /// The incoming lanes (SUMO ids) whose cars go before this link's (SUMO's Lane::getFoes).
  std::vector<std::string> priority_foe_lanes;
};

/// One SUMO simulation. Not thread-safe; a libsumo backend must be the only one in its process.
class TrafficBackend {
 public:
  virtual ~TrafficBackend() = default;

  /// (Re)starts the simulation on options.net_file with options.seed; a running simulation is
  /// replaced (libsumo reloads in place). Throws BackendError with SUMO's message on failure.
  virtual void start(const SumoStartOptions& options) = 0;
  /// Ends the simulation (and the server we started). Safe to call twice.
  virtual void close() = 0;
  virtual bool is_running() const = 0;
  virtual BackendKind kind() const = 0;

  /// Advances SUMO by one step. Throws BackendError naming the server if it died.
  virtual void step() = 0;
  /// Simulation time in s.
  virtual double time() const = 0;

  virtual void add_vehicle_type(const VehicleTypeSpec& type) = 0;
  /// Adds a route along `edges` (SUMO edge ids, consecutive). Throws BackendError naming the
  /// first edge when SUMO refuses it.
  virtual RouteHandle add_route(const std::vector<std::string>& edges) = 0;
  /// Inserts a background vehicle of type `type_id` on `route` at the next step: on lane index
  /// `lane` of the route's first edge (none: SUMO's best lane), its front `pos` m along that edge
  /// (none: where SUMO's departure finds room), at `speed` m/s (none: the most that is safe).
  /// Returns its handle. Throws InputError for a route handle that add_route did not make.
  virtual VehicleHandle add_vehicle(RouteHandle route, const std::string& type_id, std::optional<int> lane,
                                    std::optional<double> pos, std::optional<double> speed) = 0;
  /// Inserts a vehicle that follows a log kinematically (placed by move_vehicle every step; SUMO
  /// never moves it itself) at centre pose `pose` with `speed` (m/s). Returns its handle.
  virtual VehicleHandle add_kinematic_vehicle(const std::string& type_id, const Pose2& pose, double speed,
                                              double length) = 0;
  /// The calls below throw InputError for a handle that this backend did not make since its last
  /// start() (default-constructed, or from another backend or simulation).
  /// Places vehicle `handle` exactly at centre pose `pose` with `speed` (m/s) for the next step.
  virtual void move_vehicle(VehicleHandle handle, const Pose2& pose, double speed, double length) = 0;
  /// Removes a background vehicle now.
  virtual void remove_vehicle(VehicleHandle handle) = 0;
  /// Holds background vehicle `handle` at standstill with no lane changes (frozen = true, also
  /// before its insertion), or hands it back to SUMO's car following and lane changing.
  virtual void set_frozen(VehicleHandle handle, bool frozen) = 0;

  /// Inserts the ego on `route` (speed mode 0, lane-change mode 0: SUMO never moves it itself)
  /// and reports the vehicles around it after every step.
  virtual void add_ego(RouteHandle route, const std::string& type_id, int lane, double pos, double speed) = 0;
  /// Places the ego (centre pose, m/s) for the next step, mapped onto its route. Re-inserts it
  /// first if SUMO dropped it. Returns false when the pose does not map onto the route: the
  /// stand-in then stays on its route for the step, moved by SUMO at `speed` (an exact placement
  /// off the route made SUMO 1.15 abort; docs/learning-runs.md, session 14), and a stand-in that
  /// SUMO dropped stays out of the net (not re-inserted at the route's start) until a pose maps.
  virtual bool move_ego(const Pose2& centre, double speed, double length) = 0;
  /// Takes the ego out of SUMO (until the next add_ego); for measuring SUMO without the ego.
  virtual void remove_ego() = 0;
  /// True while SUMO has the ego in its network.
  virtual bool ego_in_network() const = 0;

  /// The right of way from the end of lane `from_lane` into junction lane `via_lane` (SUMO lane
  /// ids) at this step; none when the net has no such link.
  virtual std::optional<LinkRight> link_right(const std::string& from_lane, const std::string& via_lane) const = 0;

  /// Vehicles within options.context_radius of the ego after the last step (ego excluded).
  virtual const std::vector<TrafficVehicle>& nearby_vehicles() const = 0;
  /// Every background vehicle in the network after the last step (slower: one query each).
  virtual std::vector<TrafficVehicle> all_vehicles() const = 0;
  /// Background vehicles that left the network during the last step.
  virtual int arrived_last_step() const = 0;
  /// Background vehicles currently in the network plus those waiting for insertion.
  virtual int background_count() const = 0;
  /// Process id of the SUMO server we started (TraCI), or -1.
  virtual int server_pid() const { return -1; }
  /// Port of the TraCI connection, or -1.
  virtual int server_port() const { return -1; }
  /// What the live view (SUMO's GUI, SumoStartOptions::gui) shows, read back from the server; a
  /// backend without a GUI returns the default (has_view false).
  virtual GuiView gui_view() const { return {}; }
};

/// Creates a backend of `kind`. A second live libsumo backend in one process is an error.
std::unique_ptr<TrafficBackend> make_traffic_backend(BackendKind kind);

/// The SUMO command line (without the binary) for `options`: step length, seed, collision
/// handling (warn, junctions checked, min-gap factor 0), no teleports, IDM car following.
std::vector<std::string> sumo_arguments(const SumoStartOptions& options);

}  // namespace lidarad::cosim
