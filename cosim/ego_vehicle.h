// The ego car: an ODE multibody vehicle (chassis + four hinge2-suspended wheels on a flat ground
// plane) driven by MetaDrive's throttle/brake/steering semantics (spec §2).
#pragma once

#include <memory>
#include <random>

#include <Eigen/Core>

#include "core/action.h"
#include "cosim/geometry.h"

namespace lidarad::cosim {

/// Physical description of the ego car (immutable once an EgoVehicle is built). Defaults are
/// MetaDrive 0.4.3's DefaultVehicle (spec §2) unless marked "ODE model"; see docs/ego-and-lidar.md.
struct EgoVehicleParams {
  // ---- mass and geometry (MetaDrive) ----
  double mass = 1100.0;           ///< kg, total (chassis + 4 wheels)
  double wheel_mass = 15.0;       ///< kg, each wheel (ODE model): the chassis body gets
                                  ///< mass - 4 * wheel_mass = 1040 kg (Bullet's wheels are massless)
  double chassis_length = 4.515;  ///< m, box along the heading (also the footprint)
  double chassis_width = 1.852;   ///< m, box across the heading (also the footprint)
  double chassis_height = 1.19;   ///< m, box height (chassis inertia only; the box never collides)
  double wheel_radius = 0.313;    ///< m
  double front_axle = 1.052;      ///< m, front axle ahead of the vehicle centre
  double rear_axle = 1.417;       ///< m, rear axle behind the vehicle centre
  double half_track = 0.815;      ///< m, wheel centre to the vehicle's centre line
  double cg_above_axle = 0.25;    ///< m, chassis centre of mass above the wheel centres with the
                                  ///< springs unloaded (ODE model; ~0.5 m above ground at rest)

  // ---- controls (MetaDrive) ----
  double max_steering_deg = 40.0;    ///< deg, front-wheel angle at |steer| = 1
  double steering_rate = 10.0;       ///< rad/s, rate limit of the commanded front-wheel angle
                                     ///< (ODE model; MetaDrive sets the angle instantly)
  double max_engine_force = 800.0;   ///< N per wheel at acc = 1 (all 4 wheels driven)
  double max_brake_force = 130.0;    ///< Bullet brake value at acc = -1: N*s of rolling-friction
                                     ///< impulse per 0.02 s physics step, per wheel
  double rolling_brake = 2.0;        ///< Bullet brake value set while throttling / held at stop
  double brake_impulse_dt = 0.02;    ///< s, the Bullet step the brake impulses refer to
  double max_speed_kmh = 80.0;       ///< km/h, the engine force is 0 above this planar speed

  // ---- tyres and suspension ----
  double friction = 0.9;             ///< tyre-ground Coulomb friction coefficient
  /// friction along the wheel = friction * this. Default 2: Bullet's btRaycastVehicle scales the
  /// forward impulse by fwdFactor 0.5 in its slip test, so a braking tyre takes up to 2 mu N
  /// (docs/ego-and-lidar.md, "Braking"); 1 gives isotropic Coulomb friction.
  double longitudinal_friction_factor = 2.0;
  double suspension_stiffness = 40.0;  ///< 1/s^2, Bullet value; spring = this * mass (N/m)
  double suspension_travel = 0.15;     ///< m, compression beyond this hits a hard bump stop
  double damping_relaxation = 4.8;     ///< 1/s, Bullet value; extension damper = this * mass
  double damping_compression = 1.2;    ///< 1/s, Bullet value; compression damper = this * mass
  double tyre_stiffness = 5.0e5;       ///< N/m, radial contact stiffness (ODE model)
  double tyre_damping = 5.0e3;         ///< N*s/m, radial contact damping (ODE model)

  // ---- integration ----
  double substep_dt = 0.02;          ///< s, one substep() (MetaDrive physics_world_step_size)
  int ode_steps_per_substep = 1;     ///< ODE steps per substep (>= 1), for extra stability
  int quickstep_iterations = 0;      ///< 0: ODE's exact LCP solver dWorldStep (deterministic).
                                     ///< > 0: dWorldQuickStep with this many iterations: faster,
                                     ///< but it reorders constraints with ODE's global random
                                     ///< generator, so runs are not reproducible
  double gravity = 9.81;             ///< m/s^2

  /// MetaDrive's per-vehicle sampling: max_engine_force ~ U[750, 850] N and
  /// max_brake_force ~ U[80, 180]; every other field keeps its default.
  static EgoVehicleParams sample(std::mt19937_64& rng);

  /// Throws std::invalid_argument naming the first field out of its valid range.
  void validate() const;
};

/// A live ODE car. Owns its own dWorld and dSpace, so several instances may coexist in one
/// process (use each from one thread at a time). Only the wheels touch the ground plane z = 0;
/// the chassis collides with nothing (other vehicles are the caller's business).
///
/// Bodies: a box-inertia chassis and four wheel bodies (sphere geoms) on hinge2 joints whose
/// axis-1 suspension is a spring-damper made of ODE ERP/CFM (Bullet's numbers converted, see
/// docs/ego-and-lidar.md). Solver: dWorldStep (deterministic) once per substep by default.
/// Control follows MetaDrive's BaseVehicle._apply_throttle_brake on top of Bullet's
/// btRaycastVehicle: see apply(). State getters read the chassis body (vehicle centre = chassis
/// centre of mass in x/y).
class EgoVehicle {
 public:
  /// Validates `params`, builds the ODE bodies and joints, and resets to the origin at rest.
  explicit EgoVehicle(const EgoVehicleParams& params);
  ~EgoVehicle();
  EgoVehicle(const EgoVehicle&) = delete;
  EgoVehicle& operator=(const EgoVehicle&) = delete;

  /// Places the car at `pose` (vehicle centre on the ground plane, heading) with its springs at
  /// their static sag, wheels straight, the given speed along the heading (m/s, wheels rolling
  /// accordingly) and every other velocity zero. Controls are cleared (no engine, no brake,
  /// steering target 0) until the next apply().
  void reset(const Pose2& pose, double forward_speed);

  /// Sets the controls held for the following substeps (MetaDrive semantics, spec §2). Each
  /// component is clipped to [-1, 1]; throws std::invalid_argument if one is NaN or infinite.
  /// acc >= 0: engine force max_engine_force*acc per wheel (0 when the planar speed, checked here
  ///   once, exceeds max_speed_kmh) and brake rolling_brake.
  /// acc < 0: no engine; brake |acc|*max_brake_force, or rolling_brake when the forward speed is
  ///   below 0.01 m/s (no reverse).
  /// As in btRaycastVehicle::updateFriction, a brake acts only on a wheel whose engine force is 0.
  /// steer: front wheels servo to steer*max_steering_deg (positive = left); rear wheels locked.
  void apply(const Action& action);

  /// Advances the simulation by params().substep_dt seconds.
  void substep();

  /// Vehicle centre and heading (world frame).
  Pose2 pose() const;
  /// m/s, planar velocity of the vehicle centre (world frame).
  Eigen::Vector2d velocity() const;
  /// m/s, velocity component along the heading (negative when rolling backwards).
  double forward_speed() const;
  /// rad/s, signed yaw rate (counter-clockwise positive).
  double yaw_rate() const;
  /// m, height of the chassis centre of mass above the ground plane (about 0.50 m at rest).
  double ride_height() const;
  /// rad, mean current front-wheel angle relative to the chassis (left positive).
  double steering_angle() const;
  /// The chassis footprint (chassis_length x chassis_width) at the current pose.
  OrientedBox footprint() const;
  /// False if any body position or velocity has become NaN or infinite.
  bool is_finite() const;
  /// The parameters this car was built with.
  const EgoVehicleParams& params() const { return params_; }

 private:
  struct Ode;  // ODE handles and per-wheel data (defined in ego_vehicle.cpp)

  void ode_step(double h);
  void project_wheel_orientations();

  EgoVehicleParams params_;
  std::unique_ptr<Ode> ode_;

  // controls held between apply() calls
  double engine_force_ = 0.0;    ///< N per wheel
  double brake_ = 0.0;           ///< Bullet brake value per wheel
  double steer_target_ = 0.0;    ///< rad, front-wheel angle target (left positive)
  double steer_cmd_ = 0.0;       ///< rad, rate-limited commanded angle the steering stops hold
};

}  // namespace lidarad::cosim
