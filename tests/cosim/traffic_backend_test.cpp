// Tests cosim/traffic_backend.cpp, libsumo_backend.cpp and traci_backend.cpp against real SUMO.
#include "cosim/traffic_backend.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"
#include "cosim/process_util.h"
#include "cosim/road_map.h"
#include "support/test_paths.h"

namespace lidarad::cosim {
namespace {

SumoStartOptions straight_options(unsigned long long seed = 1) {
  SumoStartOptions o;
  o.net_file = testing::net_path("straight");
  o.seed = seed;
  return o;
}

// an ego of the default vehicle type on edge "ab" (single_lane net), lane 0, `pos` m along, at rest
void add_ego_on_ab(TrafficBackend* backend, double pos) {
  VehicleTypeSpec ego_type;
  ego_type.id = "ego_type";
  backend->add_vehicle_type(ego_type);
  backend->add_ego(backend->add_route({"ab"}), "ego_type", 0, pos, 0.0);
}

// A follower approaching a stopped ego on a one-lane road brakes and stops behind it (SUMO sees
// the ego placed by moveToXY).
void follower_brakes_behind_stopped_ego(BackendKind kind) {
  auto backend = make_traffic_backend(kind);
  auto options = straight_options();
  options.net_file = testing::net_path("single_lane");
  backend->start(options);
  VehicleTypeSpec car;
  car.id = "car";
  car.max_speed = 13.0;
  backend->add_vehicle_type(car);
  VehicleTypeSpec ego_type;
  ego_type.id = "ego_type";
  backend->add_vehicle_type(ego_type);
  const RouteHandle r = backend->add_route({"ab"});
  const RouteHandle ego_r = backend->add_route({"ab"});
  auto map = RoadMap::load(testing::net_path("single_lane"));
  const int lane = map->edge(map->find_edge("ab")).lanes[0];
  const Eigen::Vector2d p = map->point_at(lane, 150.0);
  const Pose2 ego{p.x(), p.y(), 0.0};
  backend->add_ego(ego_r, "ego_type", 0, 150.0 + 4.515 / 2, 0.0);
  backend->add_vehicle(r, "car", 0, 60.0, 13.0);
  double min_speed = 1e9;
  double last_speed = 0.0;
  double last_front = 0.0;
  for (int k = 0; k < 300; ++k) {
    backend->move_ego(ego, 0.0, 4.515);
    backend->step();
    const auto all = backend->all_vehicles();
    ASSERT_LE(all.size(), 1u);
    if (all.empty()) {
      ASSERT_LT(k, 5) << "the follower was never inserted";
      continue;
    }
    last_speed = all[0].speed;
    last_front = all[0].box.center.x() + 0.5 * all[0].box.length;
    min_speed = std::min(min_speed, last_speed);
  }
  EXPECT_TRUE(backend->ego_in_network());
  EXPECT_LT(last_speed, 0.1) << "the follower did not stop behind the ego";
  EXPECT_LT(last_front, ego.x - 4.515 / 2) << "the follower drove into / past the ego";
  EXPECT_GT(last_front, ego.x - 4.515 / 2 - 10.0) << "the follower stopped far behind";
  // the ego is reported to nobody but the others are reported to it
  EXPECT_EQ(backend->nearby_vehicles().size(), 1u);
  backend->close();
}

TEST(TrafficBackend, LibsumoFollowerBrakesBehindStoppedEgo) { follower_brakes_behind_stopped_ego(BackendKind::kLibsumo); }
TEST(TrafficBackend, TraciFollowerBrakesBehindStoppedEgo) { follower_brakes_behind_stopped_ego(BackendKind::kTraci); }

TEST(TrafficBackend, ReportsCentresAndHeadingsInOurFrame) {
  auto backend = make_traffic_backend(BackendKind::kLibsumo);
  backend->start(straight_options());
  VehicleTypeSpec car;
  car.id = "car";
  car.length = 5.0;
  backend->add_vehicle_type(car);
  backend->add_vehicle(backend->add_route({"west"}), "car", 0, 100.0, 0.0);
  backend->step();
  const auto all = backend->all_vehicles();
  ASSERT_EQ(all.size(), 1u);
  // westbound: heading pi, front at 400 - 100 = 300 m, so the centre is 2.5 m further east
  EXPECT_NEAR(std::abs(all[0].box.heading), M_PI, 1e-6);
  EXPECT_NEAR(all[0].box.center.x(), 302.5, 0.3);
  EXPECT_NEAR(all[0].box.center.y(), 8.75, 1e-6);
  EXPECT_NEAR(all[0].box.length, 5.0, 1e-9);
}

TEST(TrafficBackend, OnlyOneLibsumoPerProcess) {
  auto a = make_traffic_backend(BackendKind::kLibsumo);
  a->start(straight_options());
  auto b = make_traffic_backend(BackendKind::kLibsumo);
  EXPECT_THROW(b->start(straight_options()), InputError);
  a->close();
  // after closing, a new one may start (and reload in place on a second start)
  b->start(straight_options(2));
  b->start(straight_options(3));
  b->step();
  b->close();
}

TEST(TrafficBackend, MissingSumoBinaryIsAClearError) {
  auto backend = make_traffic_backend(BackendKind::kTraci);
  auto o = straight_options();
  o.sumo_binary = "/nonexistent/sumo";
  try {
    backend->start(o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/sumo' not found"), std::string::npos) << e.what();
  }
}

TEST(TrafficBackend, PortInUseIsAClearError) {
  // occupy a port ourselves
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)), 0);
  ::listen(fd, 1);
  socklen_t len = sizeof(addr);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  const int port = ntohs(addr.sin_port);
  auto backend = make_traffic_backend(BackendKind::kTraci);
  auto o = straight_options();
  o.server_port = port;
  try {
    backend->start(o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("port " + std::to_string(port) + " is in use"), std::string::npos) << e.what();
  }
  ::close(fd);
}

TEST(TrafficBackend, ServerDyingMidEpisodeIsAnErrorNotAHang) {
  auto backend = make_traffic_backend(BackendKind::kTraci);
  backend->start(straight_options());
  backend->step();
  ASSERT_GT(backend->server_pid(), 0);
  ::kill(backend->server_pid(), SIGKILL);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (int k = 0; k < 10; ++k) backend->step();
    FAIL() << "expected a BackendError";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("SUMO server"), std::string::npos) << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
}

TEST(TrafficBackend, AttachesToARunningServer) {
  // a server the user started (as with sumo-gui --remote-port N), on another net
  const int port = find_free_port();
  const std::string log = make_temp_path("attach.log");
  const int pid = spawn_process({find_executable("sumo"), "-n", testing::net_path("single_lane"), "--remote-port",
                                 std::to_string(port), "--no-step-log", "true"},
                                log);
  auto backend = make_traffic_backend(BackendKind::kTraci);
  auto o = straight_options();
  o.attach_port = port;
  backend->start(o);  // loads our net into it
  VehicleTypeSpec car;
  car.id = "car";
  backend->add_vehicle_type(car);
  backend->add_vehicle(backend->add_route({"east"}), "car", 0, 50.0, 5.0);
  backend->step();
  backend->step();
  EXPECT_EQ(backend->all_vehicles().size(), 1u);
  backend->close();
  stop_process(pid);
}

// libsumo on the one-lane net with the ego inserted at `pos` m along edge ab, after one step
std::unique_ptr<TrafficBackend> single_lane_with_ego(double pos) {
  auto backend = make_traffic_backend(BackendKind::kLibsumo);
  auto o = straight_options();
  o.net_file = testing::net_path("single_lane");
  backend->start(o);
  add_ego_on_ab(backend.get(), pos);
  backend->step();
  return backend;
}

// A pose that does not map onto the ego's route (here 40 m beside its one-lane road, beyond the
// 10 m match radius) is not forced into SUMO: move_ego says so, and the stand-in stays on its
// route, moved by SUMO at the given speed (exact placements off the route made SUMO 1.15 abort).
TEST(TrafficBackend, EgoPoseOffItsRouteLeavesTheStandInOnTheRoute) {
  auto backend = single_lane_with_ego(50.0);
  ASSERT_TRUE(backend->ego_in_network());
  EXPECT_TRUE(backend->move_ego(Pose2{60.0, -1.75, 0.0}, 10.0, 4.515));
  backend->step();
  for (int k = 0; k < 5; ++k) {
    EXPECT_FALSE(backend->move_ego(Pose2{60.0 + k, 40.0, 0.0}, 10.0, 4.515));
    backend->step();
    EXPECT_TRUE(backend->ego_in_network());
  }
  // back on the road it is placed again
  EXPECT_TRUE(backend->move_ego(Pose2{70.0, -1.75, 0.0}, 10.0, 4.515));
  backend->step();
  EXPECT_TRUE(backend->ego_in_network());
}

TEST(TrafficBackend, EgoDroppedBySumoIsInsertedAgain) {
  auto backend = single_lane_with_ego(10.0);
  ASSERT_TRUE(backend->ego_in_network());
  // place it near the end of its one-edge route at speed and let SUMO move it: it arrives and
  // SUMO drops it (what happens when a step is not followed by a placement)
  backend->move_ego(Pose2{390.0, -1.75, 0.0}, 25.0, 4.515);
  for (int k = 0; k < 20 && backend->ego_in_network(); ++k) backend->step();
  EXPECT_FALSE(backend->ego_in_network());
  // the next placement puts it back
  backend->move_ego(Pose2{100.0, -1.75, 0.0}, 5.0, 4.515);
  backend->step();
  backend->move_ego(Pose2{100.5, -1.75, 0.0}, 5.0, 4.515);
  backend->step();
  EXPECT_TRUE(backend->ego_in_network());
}

// A dropped stand-in is not re-inserted while the ego is off its route: SUMO would put it at the
// route's start, a phantom car far from the ego. It comes back at the first pose that maps onto the
// route, and remove_ego works whether the stand-in is there or not.
TEST(TrafficBackend, DroppedStandInStaysOutWhileTheEgoIsOffItsRoute) {
  auto backend = single_lane_with_ego(10.0);
  backend->move_ego(Pose2{390.0, -1.75, 0.0}, 25.0, 4.515);
  for (int k = 0; k < 20 && backend->ego_in_network(); ++k) backend->step();
  ASSERT_FALSE(backend->ego_in_network());
  for (int k = 0; k < 5; ++k) {
    EXPECT_FALSE(backend->move_ego(Pose2{390.0 + k, 40.0, 0.0}, 10.0, 4.515));
    backend->step();
    EXPECT_FALSE(backend->ego_in_network()) << "placement " << k;
  }
  EXPECT_TRUE(backend->move_ego(Pose2{100.0, -1.75, 0.0}, 5.0, 4.515));
  backend->step();
  EXPECT_TRUE(backend->ego_in_network());
  EXPECT_FALSE(backend->move_ego(Pose2{100.0, 40.0, 0.0}, 5.0, 4.515));
  backend->step();
  EXPECT_TRUE(backend->ego_in_network());  // in the net: it stays on its route
  backend->remove_ego();
  EXPECT_FALSE(backend->ego_in_network());
  // and when the stand-in was taken out
  backend->add_ego(backend->add_route({"ab"}), "ego_type", 0, 10.0, 0.0);
  EXPECT_FALSE(backend->move_ego(Pose2{50.0, 40.0, 0.0}, 5.0, 4.515));
  backend->step();
  EXPECT_FALSE(backend->ego_in_network());
  EXPECT_NO_THROW(backend->remove_ego());
}

// The live view (sumo-gui over TraCI) opens at the asked size, shows the asked width of road around
// the ego, follows it and draws it in red. sumo-gui needs an X display: the test starts its own Xvfb (package xvfb), and
// is skipped outside CI when there is none (in CI a missing Xvfb is a failure).
TEST(TrafficBackend, GuiViewZoomsOntoTheEgoAndFollowsIt) {
  const std::string xvfb = find_executable("Xvfb");
  const std::string gui = find_executable("sumo-gui");
  if (xvfb.empty() || gui.empty()) {
    if (std::getenv("CI")) FAIL() << "CI needs Xvfb and sumo-gui for the GUI test (packages xvfb, sumo)";
    GTEST_SKIP() << "no Xvfb or sumo-gui on PATH (install xvfb to run the GUI test)";
  }
  // a display number no server holds (no lock file), from 90 + pid % 100 on
  int number = 90 + getpid() % 100;
  while (std::filesystem::exists("/tmp/.X" + std::to_string(number) + "-lock")) ++number;
  const std::string display = ":" + std::to_string(number);
  struct Server {
    int pid;
    ~Server() { stop_process(pid); }  // also when an assertion ends the test early
  } const x{spawn_process({xvfb, display, "-screen", "0", "1600x1200x24", "-nolisten", "tcp"}, make_temp_path("xvfb.log"))};
  // the display is up once its socket exists
  const std::string socket = "/tmp/.X11-unix/X" + std::to_string(number);
  for (int k = 0; k < 600 && !std::filesystem::exists(socket); ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(std::filesystem::exists(socket)) << "Xvfb " << display << " did not start";
  const char* old_display = std::getenv("DISPLAY");
  const std::string kept = old_display ? old_display : "";
  setenv("DISPLAY", display.c_str(), 1);
  {
    auto backend = make_traffic_backend(BackendKind::kTraci);
    auto o = straight_options();
    o.net_file = testing::net_path("single_lane");
    o.gui = true;
    o.gui_width_px = 1000;
    o.gui_height_px = 800;
    o.gui_view_width_m = 80.0;
    backend->start(o);
    add_ego_on_ab(backend.get(), 10.0);
    EXPECT_EQ(backend->gui_view().tracked, "");  // not yet: the ego enters the net at the next step
    // the view is set once the ego is in the net and the window is laid out (on a loaded machine
    // sumo-gui can take a few steps; the backend sets the boundary again until it holds)
    GuiView v;
    for (int k = 0; k < 60 && (k < 5 || v.tracked != "ego" || std::abs(v.width_m - 80.0) > 8.0); ++k) {
      backend->move_ego(Pose2{20.0 + k, -1.75, 0.0}, 10.0, 4.515);
      backend->step();
      v = backend->gui_view();
    }
    EXPECT_TRUE(v.has_view);
    EXPECT_GT(v.zoom, 100.0);                  // closer than the whole net (400 m long)
    EXPECT_NEAR(v.width_m, 80.0, 80.0 * 0.1);  // the asked width of road, within SUMO's fitting
    EXPECT_EQ(v.tracked, "ego");
    EXPECT_EQ(v.ego_rgba, (std::array<int, 4>{230, 30, 30, 255}));
    backend->close();
  }
  if (old_display) setenv("DISPLAY", kept.c_str(), 1);
  else unsetenv("DISPLAY");
}

TEST(TrafficBackend, UnsetLanePositionAndSpeedAreSumosDefaultsAndForeignHandlesAreRefused) {
  auto backend = make_traffic_backend(BackendKind::kLibsumo);
  backend->start(straight_options());
  VehicleTypeSpec car;
  car.id = "car";
  backend->add_vehicle_type(car);
  const RouteHandle east = backend->add_route({"east"});
  EXPECT_EQ(east.index, 0);
  // no lane, position or speed: SUMO's "best" lane, "base" position and "max" speed
  const VehicleHandle first = backend->add_vehicle(east, "car", std::nullopt, std::nullopt, std::nullopt);
  const VehicleHandle second = backend->add_vehicle(east, "car", 2, 200.0, 0.0);
  EXPECT_TRUE(first.valid());
  EXPECT_TRUE(first < second);
  backend->step();
  const auto cars = backend->all_vehicles();
  ASSERT_EQ(cars.size(), 2u);
  EXPECT_EQ(cars[0].handle.index, first.index);
  EXPECT_EQ(cars[1].handle.index, second.index);
  EXPECT_LT(cars[0].box.center.x(), 20.0);  // departs at the start of the edge
  EXPECT_GT(cars[0].speed, 0.0);            // at the most it can (not 0)
  EXPECT_NEAR(cars[1].box.center.x(), 200.0 - 0.5 * car.length, 0.5);
  EXPECT_EQ(cars[1].speed, 0.0);
  try {
    backend->add_vehicle(RouteHandle{5}, "car", 0, 10.0, 0.0);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("route handle 5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(backend->add_vehicle(RouteHandle{}, "car", 0, 10.0, 0.0), InputError);
  // vehicle handles this backend never made
  try {
    backend->set_frozen(VehicleHandle{7}, true);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle handle 7"), std::string::npos) << e.what();
  }
  EXPECT_THROW(backend->remove_vehicle(VehicleHandle{}), InputError);
  EXPECT_THROW(backend->move_vehicle(VehicleHandle{2}, Pose2{10.0, 0.0, 0.0}, 0.0, 4.5), InputError);
  backend->remove_vehicle(second);
  backend->step();
  EXPECT_EQ(backend->all_vehicles().size(), 1u);
  backend->close();
}

// SUMO's right of way on the checked-in T-intersection: the minor arm's left turn (s_in_1 ->
// :c_4_0) gives way to the main road, and closes while a main-road car approaches; the main
// road's straight link has the priority.
TEST(TrafficBackend, LinkRightIsSumosJunctionModel) {
  auto backend = make_traffic_backend(BackendKind::kLibsumo);
  auto options = straight_options();
  options.net_file = testing::net_path("t_intersection");
  backend->start(options);
  const auto minor = backend->link_right("s_in_1", ":c_4_0");
  ASSERT_TRUE(minor.has_value());
  EXPECT_TRUE(minor->open);
  EXPECT_FALSE(minor->has_priority);
  const auto& foes = minor->priority_foe_lanes;
  EXPECT_NE(std::find(foes.begin(), foes.end(), "w_in_1"), foes.end());
  EXPECT_NE(std::find(foes.begin(), foes.end(), "e_in_1"), foes.end());
  EXPECT_EQ(std::find(foes.begin(), foes.end(), "s_in_0"), foes.end());
  const auto major = backend->link_right("w_in_1", ":c_6_1");
  ASSERT_TRUE(major.has_value());
  EXPECT_TRUE(major->has_priority);
  EXPECT_TRUE(major->priority_foe_lanes.empty());
  EXPECT_FALSE(backend->link_right("s_in_1", ":c_6_1").has_value());
  EXPECT_FALSE(backend->link_right("no_such_lane", ":c_4_0").has_value());
  VehicleTypeSpec car;
  car.id = "car";
  car.max_speed = 13.89;
  backend->add_vehicle_type(car);
  backend->add_vehicle(backend->add_route({"w_in", "e_out"}), "car", 1, 90.0, 10.0);
  bool closed = false;
  for (int k = 0; k < 20 && !closed; ++k) {
    backend->step();
    closed = !backend->link_right("s_in_1", ":c_4_0")->open;
  }
  EXPECT_TRUE(closed) << "a car coming up to the junction on the main road left the minor link open";
  EXPECT_TRUE(backend->link_right("w_in_1", ":c_6_1")->open);
  backend->close();
}

TEST(TrafficBackend, MissingNetFile) {
  auto backend = make_traffic_backend(BackendKind::kLibsumo);
  auto o = straight_options();
  o.net_file = "/nonexistent.net.xml";
  EXPECT_THROW(backend->start(o), InputError);
}

TEST(TrafficBackend, SumoArgumentsHaveTheTaskSettings) {
  const auto args = sumo_arguments(straight_options(42));
  auto value = [&](const std::string& key) {
    for (size_t i = 0; i + 1 < args.size(); ++i)
      if (args[i] == key) return args[i + 1];
    return std::string("<missing>");
  };
  EXPECT_EQ(value("--step-length"), "0.10000000000000001");
  EXPECT_EQ(value("--seed"), "42");
  EXPECT_EQ(value("--collision.action"), "warn");
  EXPECT_EQ(value("--collision.check-junctions"), "true");
  EXPECT_EQ(value("--collision.mingap-factor"), "0");
  EXPECT_EQ(value("--time-to-teleport"), "-1");
  EXPECT_EQ(value("--no-step-log"), "true");
  EXPECT_EQ(parse_backend_kind("traci"), BackendKind::kTraci);
  EXPECT_THROW(parse_backend_kind("carla"), InputError);
}

}  // namespace
}  // namespace lidarad::cosim
