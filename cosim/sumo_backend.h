// The SUMO backend, written once for both couplings: libsumo (in process) and libtraci (a sumo
// server over TraCI) expose the same static API in two namespaces, and SumoBackend<Api> is
// instantiated once for each, in libsumo_backend.cpp and traci_backend.cpp (the only files that
// include this header; each includes its coupling's SUMO header first).
#pragma once

#include <libsumo/TraCIDefs.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "cosim/process_util.h"
#include "cosim/traffic_backend.h"

namespace lidarad::cosim {
namespace {

constexpr const char* kEgoId = "ego";
constexpr const char* kGuiView = "View #0";  // sumo-gui's first view (SUMO's DEFAULT_VIEW)
constexpr int kGuiViewTries = 100;  // ego moves in which set_gui_view sets a boundary that does not hold before it gives up
constexpr const char* kBackgroundPrefix = "bg";
constexpr const char* kRoutePrefix = "route";
// m: how far moveToXY searches for a lane (SUMO default 100 m, which costs ~0.4 ms a call)
constexpr double kMatchThreshold = 10.0;

// SUMO angle (navigational degrees: 0 = north, clockwise) -> radians CCW from +x
inline double heading_from_sumo(double angle_deg) { return wrap_angle((90.0 - angle_deg) * M_PI / 180.0); }
inline double sumo_from_heading(double heading_rad) {
  double a = 90.0 - heading_rad * 180.0 / M_PI;
  while (a < 0.0) a += 360.0;
  while (a >= 360.0) a -= 360.0;
  return a;
}

// the handle of a SUMO vehicle id this backend made (bg<index>); none for any other id
VehicleHandle handle_of(const std::string& id) {
  if (id.rfind(kBackgroundPrefix, 0) != 0) return {};
  try {
    return VehicleHandle{std::stoi(id.substr(2))};
  } catch (...) {
    return {};
  }
}

}  // namespace

/// The TrafficBackend over one of SUMO's two couplings. `Api` names the coupling's classes:
/// Simulation, Vehicle, VehicleType, Route, Edge and Lane (libsumo's or libtraci's, which share one
/// static interface) and kKind, its BackendKind.
template <typename Api>
class SumoBackend final : public TrafficBackend {
 public:
  SumoBackend();
  ~SumoBackend() override;

  void start(const SumoStartOptions& options) override;
  void close() override;
  bool is_running() const override { return running_; }
  BackendKind kind() const override { return Api::kKind; }
  void step() override;
  double time() const override;
  void add_vehicle_type(const VehicleTypeSpec& type) override;
  RouteHandle add_route(const std::vector<std::string>& edges) override;
  VehicleHandle add_vehicle(RouteHandle route, const std::string& type_id, std::optional<int> lane,
                            std::optional<double> pos, std::optional<double> speed) override;
  VehicleHandle add_kinematic_vehicle(const std::string& type_id, const Pose2& pose, double speed,
                                      double length) override;
  void move_vehicle(VehicleHandle handle, const Pose2& pose, double speed, double length) override;
  void remove_vehicle(VehicleHandle handle) override;
  void set_frozen(VehicleHandle handle, bool frozen) override;
  void add_ego(RouteHandle route, const std::string& type_id, int lane, double pos, double speed) override;
  bool move_ego(const Pose2& centre, double speed, double length) override;
  bool ego_in_network() const override { return ego_present_; }
  std::optional<LinkRight> link_right(const std::string& from_lane, const std::string& via_lane) const override;
  void remove_ego() override;
  const std::vector<TrafficVehicle>& nearby_vehicles() const override { return nearby_; }
  std::vector<TrafficVehicle> all_vehicles() const override;
  int arrived_last_step() const override { return arrived_last_step_; }
  int background_count() const override { return background_count_; }
  int server_pid() const override { return server_pid_; }
  int server_port() const override { return port_; }
  GuiView gui_view() const override;

 private:
  // with the GUI: colour the ego, zoom onto it and follow it (once per start, when it is in the net)
  void set_gui_view();
  // SUMO errors become BackendError naming what we were doing (and the server, for TraCI)
  [[noreturn]] void fail(const std::string& what, const std::exception& e) const;
  void select() const;
  // whether SUMO knows the ego's stand-in, in the net or waiting for insertion (select() first)
  bool ego_known() const;
  void launch(const SumoStartOptions& options);
  void read_context();
  // the SUMO id of a route / vehicle this backend made; throws InputError for any other handle
  std::string route_id(RouteHandle route) const;
  std::string vehicle_id(VehicleHandle vehicle) const;
  // the next vehicle's handle and SUMO id
  std::pair<VehicleHandle, std::string> new_vehicle();

  SumoStartOptions options_;
  bool running_ = false;
  bool ego_added_ = false;
  bool ego_present_ = false;
  bool gui_view_set_ = false;
  int gui_view_tries_ = 0;  // set_gui_view calls since start whose boundary did not hold
  std::string ego_route_;
  std::string ego_type_;
  int next_handle_ = 0;
  int next_route_ = 0;
  int arrived_last_step_ = 0;
  int background_count_ = 0;
  std::vector<TrafficVehicle> nearby_;
  std::string label_;
  int server_pid_ = -1;
  int port_ = -1;
  std::string server_log_;
  double time_cache_ = 0.0;
  Eigen::Vector2d ego_centre_ = Eigen::Vector2d::Zero();
  std::unordered_map<int, std::pair<double, double>> sizes_;  // handle -> (length, width), m
  bool kinematic_route_added_ = false;
  // "from-lane to-lane" -> the incoming lanes that go first (the net's fixed junction logic)
  mutable std::unordered_map<std::string, std::vector<std::string>> foe_lanes_;
};

template <typename Api>
SumoBackend<Api>::SumoBackend() {
  static int counter = 0;
  label_ = std::string("lidarad") + std::to_string(counter++);
  if constexpr (Api::kKind == BackendKind::kTraci) {
    // a server that dies must surface as an exception on the socket, not kill us with SIGPIPE
    std::signal(SIGPIPE, SIG_IGN);
  }
}

template <typename Api>
SumoBackend<Api>::~SumoBackend() {
  try {
    close();
  } catch (...) {
    // a destructor never throws; close() already reported what it could
  }
}

template <typename Api>
void SumoBackend<Api>::fail(const std::string& what, const std::exception& e) const {
  if constexpr (Api::kKind == BackendKind::kTraci) {
    std::string server = " (SUMO server";
    if (server_pid_ > 0) server += " pid " + std::to_string(server_pid_);
    if (port_ > 0) server += ", port " + std::to_string(port_);
    server += ")";
    std::string log_tail = read_tail(server_log_, 2000);
    throw BackendError(what + server + ": " + e.what() + (log_tail.empty() ? "" : "\nSUMO's output:\n" + log_tail));
  } else {
    throw BackendError(what + " (libsumo): " + e.what());
  }
}

template <typename Api>
void SumoBackend<Api>::select() const {
  if constexpr (Api::kKind == BackendKind::kTraci) {
    Api::Simulation::switchConnection(label_);
  }
}

template <typename Api>
void SumoBackend<Api>::start(const SumoStartOptions& options) {
  if (options.net_file.empty()) throw InputError("SUMO: no net file given");
  if (!std::filesystem::exists(options.net_file))
    throw InputError(options.net_file + ": SUMO net file not found");
  if (Api::kKind == BackendKind::kLibsumo && (options.gui || options.attach_port > 0))
    throw InputError("SUMO: --gui and --attach need the TraCI backend (--backend traci)");
  const bool reload = running_ && Api::kKind == BackendKind::kLibsumo;
  if (running_ && !reload) close();
  options_ = options;
  ego_added_ = ego_present_ = false;
  gui_view_set_ = false;
  gui_view_tries_ = 0;
  time_cache_ = 0.0;
  kinematic_route_added_ = false;
  sizes_.clear();
  foe_lanes_.clear();
  nearby_.clear();
  arrived_last_step_ = 0;
  background_count_ = 0;
  next_handle_ = 0;
  next_route_ = 0;
  try {
    if (reload) {
      Api::Simulation::load(sumo_arguments(options));
    } else {
      launch(options);
    }
  } catch (const InputError&) {
    throw;
  } catch (const BackendError&) {
    throw;
  } catch (const std::exception& e) {
    running_ = false;
    fail("SUMO could not start on " + options.net_file, e);
  }
  running_ = true;
}

template <typename Api>
void SumoBackend<Api>::launch(const SumoStartOptions& options) {
  if constexpr (Api::kKind == BackendKind::kTraci) {
    if (options.attach_port > 0) {
      port_ = options.attach_port;
      server_pid_ = -1;
      Api::Simulation::init(port_, 10, "localhost", label_);
      // an attached server (e.g. sumo-gui --remote-port N) was started with its own net: load ours
      Api::Simulation::load(sumo_arguments(options));
      return;
    }
    std::string binary = options.sumo_binary.empty() ? (options.gui ? "sumo-gui" : "sumo") : options.sumo_binary;
    const std::string resolved = find_executable(binary);
    if (resolved.empty())
      throw InputError("SUMO binary '" + binary + "' not found (is the 'sumo' package installed? "
                       "scripts/setup.sh installs it)");
    if (options.server_port > 0) {
      if (!port_is_free(options.server_port))
        throw InputError("TraCI port " + std::to_string(options.server_port) + " is in use; choose another "
                         "with --port or leave it at 0 for a free one");
      port_ = options.server_port;
    } else {
      port_ = find_free_port();
    }
    std::vector<std::string> args = {resolved};
    for (const auto& a : sumo_arguments(options)) args.push_back(a);
    args.push_back("--remote-port");
    args.push_back(std::to_string(port_));
    if (options.gui) {
      args.push_back("--start");
      args.push_back("--quit-on-end");
      args.push_back("--window-size");
      args.push_back(std::to_string(options.gui_width_px) + "," + std::to_string(options.gui_height_px));
    }
    server_log_ = make_temp_path("lidarad-sumo-" + std::to_string(port_) + ".log");
    server_pid_ = spawn_process(args, server_log_);
    // retry the connection until the server listens (sumo-gui on a loaded machine takes seconds);
    // give up early if it exited
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(options.gui ? 60 : 20);
    for (;;) {
      if (!process_alive(server_pid_)) {
        const int pid = server_pid_;
        server_pid_ = -1;
        throw BackendError("SUMO server " + resolved + " (pid " + std::to_string(pid) +
                           ") exited during start-up:\n" + read_tail(server_log_, 2000));
      }
      try {
        Api::Simulation::init(port_, 0, "localhost", label_);
        break;
      } catch (const std::exception& e) {
        if (std::chrono::steady_clock::now() > deadline) fail("could not connect to the SUMO server", e);
        std::this_thread::sleep_for(std::chrono::milliseconds(25));
      }
    }
  } else {
    if (libsumo_instances()++ > 0) {
      --libsumo_instances();
      throw InputError("libsumo allows one simulation per process; use --backend traci for several");
    }
    std::vector<std::string> args = {"sumo"};
    for (const auto& a : sumo_arguments(options)) args.push_back(a);
    try {
      Api::Simulation::start(args);
    } catch (...) {
      --libsumo_instances();
      throw;
    }
  }
}

template <typename Api>
void SumoBackend<Api>::close() {
  if (!running_) return;
  running_ = false;
  try {
    select();
    Api::Simulation::close();
  } catch (const std::exception&) {
    // the server may already be gone; nothing else to release on the SUMO side
  }
  if constexpr (Api::kKind == BackendKind::kTraci) {
    if (server_pid_ > 0) {
      stop_process(server_pid_);
      server_pid_ = -1;
    }
    if (!server_log_.empty()) std::remove(server_log_.c_str());
  } else {
    --libsumo_instances();
  }
}

template <typename Api>
void SumoBackend<Api>::step() {
  if (!running_) throw BackendError("SUMO step called before start()");
  try {
    select();
    Api::Simulation::step();
    // count background arrivals, notice a dropped ego
    arrived_last_step_ = 0;
    for (const auto& id : Api::Simulation::getArrivedIDList()) {
      if (id == kEgoId) {
        ego_present_ = false;
      } else {
        ++arrived_last_step_;
      }
    }
    if (ego_added_ && !ego_present_) {
      for (const auto& id : Api::Simulation::getDepartedIDList())
        if (id == kEgoId) ego_present_ = true;
    }
    background_count_ = Api::Vehicle::getIDCount() + static_cast<int>(Api::Simulation::getPendingVehicles().size()) -
                        (ego_present_ ? 1 : 0);
    read_context();
  } catch (const std::exception& e) {
    fail("SUMO step failed at t=" + std::to_string(time_cache_), e);
  }
  time_cache_ += options_.step_length;
}

template <typename Api>
double SumoBackend<Api>::time() const { return time_cache_; }

template <typename Api>
void SumoBackend<Api>::add_vehicle_type(const VehicleTypeSpec& type) {
  try {
    select();
    Api::VehicleType::copy("DEFAULT_VEHTYPE", type.id);
    Api::VehicleType::setLength(type.id, type.length);
    Api::VehicleType::setWidth(type.id, type.width);
    Api::VehicleType::setMaxSpeed(type.id, type.max_speed);
    Api::VehicleType::setAccel(type.id, type.accel);
    Api::VehicleType::setDecel(type.id, type.decel);
    Api::VehicleType::setTau(type.id, type.tau);
    Api::VehicleType::setMinGap(type.id, type.min_gap);
    Api::VehicleType::setSpeedFactor(type.id, 1.0);
    Api::VehicleType::setSpeedDeviation(type.id, 0.0);
  } catch (const std::exception& e) {
    fail("could not add vehicle type " + type.id, e);
  }
}

template <typename Api>
std::string SumoBackend<Api>::route_id(RouteHandle route) const {
  if (!route.valid() || route.index >= next_route_)
    throw InputError("SUMO: route handle " + std::to_string(route.index) + " was not made by add_route");
  return kRoutePrefix + std::to_string(route.index);
}

template <typename Api>
RouteHandle SumoBackend<Api>::add_route(const std::vector<std::string>& edges) {
  const RouteHandle route{next_route_};
  const std::string id = kRoutePrefix + std::to_string(route.index);
  try {
    select();
    Api::Route::add(id, edges);
  } catch (const std::exception& e) {
    fail("could not add a route from edge " + (edges.empty() ? std::string("(none)") : edges.front()), e);
  }
  ++next_route_;
  return route;
}

template <typename Api>
std::string SumoBackend<Api>::vehicle_id(VehicleHandle vehicle) const {
  if (!vehicle.valid() || vehicle.index >= next_handle_)
    throw InputError("SUMO: vehicle handle " + std::to_string(vehicle.index) +
                     " was not made by this backend since its last start (add_vehicle / add_kinematic_vehicle)");
  return kBackgroundPrefix + std::to_string(vehicle.index);
}

template <typename Api>
std::pair<VehicleHandle, std::string> SumoBackend<Api>::new_vehicle() {
  const VehicleHandle handle{next_handle_++};
  return {handle, kBackgroundPrefix + std::to_string(handle.index)};
}

template <typename Api>
VehicleHandle SumoBackend<Api>::add_vehicle(RouteHandle route, const std::string& type_id, std::optional<int> lane,
                                            std::optional<double> pos, std::optional<double> speed) {
  const std::string rid = route_id(route);
  const auto [handle, id] = new_vehicle();
  try {
    select();
    Api::Vehicle::add(id, rid, type_id, "now", lane ? std::to_string(*lane) : "best", pos ? format_number(*pos) : "base",
                       speed ? format_number(*speed) : "max");
  } catch (const std::exception& e) {
    fail("could not add vehicle " + id + " on route " + rid, e);
  }
  return handle;
}

template <typename Api>
VehicleHandle SumoBackend<Api>::add_kinematic_vehicle(const std::string& type_id, const Pose2& pose, double speed,
                                                      double length) {
  const auto [handle, id] = new_vehicle();
  try {
    select();
    if (!kinematic_route_added_) {
      // any edge will do: the vehicle is placed exactly every step and never follows a route
      Api::Route::add("kinematic_route", {Api::Edge::getIDList().front()});
      kinematic_route_added_ = true;
    }
    Api::Vehicle::add(id, "kinematic_route", type_id, "now", "first", "base", "0");
    Api::Vehicle::setSpeedMode(id, 0);
    Api::Vehicle::setLaneChangeMode(id, 0);
  } catch (const std::exception& e) {
    fail("could not add log vehicle " + id, e);
  }
  move_vehicle(handle, pose, speed, length);
  return handle;
}

template <typename Api>
void SumoBackend<Api>::move_vehicle(VehicleHandle handle, const Pose2& pose, double speed, double length) {
  const std::string id = vehicle_id(handle);
  const double fx = pose.x + 0.5 * length * std::cos(pose.heading);
  const double fy = pose.y + 0.5 * length * std::sin(pose.heading);
  try {
    select();
    Api::Vehicle::moveToXY(id, "", -1, fx, fy, sumo_from_heading(pose.heading), 2, kMatchThreshold);
    Api::Vehicle::setSpeed(id, std::max(0.0, speed));
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while moving " + id, e);
  } catch (const std::exception&) {
    // off every lane within the match threshold: SUMO cannot hold it there; it is re-placed
    // next step (the env's own copy of its pose is what the sensors see)
  }
}

template <typename Api>
void SumoBackend<Api>::remove_vehicle(VehicleHandle handle) {
  const std::string id = vehicle_id(handle);
  try {
    select();
    Api::Vehicle::remove(id);
  } catch (const std::exception& e) {
    fail("could not remove vehicle " + id, e);
  }
}

template <typename Api>
void SumoBackend<Api>::set_frozen(VehicleHandle handle, bool frozen) {
  const std::string id = vehicle_id(handle);
  // SUMO's default lane-change mode (LC2013 with every motivation, respecting others)
  constexpr int kDefaultLaneChangeMode = 1621;
  try {
    select();
    Api::Vehicle::setSpeed(id, frozen ? 0.0 : -1.0);
    Api::Vehicle::setLaneChangeMode(id, frozen ? 0 : kDefaultLaneChangeMode);
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while (un)freezing " + id, e);
  } catch (const std::exception&) {
    // the vehicle has already left the network: nothing to hold
  }
}

template <typename Api>
void SumoBackend<Api>::add_ego(RouteHandle route, const std::string& type_id, int lane, double pos,
                                    double speed) {
  const std::string rid = route_id(route);
  try {
    select();
    Api::Vehicle::add(kEgoId, rid, type_id, "now", std::to_string(lane), format_number(pos),
                       format_number(speed));
    Api::Vehicle::setSpeedMode(kEgoId, 0);
    Api::Vehicle::setLaneChangeMode(kEgoId, 0);
  } catch (const std::exception& e) {
    fail("could not add the ego on route " + rid, e);
  }
  ego_route_ = rid;
  ego_type_ = type_id;
  ego_added_ = true;
  ego_present_ = false;
}

template <typename Api>
void SumoBackend<Api>::set_gui_view() {
  if constexpr (Api::kKind == BackendKind::kTraci) {
    // the ego is known to SUMO once inserted (the step after add_ego); until then try again later
    try {
      Api::Vehicle::getRouteIndex(kEgoId);
    } catch (const libsumo::FatalTraCIError& e) {
      fail("SUMO connection lost while setting up the GUI view", e);
    } catch (const std::exception&) {
      return;
    }
    try {
      Api::Vehicle::setColor(kEgoId, libsumo::TraCIColor(230, 30, 30, 255));
      // the width of road around the ego (a flat box: SUMO fits the box into the drawing area,
      // whose aspect the toolbars change, so the width binds), then follow it
      const auto p = Api::Vehicle::getPosition(kEgoId);
      const double hw = 0.5 * options_.gui_view_width_m, hh = 0.25 * hw;
      Api::GUI::setBoundary(kGuiView, p.x - hw, p.y - hh, p.x + hw, p.y + hh);
      // a window that is still being laid out (sumo-gui on a loaded machine) fits the box into a
      // drawing area of a few pixels: read the width back and set it again at the next step until
      // it holds (at most kGuiViewTries steps, then the view is left as it is)
      const auto b = Api::GUI::getBoundary(kGuiView);
      const double width = b.value.size() == 2 ? b.value[1].x - b.value[0].x : 0.0;
      if (std::abs(width - options_.gui_view_width_m) > 0.5 * options_.gui_view_width_m &&
          ++gui_view_tries_ < kGuiViewTries) {
        return;
      }
      Api::GUI::trackVehicle(kGuiView, kEgoId);
    } catch (const std::exception& e) {
      fail("could not set up the GUI view (zoom, follow the ego)", e);
    }
    gui_view_set_ = true;
  }
}

template <typename Api>
GuiView SumoBackend<Api>::gui_view() const {
  GuiView v;
  if constexpr (Api::kKind == BackendKind::kTraci) {
    if (!options_.gui || !running_) return v;
    select();
    try {
      v.has_view = Api::GUI::hasView(kGuiView);
      if (!v.has_view) return v;
      v.zoom = Api::GUI::getZoom(kGuiView);
      const auto b = Api::GUI::getBoundary(kGuiView);
      if (b.value.size() == 2) v.width_m = b.value[1].x - b.value[0].x;
      v.tracked = Api::GUI::getTrackedVehicle(kGuiView);
      if (ego_added_) {
        const auto c = Api::Vehicle::getColor(kEgoId);
        v.ego_rgba = {c.r, c.g, c.b, c.a};
      }
    } catch (const std::exception& e) {
      fail("could not read the GUI view", e);
    }
  }
  return v;
}

template <typename Api>
bool SumoBackend<Api>::move_ego(const Pose2& centre, double speed, double length) {
  if (!ego_added_) throw BackendError("move_ego called before add_ego");
  const double fx = centre.x + 0.5 * length * std::cos(centre.heading);
  const double fy = centre.y + 0.5 * length * std::sin(centre.heading);
  const double angle = sumo_from_heading(centre.heading);
  select();
  if (!ego_present_) {
    if (!ego_known()) {
      // SUMO dropped the ego (it arrived or was removed): insert it again on its route
      try {
        Api::Vehicle::add(kEgoId, ego_route_, ego_type_, "now", "best", "base", "0");
        Api::Vehicle::setSpeedMode(kEgoId, 0);
        Api::Vehicle::setLaneChangeMode(kEgoId, 0);
      } catch (const std::exception& e) {
        fail("could not re-insert the ego", e);
      }
    }
  }
  if (options_.gui && !gui_view_set_) set_gui_view();
  try {
    Api::Vehicle::moveToXY(kEgoId, "", -1, fx, fy, angle, 1, kMatchThreshold);
    Api::Vehicle::setSpeed(kEgoId, std::max(0.0, speed));
    return true;
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while moving the ego", e);
  } catch (const std::exception&) {
    // not mappable onto its route (the ego is off it): leave the stand-in on its route for this
    // step, moving at the ego's speed. Placing it exactly instead (moveToXY keepRoute 2, which
    // re-routes it onto whatever lane lies there, junction lanes included) made SUMO 1.15 abort
    // in its next step (MSVehicle::getBackPositionOnLane assertion; docs/learning-runs.md, session 14).
  }
  if (!ego_present_) {
    // the stand-in is not in the net (SUMO dropped it, and it was just added again, or it still
    // waits for insertion): it would enter at its route's start, a phantom car far from the ego.
    // Take it out; the first placement that maps onto the route inserts it where the ego is.
    try {
      Api::Vehicle::remove(kEgoId);
    } catch (const libsumo::FatalTraCIError& e) {
      fail("SUMO connection lost while moving the ego", e);
    } catch (const std::exception& e) {
      fail("could not take out the ego's stand-in waiting at its route's start", e);
    }
    return false;
  }
  try {
    Api::Vehicle::setSpeed(kEgoId, std::max(0.0, speed));
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while moving the ego", e);
  } catch (const std::exception&) {
    // SUMO dropped it between the arrival check of step() and now; the next placement re-inserts it
  }
  return false;
}

template <typename Api>
std::optional<LinkRight> SumoBackend<Api>::link_right(const std::string& from_lane, const std::string& via_lane) const {
  std::vector<libsumo::TraCIConnection> links;
  select();
  try {
    links = Api::Lane::getLinks(from_lane);
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while reading the links of lane " + from_lane, e);
  } catch (const std::exception&) {
    return std::nullopt;  // not a lane of this net
  }
  for (const auto& l : links) {
    if (l.approachedInternal != via_lane) continue;
    const std::string key = from_lane + " " + l.approachedLane;
    auto foes = foe_lanes_.find(key);
    if (foes == foe_lanes_.end()) {
      try {
        foes = foe_lanes_.emplace(key, Api::Lane::getFoes(from_lane, l.approachedLane)).first;
      } catch (const std::exception& e) {
        fail("could not read the foes of the link " + from_lane + " -> " + l.approachedLane, e);
      }
    }
    return LinkRight{l.isOpen, l.hasPrio, foes->second};
  }
  return std::nullopt;
}

template <typename Api>
bool SumoBackend<Api>::ego_known() const {
  try {
    Api::Vehicle::getRouteIndex(kEgoId);
    return true;
  } catch (const libsumo::FatalTraCIError& e) {
    fail("SUMO connection lost while looking up the ego", e);
  } catch (const std::exception&) {
    return false;
  }
}

template <typename Api>
void SumoBackend<Api>::remove_ego() {
  if (!ego_added_) return;
  try {
    select();
    // a stand-in that SUMO dropped, or that move_ego took out, is not there to remove
    if (ego_present_ || ego_known()) Api::Vehicle::remove(kEgoId);
  } catch (const std::exception& e) {
    fail("could not remove the ego", e);
  }
  ego_added_ = ego_present_ = false;
  nearby_.clear();
}

template <typename Api>
void SumoBackend<Api>::read_context() {
  // Vehicles around the ego, read with plain getters and filtered by centre distance here. A
  // SUMO context subscription gives the same list but costs ~0.1 ms per step inside libsumo;
  // the getters cost ~1 us per vehicle. Sizes are read once per vehicle.
  nearby_.clear();
  if (!ego_present_) return;
  const auto ego_pos = Api::Vehicle::getPosition(kEgoId);
  const double ego_heading = heading_from_sumo(Api::Vehicle::getAngle(kEgoId));
  const double ego_len = Api::Vehicle::getLength(kEgoId);
  const Eigen::Vector2d ego_centre = Eigen::Vector2d(ego_pos.x, ego_pos.y) -
                                     0.5 * ego_len * Eigen::Vector2d(std::cos(ego_heading), std::sin(ego_heading));
  ego_centre_ = ego_centre;
  for (const auto& id : Api::Vehicle::getIDList()) {
    if (id == kEgoId) continue;
    const auto pos = Api::Vehicle::getPosition(id);
    const Eigen::Vector2d front(pos.x, pos.y);
    if ((front - ego_centre).squaredNorm() > (options_.context_radius + 12.0) * (options_.context_radius + 12.0)) continue;
    TrafficVehicle v;
    v.handle = handle_of(id);
    auto size = sizes_.find(v.handle.index);
    if (size == sizes_.end())
      size = sizes_.emplace(v.handle.index, std::make_pair(Api::Vehicle::getLength(id), Api::Vehicle::getWidth(id))).first;
    v.box.length = size->second.first;
    v.box.width = size->second.second;
    v.box.heading = heading_from_sumo(Api::Vehicle::getAngle(id));
    // SUMO reports the front bumper: move back half a length to the centre
    v.box.center = front - 0.5 * v.box.length * Eigen::Vector2d(std::cos(v.box.heading), std::sin(v.box.heading));
    if ((v.box.center - ego_centre).norm() > options_.context_radius) continue;
    v.speed = Api::Vehicle::getSpeed(id);
    nearby_.push_back(v);
  }
  // a stable order (by handle) so that everything downstream is deterministic
  std::sort(nearby_.begin(), nearby_.end(),
            [](const TrafficVehicle& a, const TrafficVehicle& b) { return a.handle < b.handle; });
}

template <typename Api>
std::vector<TrafficVehicle> SumoBackend<Api>::all_vehicles() const {
  std::vector<TrafficVehicle> out;
  try {
    select();
    for (const auto& id : Api::Vehicle::getIDList()) {
      if (id == kEgoId) continue;
      TrafficVehicle v;
      v.handle = handle_of(id);
      const auto pos = Api::Vehicle::getPosition(id);
      v.box.heading = heading_from_sumo(Api::Vehicle::getAngle(id));
      v.box.length = Api::Vehicle::getLength(id);
      v.box.width = Api::Vehicle::getWidth(id);
      v.speed = Api::Vehicle::getSpeed(id);
      v.box.center = Eigen::Vector2d(pos.x, pos.y) -
                     0.5 * v.box.length * Eigen::Vector2d(std::cos(v.box.heading), std::sin(v.box.heading));
      out.push_back(v);
    }
  } catch (const std::exception& e) {
    fail("could not list vehicles", e);
  }
  std::sort(out.begin(), out.end(), [](const TrafficVehicle& a, const TrafficVehicle& b) { return a.handle < b.handle; });
  return out;
}

}  // namespace lidarad::cosim
