#include "cosim/ego_vehicle.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <ode/ode.h>

namespace lidarad::cosim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStopSpeed = 0.01;        // m/s, MetaDrive's DEADZONE: below it braking holds
constexpr double kSteeringStopErp = 0.8;    // steering stops close 80 % of their error per step
constexpr double kWorldCfm = 1e-7;         // ODE global constraint force mixing (rigid joints)
constexpr double kWorldErp = 0.2;          // ODE global error reduction

// dInitODE2 must run once per process before any ODE call; a function-local static does it once,
// thread-safely. dAllocateODEDataForThread is cheap and idempotent, so every constructor calls it.
void ensure_ode_initialised() {
  static const bool initialised = [] {
    dInitODE2(0);
    return true;
  }();
  (void)initialised;
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void to_ode(const Eigen::Matrix3d& m, dMatrix3 out) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out[r * 4 + c] = m(r, c);
    out[r * 4 + 3] = 0.0;
  }
}

Eigen::Vector3d vec(const dReal* v) { return {v[0], v[1], v[2]}; }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("EgoVehicleParams: " + what);
}

// ODE ERP/CFM that make a constraint act as a spring k (N/m) with damper c (N*s/m) for step h (s)
// (ODE manual, "Joint error and the ERP" / "Soft constraint and CFM").
struct SoftParams {
  double erp;
  double cfm;
};
SoftParams spring_damper(double k, double c, double h) {
  return {h * k / (h * k + c), 1.0 / (h * k + c)};
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// parameters

EgoVehicleParams EgoVehicleParams::sample(std::mt19937_64& rng) {
  EgoVehicleParams p;
  p.max_engine_force = std::uniform_real_distribution<double>(750.0, 850.0)(rng);
  p.max_brake_force = std::uniform_real_distribution<double>(80.0, 180.0)(rng);
  return p;
}

void EgoVehicleParams::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  require(positive(mass), "mass must be > 0 kg");
  require(positive(wheel_mass) && 4.0 * wheel_mass < mass,
          "wheel_mass must be > 0 kg and 4 * wheel_mass < mass");
  require(positive(chassis_length) && positive(chassis_width) && positive(chassis_height),
          "chassis_length/width/height must be > 0 m");
  require(positive(wheel_radius), "wheel_radius must be > 0 m");
  require(positive(front_axle) && positive(rear_axle), "front_axle and rear_axle must be > 0 m");
  require(positive(half_track), "half_track must be > 0 m");
  require(non_negative(cg_above_axle), "cg_above_axle must be >= 0 m");
  require(positive(max_steering_deg) && max_steering_deg < 90.0,
          "max_steering_deg must be in (0, 90) deg");
  require(positive(steering_rate), "steering_rate must be > 0 rad/s");
  require(non_negative(max_engine_force), "max_engine_force must be >= 0 N");
  require(non_negative(max_brake_force), "max_brake_force must be >= 0");
  require(non_negative(rolling_brake), "rolling_brake must be >= 0");
  require(positive(brake_impulse_dt), "brake_impulse_dt must be > 0 s");
  require(positive(max_speed_kmh), "max_speed_kmh must be > 0 km/h");
  require(non_negative(friction), "friction must be >= 0");
  require(positive(longitudinal_friction_factor), "longitudinal_friction_factor must be > 0");
  require(positive(suspension_stiffness), "suspension_stiffness must be > 0 1/s^2");
  require(positive(suspension_travel), "suspension_travel must be > 0 m");
  require(non_negative(damping_relaxation) && non_negative(damping_compression),
          "damping_relaxation/compression must be >= 0 1/s");
  require(positive(tyre_stiffness), "tyre_stiffness must be > 0 N/m");
  require(non_negative(tyre_damping), "tyre_damping must be >= 0 N*s/m");
  require(positive(substep_dt), "substep_dt must be > 0 s");
  require(ode_steps_per_substep >= 1, "ode_steps_per_substep must be >= 1");
  require(quickstep_iterations >= 0, "quickstep_iterations must be >= 0 (0 = dWorldStep)");
  require(non_negative(gravity), "gravity must be >= 0 m/s^2");
}

// ----------------------------------------------------------------------------------------------
// ODE state

struct EgoVehicle::Ode {
  struct Wheel {
    dBodyID body = nullptr;
    dGeomID geom = nullptr;
    dJointID joint = nullptr;  // hinge2: body1 = chassis, body2 = wheel
    bool front = false;
    double lever_x = 0.0;  // m, axle position along the chassis (front +, rear -)
    double lever_y = 0.0;  // m, wheel position across the chassis (left +)
    double sag = 0.0;      // m, static spring compression
    Eigen::Vector3d settled = Eigen::Vector3d::Zero();  // m, settled centre, vehicle frame
  };

  dWorldID world = nullptr;
  dSpaceID space = nullptr;
  dGeomID ground = nullptr;
  dJointGroupID contacts = nullptr;
  dBodyID chassis = nullptr;
  std::array<Wheel, 4> wheels;  // front-left, front-right, rear-left, rear-right

  // settled configuration in the vehicle frame (origin on the ground under the centre)
  double settled_height = 0.0;  // m, chassis centre of mass height
  double settled_pitch = 0.0;   // rad, nose-down rotation about the vehicle's y axis

  double spring_k = 0.0;     // N/m, per wheel
  double damp_relax = 0.0;   // N*s/m, per wheel, extension
  double damp_comp = 0.0;    // N*s/m, per wheel, compression

  ~Ode() {
    if (contacts) dJointGroupDestroy(contacts);
    if (space) dSpaceDestroy(space);  // destroys the geoms it holds
    if (world) dWorldDestroy(world);  // destroys bodies and joints
  }
};

EgoVehicle::EgoVehicle(const EgoVehicleParams& params) : params_(params) {
  params_.validate();
  ensure_ode_initialised();
  ode_ = std::make_unique<Ode>();
  Ode& o = *ode_;
  const EgoVehicleParams& p = params_;

  o.world = dWorldCreate();
  dWorldSetGravity(o.world, 0.0, 0.0, -p.gravity);
  dWorldSetERP(o.world, kWorldErp);
  dWorldSetCFM(o.world, kWorldCfm);
  if (p.quickstep_iterations > 0) dWorldSetQuickStepNumIterations(o.world, p.quickstep_iterations);
  o.space = dSimpleSpaceCreate(nullptr);
  o.ground = dCreatePlane(o.space, 0.0, 0.0, 1.0, 0.0);
  o.contacts = dJointGroupCreate(0);

  // Bullet scales stiffness and damping by the chassis mass, which in MetaDrive is the whole car
  // (Bullet's raycast wheels are massless): k = stiffness * mass, c = damping * mass, per wheel
  o.spring_k = p.suspension_stiffness * p.mass;
  o.damp_relax = p.damping_relaxation * p.mass;
  o.damp_comp = p.damping_compression * p.mass;

  // chassis: a box-inertia body at its centre of mass
  const double chassis_mass = p.mass - 4.0 * p.wheel_mass;
  o.chassis = dBodyCreate(o.world);
  dMass m;
  dMassSetBoxTotal(&m, chassis_mass, p.chassis_length, p.chassis_width, p.chassis_height);
  dBodySetMass(o.chassis, &m);
  const double build_height = p.wheel_radius + p.cg_above_axle;  // unloaded, for the joints
  dBodySetPosition(o.chassis, 0.0, 0.0, build_height);

  // static loads: the chassis weight splits over the axles by lever arms
  const double wheelbase = p.front_axle + p.rear_axle;
  const double front_share = p.rear_axle / wheelbase;
  const double g = p.gravity;
  const double load_front = chassis_mass * g * front_share / 2.0;          // N per front wheel
  const double load_rear = chassis_mass * g * (1.0 - front_share) / 2.0;   // N per rear wheel

  for (int i = 0; i < 4; ++i) {
    Ode::Wheel& w = o.wheels[i];
    w.front = i < 2;
    w.lever_x = w.front ? p.front_axle : -p.rear_axle;
    w.lever_y = (i % 2 == 0) ? p.half_track : -p.half_track;
    // a spring compressed beyond its travel rests on the bump stop
    w.sag = std::min((w.front ? load_front : load_rear) / o.spring_k, p.suspension_travel);

    w.body = dBodyCreate(o.world);
    dMass wm;
    dMassSetCylinderTotal(&wm, p.wheel_mass, 2, p.wheel_radius, 0.25);  // axis along body y
    dBodySetMass(w.body, &wm);
    dBodySetPosition(w.body, w.lever_x, w.lever_y, p.wheel_radius);
    dBodySetGyroscopicMode(w.body, 0);  // Bullet's raycast wheels have no gyroscopic effect
    w.geom = dCreateSphere(o.space, p.wheel_radius);
    dGeomSetBody(w.geom, w.body);

    w.joint = dJointCreateHinge2(o.world, nullptr);
    dJointAttach(w.joint, o.chassis, w.body);
    dJointSetHinge2Anchor(w.joint, w.lever_x, w.lever_y, p.wheel_radius);
    const dReal axis1[4] = {0.0, 0.0, 1.0, 0.0};  // steering / suspension axis, chassis up
    const dReal axis2[4] = {0.0, 1.0, 0.0, 0.0};  // spin axis, chassis left
    dJointSetHinge2Axes(w.joint, axis1, axis2);
    // steering is held by coincident stops (an unbounded, cheap LCP row) that apply() and
    // ode_step() move; the rear wheels keep theirs at 0
    dJointSetHinge2Param(w.joint, dParamLoStop, 0.0);
    dJointSetHinge2Param(w.joint, dParamHiStop, 0.0);
    dJointSetHinge2Param(w.joint, dParamStopERP, kSteeringStopErp);
  }

  // settled pose: wheel centre height = radius - tyre deflection; spring compressed by its sag
  // along the (pitched) chassis z axis. Solve the front and rear conditions
  //   zc - a_i sin(t) + (sag_i - h) cos(t) = z_i
  // for the centre height zc and the nose-down pitch t (a_i: axle lever, h: cg_above_axle).
  const Ode::Wheel& wf = o.wheels[0];
  const Ode::Wheel& wr = o.wheels[2];
  const double z_front = p.wheel_radius - (load_front + p.wheel_mass * g) / p.tyre_stiffness;
  const double z_rear = p.wheel_radius - (load_rear + p.wheel_mass * g) / p.tyre_stiffness;
  double pitch = 0.0;
  for (int it = 0; it < 8; ++it) {
    pitch = std::asin(((wf.sag - wr.sag) * std::cos(pitch) - (z_front - z_rear)) / wheelbase);
  }
  o.settled_pitch = pitch;
  o.settled_height = z_front + wf.lever_x * std::sin(pitch) - (wf.sag - p.cg_above_axle) *
                                                                  std::cos(pitch);
  const Eigen::Matrix3d r_pitch = Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()).matrix();
  for (Ode::Wheel& w : o.wheels) {
    const Eigen::Vector3d anchor =
        Eigen::Vector3d(0.0, 0.0, o.settled_height) +
        r_pitch * Eigen::Vector3d(w.lever_x, w.lever_y, -p.cg_above_axle);
    w.settled = anchor + w.sag * r_pitch.col(2);
  }

  reset(Pose2{}, 0.0);
}

EgoVehicle::~EgoVehicle() = default;

void EgoVehicle::reset(const Pose2& pose, double forward_speed) {
  if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.heading) ||
      !std::isfinite(forward_speed)) {
    throw std::invalid_argument("EgoVehicle::reset: pose and forward_speed must be finite");
  }
  Ode& o = *ode_;
  const EgoVehicleParams& p = params_;
  dJointGroupEmpty(o.contacts);

  const Eigen::Matrix3d r_yaw =
      Eigen::AngleAxisd(pose.heading, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Matrix3d rot =
      r_yaw * Eigen::AngleAxisd(o.settled_pitch, Eigen::Vector3d::UnitY()).matrix();
  dMatrix3 r;
  to_ode(rot, r);
  const Eigen::Vector3d origin(pose.x, pose.y, 0.0);
  const Eigen::Vector3d v = forward_speed * r_yaw.col(0);

  const auto place = [&](dBodyID b, const Eigen::Vector3d& pos) {
    dBodySetPosition(b, pos.x(), pos.y(), pos.z());
    dBodySetRotation(b, r);
    dBodySetLinearVel(b, v.x(), v.y(), v.z());
    dBodySetAngularVel(b, 0.0, 0.0, 0.0);
    dBodySetForce(b, 0.0, 0.0, 0.0);
    dBodySetTorque(b, 0.0, 0.0, 0.0);
  };
  place(o.chassis, origin + Eigen::Vector3d(0.0, 0.0, o.settled_height));
  const Eigen::Vector3d spin = (forward_speed / p.wheel_radius) * rot.col(1);
  for (Ode::Wheel& w : o.wheels) {
    place(w.body, origin + r_yaw * w.settled);
    dBodySetAngularVel(w.body, spin.x(), spin.y(), spin.z());
  }
  engine_force_ = 0.0;
  brake_ = 0.0;
  steer_target_ = 0.0;
  steer_cmd_ = 0.0;
}

void EgoVehicle::apply(const Action& action) {
  action.check_finite("EgoVehicle::apply");
  const double acc = std::clamp(action.acc, -1.0, 1.0);
  const double steer = std::clamp(action.steer, -1.0, 1.0);
  const EgoVehicleParams& p = params_;
  steer_target_ = steer * p.max_steering_deg * kPi / 180.0;
  if (acc >= 0.0) {
    brake_ = p.rolling_brake;
    const double speed_kmh = velocity().norm() * 3.6;
    engine_force_ = speed_kmh > p.max_speed_kmh ? 0.0 : p.max_engine_force * acc;
  } else {
    engine_force_ = 0.0;
    brake_ = forward_speed() < kStopSpeed ? p.rolling_brake : -acc * p.max_brake_force;
  }
}

void EgoVehicle::substep() {
  const int n = params_.ode_steps_per_substep;
  const double h = params_.substep_dt / n;
  for (int i = 0; i < n; ++i) ode_step(h);
}

void EgoVehicle::ode_step(double h) {
  Ode& o = *ode_;
  const EgoVehicleParams& p = params_;
  const SoftParams tyre = spring_damper(p.tyre_stiffness, p.tyre_damping, h);
  const double max_change = p.steering_rate * h;
  steer_cmd_ += std::clamp(steer_target_ - steer_cmd_, -max_change, max_change);
  const double brake_torque = brake_ / p.brake_impulse_dt * p.wheel_radius;  // N*m per wheel
  const double drive_torque = engine_force_ * p.wheel_radius;                // N*m per wheel
  // ODE hinge2 sign conventions: the joint angle, its motor velocity and the torques of
  // dJointAddHinge2Torques are those of body 1 (chassis) relative to body 2 (wheel), so a left
  // steer (wheel turned counter-clockwise) is a negative angle 1 and forward drive (wheel spinning
  // about +axis2) a negative torque 2.

  for (Ode::Wheel& w : o.wheels) {
    dVector3 a1, a2, axis1, axis2;
    dJointGetHinge2Anchor(w.joint, a1);   // on the chassis
    dJointGetHinge2Anchor2(w.joint, a2);  // wheel centre
    dJointGetHinge2Axis1(w.joint, axis1);
    dJointGetHinge2Axis2(w.joint, axis2);
    const Eigen::Vector3d up = vec(axis1);
    const Eigen::Vector3d spin_axis = vec(axis2);

    // suspension: compression along the chassis z axis and its rate choose Bullet's damper
    const double compression = (vec(a2) - vec(a1)).dot(up);
    dVector3 va1;
    dBodyGetPointVel(o.chassis, a1[0], a1[1], a1[2], va1);
    const double rate = (vec(dBodyGetLinearVel(w.body)) - vec(va1)).dot(up);
    const SoftParams susp =
        spring_damper(o.spring_k, rate > 0.0 ? o.damp_comp : o.damp_relax, h);
    dJointSetHinge2Param(w.joint, dParamSuspensionERP, susp.erp);
    dJointSetHinge2Param(w.joint, dParamSuspensionCFM, susp.cfm);
    if (compression > p.suspension_travel) {  // bump stop: frictionless one-sided contact
      dContact stop{};
      stop.surface.mode = 0;
      stop.surface.mu = 0.0;
      stop.geom.pos[0] = a2[0];
      stop.geom.pos[1] = a2[1];
      stop.geom.pos[2] = a2[2];
      stop.geom.normal[0] = up.x();  // pushes the chassis (body 1) up, the wheel down
      stop.geom.normal[1] = up.y();
      stop.geom.normal[2] = up.z();
      stop.geom.depth = compression - p.suspension_travel;
      dJointAttach(dJointCreateContact(o.world, o.contacts, &stop), o.chassis, w.body);
    }

    // tyre-ground contact, friction directions along and across the wheel
    dContact c{};
    if (dCollide(w.geom, o.ground, 1, &c.geom, sizeof(dContact)) > 0) {
      Eigen::Vector3d forward = spin_axis.cross(Eigen::Vector3d::UnitZ());
      const double fn = forward.norm();
      forward = fn > 1e-9 ? Eigen::Vector3d(forward / fn) : Eigen::Vector3d::UnitX();
      c.surface.mode = dContactApprox1 | dContactFDir1 | dContactSoftERP | dContactSoftCFM |
                       dContactMu2;
      c.surface.mu = p.friction * p.longitudinal_friction_factor;
      c.surface.mu2 = p.friction;
      c.surface.soft_erp = tyre.erp;
      c.surface.soft_cfm = tyre.cfm;
      c.fdir1[0] = forward.x();
      c.fdir1[1] = forward.y();
      c.fdir1[2] = forward.z();
      dJointAttach(dJointCreateContact(o.world, o.contacts, &c), w.body, nullptr);
    }

    // steering: both front stops sit at the rate-limited commanded angle
    if (w.front) {
      const double lo = dJointGetHinge2Param(w.joint, dParamLoStop);
      const double target = -steer_cmd_;  // ODE angle 1 is chassis relative to wheel
      if (target >= lo) {
        dJointSetHinge2Param(w.joint, dParamHiStop, target);
        dJointSetHinge2Param(w.joint, dParamLoStop, target);
      } else {
        dJointSetHinge2Param(w.joint, dParamLoStop, target);
        dJointSetHinge2Param(w.joint, dParamHiStop, target);
      }
    }

    // engine torque or brake (Bullet: a brake only acts while the engine force is 0)
    if (engine_force_ != 0.0) {
      dJointSetHinge2Param(w.joint, dParamFMax2, 0.0);
      dJointAddHinge2Torques(w.joint, 0.0, -drive_torque);
    } else {
      dJointSetHinge2Param(w.joint, dParamVel2, 0.0);
      dJointSetHinge2Param(w.joint, dParamFMax2, brake_torque);
    }
  }

  if (p.quickstep_iterations > 0) {
    dWorldQuickStep(o.world, h);
  } else {
    dWorldStep(o.world, h);
  }
  dJointGroupEmpty(o.contacts);
  project_wheel_orientations();
}

// A wheel turns up to ~1.5 rad per 0.02 s step at 80 km/h. ODE integrates orientation to first
// order, so one large spin step mixed with the small chassis/steering rotation tilts the wheel's
// axle off its joint (a coning error), which the joint then corrects with spurious forces; at
// ~80 km/h that grew into a yaw/steering oscillation. (ODE's finite-rotation mode made it worse.)
// The wheels are axisymmetric bodies with sphere geoms, so their spin angle is physically
// invisible: after each step every wheel's orientation is set back to exactly the chassis
// orientation turned by its steering angle (0 for the rear), keeping all velocities.
void EgoVehicle::project_wheel_orientations() {
  Ode& o = *ode_;
  const dReal* rc = dBodyGetRotation(o.chassis);
  Eigen::Matrix3d chassis_rot;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) chassis_rot(r, c) = rc[r * 4 + c];
  }
  for (Ode::Wheel& w : o.wheels) {
    double steer = 0.0;
    if (w.front) {
      const dReal* rw = dBodyGetRotation(w.body);
      const Eigen::Vector3d spin_axis(rw[1], rw[5], rw[9]);  // wheel body y axis, world
      const Eigen::Vector3d local = chassis_rot.transpose() * spin_axis;
      steer = std::atan2(-local.x(), local.y());
    }
    dMatrix3 r;
    to_ode(chassis_rot * Eigen::AngleAxisd(steer, Eigen::Vector3d::UnitZ()).matrix(), r);
    dBodySetRotation(w.body, r);
  }
}

Pose2 EgoVehicle::pose() const {
  const dReal* pos = dBodyGetPosition(ode_->chassis);
  const dReal* r = dBodyGetRotation(ode_->chassis);
  return Pose2{pos[0], pos[1], std::atan2(r[4], r[0])};
}

Eigen::Vector2d EgoVehicle::velocity() const {
  const dReal* v = dBodyGetLinearVel(ode_->chassis);
  return {v[0], v[1]};
}

double EgoVehicle::forward_speed() const {
  const Pose2 q = pose();
  return velocity().dot(Eigen::Vector2d(std::cos(q.heading), std::sin(q.heading)));
}

double EgoVehicle::yaw_rate() const { return dBodyGetAngularVel(ode_->chassis)[2]; }

double EgoVehicle::ride_height() const { return dBodyGetPosition(ode_->chassis)[2]; }

double EgoVehicle::steering_angle() const {
  return -0.5 * (dJointGetHinge2Angle1(ode_->wheels[0].joint) +
                 dJointGetHinge2Angle1(ode_->wheels[1].joint));
}

OrientedBox EgoVehicle::footprint() const {
  const Pose2 q = pose();
  return OrientedBox{Eigen::Vector2d(q.x, q.y), q.heading, params_.chassis_length,
                     params_.chassis_width};
}

bool EgoVehicle::is_finite() const {
  const auto finite3 = [](const dReal* v) {
    return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
  };
  const auto body_ok = [&](dBodyID b) {
    return finite3(dBodyGetPosition(b)) && finite3(dBodyGetLinearVel(b)) &&
           finite3(dBodyGetAngularVel(b));
  };
  if (!body_ok(ode_->chassis)) return false;
  for (const Ode::Wheel& w : ode_->wheels) {
    if (!body_ok(w.body)) return false;
  }
  return true;
}

}  // namespace lidarad::cosim
