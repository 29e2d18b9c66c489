// Tests cosim/ego_vehicle.cpp on the real ODE model: acceleration, braking, turning radius,
// straight-line tracking, the speed cap, rest, robustness under random actions and the API
// contract (clipping, non-finite actions, parameter sampling, several instances).
#include "cosim/ego_vehicle.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace lidarad::cosim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kSubstepsPerEnvStep = 5;  // MetaDrive decision_repeat: one env step = 0.1 s

void env_step(EgoVehicle& car, const Action& a) {
  car.apply(a);
  for (int k = 0; k < kSubstepsPerEnvStep; ++k) car.substep();
}

TEST(EgoVehicleTest, FullThrottleFromRestMatchesEngineForce) {
  const EgoVehicleParams p;
  EgoVehicle car(p);
  for (int s = 0; s < 50; ++s) env_step(car, Action{1.0, 0.0});  // 5 s
  // F/m bound: 4 wheels * 800 N / 1100 kg * 5 s = 14.55 m/s. The spinning wheels' inertia
  // (I / r^2 = 7.5 kg each) takes about 3 %, so the band is [0.94, 1.0] of it.
  const double f_over_m = 4.0 * p.max_engine_force / p.mass * 5.0;
  EXPECT_GT(car.forward_speed(), 0.94 * f_over_m);
  EXPECT_LE(car.forward_speed(), f_over_m);
  EXPECT_GT(car.pose().x, 30.0);
}

TEST(EgoVehicleTest, HardBrakingFromTwentyStopsWithoutReversing) {
  EgoVehicle car(EgoVehicleParams{});
  car.reset(Pose2{}, 20.0);
  EXPECT_NEAR(car.forward_speed(), 20.0, 1e-9);
  double max_x = car.pose().x;
  int steps = 0;
  for (; steps < 60 && car.forward_speed() > 0.01; ++steps) {
    env_step(car, Action{-1.0, 0.0});
    max_x = std::max(max_x, car.pose().x);
  }
  ASSERT_LT(steps, 60) << "did not stop within 6 s";
  // Bullet's brake model (docs/ego-and-lidar.md, "Braking"): the brake caps the wheel's impulse
  // at 130 N*s per 0.02 s (6500 N per wheel), the slip test lets a tyre take 2 mu N. The loaded
  // front wheels are brake-limited, the unloaded rear ones friction-limited: ~14.2 m/s^2, 14.1 m
  // by hand. Band [12, 16] m (22.5 m with isotropic friction).
  EXPECT_GT(car.pose().x, 12.0);
  EXPECT_LT(car.pose().x, 16.0);
  // keep braking: the car settles, the chassis only rocks back on its springs (< 3 cm; the
  // rebound after the 1.4 g stop peaks at -0.11 m/s at the chassis centre)
  for (int s = 0; s < 30; ++s) {
    env_step(car, Action{-1.0, 0.0});
    max_x = std::max(max_x, car.pose().x);
    EXPECT_GT(car.forward_speed(), -0.15);
  }
  EXPECT_LT(max_x - car.pose().x, 0.03);
  EXPECT_LT(std::abs(car.forward_speed()), 0.01);
}

TEST(EgoVehicleTest, SlowSteadyTurnMatchesKinematicBicycle) {
  const EgoVehicleParams p;
  EgoVehicle car(p);
  car.reset(Pose2{}, 3.0);
  for (int s = 0; s < 80; ++s) {
    env_step(car, Action{car.forward_speed() < 3.0 ? 0.15 : 0.0, 0.3});
  }
  const double delta = 0.3 * p.max_steering_deg * kPi / 180.0;
  EXPECT_NEAR(car.steering_angle(), delta, 1e-3);
  EXPECT_GT(car.yaw_rate(), 0.0);  // positive steer turns left
  // kinematic bicycle: rear axle on radius L / tan(delta), the centre sqrt(R^2 + b^2)
  const double wheelbase = p.front_axle + p.rear_axle;
  const double r_rear = wheelbase / std::tan(delta);
  const double r_centre = std::hypot(r_rear, p.rear_axle);
  const double r_measured = car.forward_speed() / car.yaw_rate();
  EXPECT_NEAR(r_measured / r_centre, 1.0, 0.15) << "R = " << r_measured << " m";
}

TEST(EgoVehicleTest, ZeroSteerDrivesStraightForHundredMetres) {
  EgoVehicle car(EgoVehicleParams{});
  car.reset(Pose2{0.0, 0.0, 0.0}, 0.0);
  while (car.pose().x < 100.0) env_step(car, Action{1.0, 0.0});
  EXPECT_LT(std::abs(car.pose().y), 0.05);
  EXPECT_LT(std::abs(car.pose().heading), 1e-3);
}

TEST(EgoVehicleTest, StraightLineAlongAnArbitraryHeading) {
  EgoVehicle car(EgoVehicleParams{});
  const Pose2 start{10.0, -4.0, 2.3};
  car.reset(start, 15.0);
  for (int s = 0; s < 50; ++s) env_step(car, Action{0.5, 0.0});
  const Pose2 q = car.pose();
  const double lateral = -(q.x - start.x) * std::sin(start.heading) +
                         (q.y - start.y) * std::cos(start.heading);
  EXPECT_LT(std::abs(lateral), 0.05);
  EXPECT_NEAR(wrap_angle(q.heading - start.heading), 0.0, 1e-3);
  EXPECT_GT(car.forward_speed(), 15.0);
}

TEST(EgoVehicleTest, EngineCutsAtMaxSpeed) {
  EgoVehicle car(EgoVehicleParams{});
  double max_kmh = 0.0;
  for (int s = 0; s < 300; ++s) {  // 30 s of full throttle
    env_step(car, Action{1.0, 0.0});
    max_kmh = std::max(max_kmh, car.forward_speed() * 3.6);
  }
  EXPECT_LE(max_kmh, 82.0);
  EXPECT_GE(car.forward_speed() * 3.6, 78.0);
}

TEST(EgoVehicleTest, RestStaysAtRest) {
  EgoVehicle car(EgoVehicleParams{});
  const Pose2 start{3.0, 4.0, -1.0};
  car.reset(start, 0.0);
  for (int s = 0; s < 50; ++s) {  // 5 s, first without controls, then with a zero action
    if (s >= 25) car.apply(Action{0.0, 0.0});
    for (int k = 0; k < kSubstepsPerEnvStep; ++k) car.substep();
  }
  const Pose2 q = car.pose();
  EXPECT_NEAR(q.x, start.x, 1e-3);
  EXPECT_NEAR(q.y, start.y, 1e-3);
  EXPECT_NEAR(q.heading, start.heading, 1e-4);
  EXPECT_LT(car.velocity().norm(), 1e-3);
  EXPECT_LT(std::abs(car.yaw_rate()), 1e-4);
}

TEST(EgoVehicleTest, ResetPlacesTheCarAtItsStaticSag) {
  const EgoVehicleParams p;
  EgoVehicle car(p);
  car.reset(Pose2{}, 0.0);
  const double z0 = car.ride_height();
  // the chassis sits below its unloaded height by about the mean spring sag (~5.8 cm)
  EXPECT_NEAR(z0, p.wheel_radius + p.cg_above_axle - 0.058, 0.01);
  for (int k = 0; k < 100; ++k) car.substep();
  EXPECT_NEAR(car.ride_height(), z0, 2e-4);  // no settling motion
}

TEST(EgoVehicleTest, SuspensionTravelIsAHardBumpStop) {
  // Travel shorter than the static sag (6.7 / 4.9 cm): the car rests on its bump stops, higher
  // than on its springs, and hard braking cannot push the nose further down.
  EgoVehicleParams p;
  EgoVehicle free_car(p);
  p.suspension_travel = 0.02;
  EgoVehicle stopped(p);
  for (int k = 0; k < 100; ++k) {
    free_car.substep();
    stopped.substep();
  }
  EXPECT_GT(stopped.ride_height() - free_car.ride_height(), 0.025);
  const double resting = stopped.ride_height();
  stopped.reset(Pose2{}, 15.0);
  double lowest = 1e9;
  for (int s = 0; s < 10; ++s) {
    env_step(stopped, Action{-1.0, 0.0});
    lowest = std::min(lowest, stopped.ride_height());
  }
  EXPECT_GT(lowest, resting - 0.01);
}

TEST(EgoVehicleTest, StoppingDistanceFollowsTheBrakeForceAndTheFrictionModel) {
  // From 20 m/s with acc = -1 (docs/ego-and-lidar.md, "Braking"). MetaDrive samples
  // max_brake_force in [80, 180]. At 80 (4000 N per wheel) the wheels are brake-limited except the
  // unloaded rear ones: ~10.9 m/s^2, 18.3 m by hand; at 180 (9000 N) the tyres' 2 mu N limits:
  // ~17.6 m/s^2, 11.4 m by hand (our car: 18.4 and 12.5 m). With longitudinal_friction_factor 1
  // the locked tyres slide at mu = 0.9: v^2 / (2 mu g) = 22.7 m.
  struct Case {
    double brake;
    double factor;
    double lo, hi;  // m
  };
  for (const Case c : {Case{80.0, 2.0, 16.5, 20.0}, Case{180.0, 2.0, 11.0, 13.5}, Case{130.0, 1.0, 20.0, 26.0}}) {
    EgoVehicleParams p;
    p.max_brake_force = c.brake;
    p.longitudinal_friction_factor = c.factor;
    EgoVehicle car(p);
    car.reset(Pose2{}, 20.0);
    for (int s = 0; s < 60 && car.forward_speed() > 0.01; ++s) env_step(car, Action{-1.0, 0.0});
    EXPECT_GT(car.pose().x, c.lo) << "brake " << c.brake << ", factor " << c.factor;
    EXPECT_LT(car.pose().x, c.hi) << "brake " << c.brake << ", factor " << c.factor;
  }
}

TEST(EgoVehicleTest, ResetRollsAtTheGivenSpeed) {
  EgoVehicle car(EgoVehicleParams{});
  car.reset(Pose2{0.0, 0.0, kPi / 2}, 10.0);
  EXPECT_NEAR(car.velocity().x(), 0.0, 1e-9);
  EXPECT_NEAR(car.velocity().y(), 10.0, 1e-9);
  for (int k = 0; k < 10; ++k) car.substep();  // 0.2 s coasting, no controls yet
  EXPECT_NEAR(car.forward_speed(), 10.0, 0.02);
  EXPECT_NEAR(car.pose().y, 2.0, 0.01);
}

TEST(EgoVehicleTest, RandomActionsStayFinite) {
  EgoVehicle car(EgoVehicleParams{});
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int s = 0; s < 10000; ++s) {
    env_step(car, Action{u(rng), u(rng)});
    if (s % 997 == 0) car.reset(Pose2{0.0, 0.0, u(rng)}, 20.0 * std::abs(u(rng)));
    ASSERT_TRUE(car.is_finite()) << "step " << s;
    ASSERT_LE(car.velocity().norm(), 30.0) << "step " << s;
    ASSERT_LE(std::abs(car.steering_angle()), 40.0 * kPi / 180.0 + 1e-3) << "step " << s;
  }
}

TEST(EgoVehicleTest, SteeringIsClippedAndFollowsTheSign) {
  const EgoVehicleParams p;
  EgoVehicle car(p);
  car.reset(Pose2{}, 5.0);
  env_step(car, Action{0.0, 3.0});  // clipped to +1
  env_step(car, Action{0.0, 3.0});
  EXPECT_NEAR(car.steering_angle(), p.max_steering_deg * kPi / 180.0, 1e-3);
  EXPECT_GT(car.yaw_rate(), 0.0);
  for (int s = 0; s < 3; ++s) env_step(car, Action{0.0, -1.0});
  EXPECT_NEAR(car.steering_angle(), -p.max_steering_deg * kPi / 180.0, 1e-3);
  EXPECT_LT(car.yaw_rate(), 0.0);
}

TEST(EgoVehicleTest, ThrottleIsClipped) {
  EgoVehicle a(EgoVehicleParams{});
  EgoVehicle b(EgoVehicleParams{});
  for (int s = 0; s < 10; ++s) {
    env_step(a, Action{1.0, 0.0});
    env_step(b, Action{7.0, 0.0});
  }
  EXPECT_DOUBLE_EQ(a.forward_speed(), b.forward_speed());
}

TEST(EgoVehicleTest, NonFiniteActionThrows) {
  EgoVehicle car(EgoVehicleParams{});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(car.apply(Action{nan, 0.0}), std::invalid_argument);
  EXPECT_THROW(car.apply(Action{0.0, inf}), std::invalid_argument);
  EXPECT_THROW(car.reset(Pose2{nan, 0.0, 0.0}, 0.0), std::invalid_argument);
  EXPECT_TRUE(car.is_finite());
}

TEST(EgoVehicleTest, FootprintIsTheChassisBoxAtThePose) {
  const EgoVehicleParams p;
  EgoVehicle car(p);
  car.reset(Pose2{1.0, 2.0, 0.5}, 0.0);
  const OrientedBox f = car.footprint();
  EXPECT_NEAR(f.center.x(), 1.0, 1e-9);
  EXPECT_NEAR(f.center.y(), 2.0, 1e-9);
  EXPECT_NEAR(f.heading, 0.5, 1e-9);
  EXPECT_EQ(f.length, p.chassis_length);
  EXPECT_EQ(f.width, p.chassis_width);
}

TEST(EgoVehicleTest, SampleDrawsMetaDriveForceRanges) {
  std::mt19937_64 rng(1);
  double min_engine = 1e9, max_engine = 0.0, min_brake = 1e9, max_brake = 0.0;
  for (int i = 0; i < 200; ++i) {
    const EgoVehicleParams p = EgoVehicleParams::sample(rng);
    min_engine = std::min(min_engine, p.max_engine_force);
    max_engine = std::max(max_engine, p.max_engine_force);
    min_brake = std::min(min_brake, p.max_brake_force);
    max_brake = std::max(max_brake, p.max_brake_force);
    EXPECT_EQ(p.mass, EgoVehicleParams{}.mass);
  }
  EXPECT_GE(min_engine, 750.0);
  EXPECT_LE(max_engine, 850.0);
  EXPECT_GE(min_brake, 80.0);
  EXPECT_LE(max_brake, 180.0);
  EXPECT_GT(max_engine - min_engine, 80.0);  // actually spread over the range
  EXPECT_GT(max_brake - min_brake, 80.0);
}

TEST(EgoVehicleTest, InvalidParamsThrow) {
  EgoVehicleParams p;
  p.mass = -1.0;
  EXPECT_THROW(EgoVehicle{p}, std::invalid_argument);
  p = EgoVehicleParams{};
  p.wheel_mass = 300.0;  // 4 wheels heavier than the car
  EXPECT_THROW(EgoVehicle{p}, std::invalid_argument);
  p = EgoVehicleParams{};
  p.ode_steps_per_substep = 0;
  EXPECT_THROW(EgoVehicle{p}, std::invalid_argument);
  p = EgoVehicleParams{};
  p.substep_dt = std::nan("");
  EXPECT_THROW(EgoVehicle{p}, std::invalid_argument);
}

TEST(EgoVehicleTest, InstancesAreIndependentAndDeterministic) {
  EgoVehicle a(EgoVehicleParams{});
  EgoVehicle b(EgoVehicleParams{});
  for (int s = 0; s < 30; ++s) {
    env_step(a, Action{0.8, 0.2});
    {
      EgoVehicle other(EgoVehicleParams{});  // created and destroyed in between
      env_step(other, Action{-1.0, -1.0});
    }
    env_step(b, Action{0.8, 0.2});
  }
  EXPECT_EQ(a.pose().x, b.pose().x);
  EXPECT_EQ(a.pose().y, b.pose().y);
  EXPECT_EQ(a.pose().heading, b.pose().heading);
  EXPECT_GT(a.pose().x, 5.0);
}

TEST(EgoVehicleTest, FinerOdeStepsAgreeWithTheDefault) {
  EgoVehicleParams fine;
  fine.ode_steps_per_substep = 4;
  EgoVehicle a(EgoVehicleParams{});
  EgoVehicle b(fine);
  for (int s = 0; s < 30; ++s) {
    env_step(a, Action{1.0, 0.3});
    env_step(b, Action{1.0, 0.3});
  }
  EXPECT_NEAR(a.forward_speed(), b.forward_speed(), 0.05 * b.forward_speed());
  EXPECT_NEAR(a.pose().x, b.pose().x, 0.5);
  EXPECT_NEAR(a.pose().y, b.pose().y, 0.5);
}

}  // namespace
}  // namespace lidarad::cosim
