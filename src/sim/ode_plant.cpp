#include "sim/ode_plant.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>

#include "sim/cylinder_index.hpp"
#include "sim/world.hpp"

namespace ddpnav {
namespace {

// The Jackal after sdformat's fixed-joint lumping (jackal-physics.md section 1, [S] and [D] rows):
// one base body (chassis + IMU + laser) and four wheels. Coordinates are relative to base_link.
constexpr double kBaseMass = 17.624;                         // kg
constexpr std::array<double, 3> kBaseCom{0.01468, 0.00188, 0.07788};  // m
constexpr double kIxx = 0.34805, kIyy = 0.42861, kIzz = 0.45238;       // kg m^2 about the COM
constexpr double kIxy = -0.00071, kIxz = 0.00866, kIyz = -0.00054;
constexpr double kWheelMass = 0.477;                          // kg
constexpr double kWheelIxx = 0.0013, kWheelIyy = 0.0024, kWheelIzz = 0.0013;  // iyy = spin
constexpr double kWheelX = 0.131, kWheelY = 0.187795, kWheelZ = 0.0345;     // joint origins
constexpr double kWheelWidth = 0.040;                         // m (the radius is in the config)
constexpr double kBaseLinkHeight = 0.098 - kWheelZ;          // base_link z with the wheels on z = 0
constexpr std::array<double, 3> kChassisBox{0.420, 0.310, 0.184};  // m, centred 0.092 above base_link
constexpr double kChassisBoxZ = 0.092;
constexpr double kGravity = 9.8;  // m/s^2, the BARN worlds
// Obstacle cylinders: BARN's unit_cylinder collision is length 1 centred at z = 0.
constexpr double kCylinderLength = 1.0;
constexpr double kSettleTime = 0.05;  // s at rest after a reset, so the contacts carry the weight

// Wheel order: front left, rear left, front right, rear right (left = +y).
constexpr std::array<double, 4> kWheelSideY{+1.0, +1.0, -1.0, -1.0};
constexpr std::array<double, 4> kWheelSideX{+1.0, -1.0, +1.0, -1.0};

// ODE's quick-step reorders constraints with its one process-wide generator (dRandInt). Each plant
// keeps its own generator state and swaps it in under this lock, so an episode's result never
// depends on what other threads' plants do.
std::mutex ode_random_mutex;

void init_ode_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { dInitODE2(0); });
  // Per thread (sweeps run episodes on worker threads); repeated calls are harmless.
  dAllocateODEDataForThread(dAllocateMaskAll);
}

void near_callback(void* data, dGeomID a, dGeomID b) {
  if (dGeomIsSpace(a) || dGeomIsSpace(b)) {
    dSpaceCollide2(a, b, data, &near_callback);
    return;
  }
  dContactGeom contact;
  if (dCollide(a, b, 1, &contact, sizeof(dContactGeom)) > 0) {
    int* hit = static_cast<int*>(data);
    // Obstacle geoms carry their cylinder index + 1; the robot's carry 0.
    const auto ia = reinterpret_cast<std::intptr_t>(dGeomGetData(a));
    const auto ib = reinterpret_cast<std::intptr_t>(dGeomGetData(b));
    if (*hit < 0) *hit = static_cast<int>(std::max(ia, ib)) - 1;
  }
}

}  // namespace

const ParamTable<OdeJackalConfig>& ode_jackal_params() {
  using C = OdeJackalConfig;
  static const ParamTable<C> table = {
      {"step", &C::step, 0.0001, 0.01},
      {"iterations", &C::iterations, 1, 1000},
      {"sor", &C::sor, 0.1, 2.0},
      {"erp", &C::erp, 0.0, 1.0},
      {"max_correcting_velocity", &C::max_correcting_velocity, 0.0, 100.0},
      {"damping", &C::damping, 0.0, 1.0},
      {"wheel_friction", &C::wheel_friction, 0.0, 10.0},
      {"contact_kp", &C::contact_kp, 1e3, 1e13},
      {"contact_kd", &C::contact_kd, 0.0, 1e6},
      {"friction_axes", &C::heading_aligned_friction, 0, 0, {"world", "heading"}, "heading"},
      {"wheel_separation", &C::wheel_separation, 0.1, 2.0},
      {"wheel_separation_multiplier", &C::wheel_separation_multiplier, 0.5, 3.0},
      {"wheel_radius", &C::wheel_radius, 0.02, 0.5},
      {"velocity_rolling_window", &C::velocity_rolling_window, 1, 1000},
  };
  return table;
}

OdeJackalConfig OdeJackalConfig::from_config(const ConfigNode& y) { return read_params(y, ode_jackal_params()); }

void OdeJackalConfig::validate() const { check_params(ode_jackal_params(), *this, "OdeJackalConfig"); }

RectangleFootprint ode_jackal_envelope(const OdeJackalConfig& config) {
  // The chassis box is centred on base_link; the wheels' plan-view rectangles reach
  // kWheelX + radius forward and back and kWheelY + kWheelWidth / 2 to the sides.
  const double half_length = std::max(0.5 * kChassisBox[0], kWheelX + config.wheel_radius);
  const double half_width = std::max(0.5 * kChassisBox[1], kWheelY + 0.5 * kWheelWidth);
  return {2.0 * half_length, 2.0 * half_width};
}

struct OdeJackalPlant::Impl {
  OdeJackalConfig config;
  DriveLimits limits;
  CylinderIndex index;
  // The envelope test first skips the exact test when nothing is near: 2 cm margin all round the
  // geoms' plan-view envelope, for the tilt of a body that rocks on its contacts.
  RectangleFootprint near_box;
  dWorldID world = nullptr;
  dSpaceID obstacles = nullptr;
  dSpaceID robot_space = nullptr;
  dJointGroupID contacts = nullptr;
  dBodyID base = nullptr;
  std::array<dBodyID, 4> wheels{};
  std::array<dJointID, 4> hinges{};
  VelocityCommand target;    // what the controller was told
  VelocityCommand limited;   // after the speed limiter (last update)
  std::vector<double> v_window;  // diff_drive_controller's rolling mean of the forward speed
  std::size_t window_head = 0;
  double sim_time = 0.0;
  unsigned long random_seed = 0;  // this plant's state of ODE's constraint-order generator

  Impl(const OdeJackalConfig& c, const DriveLimits& l, const std::vector<Circle>& cylinders)
      : config(c), limits(l), index(cylinders) {
    const RectangleFootprint envelope = ode_jackal_envelope(c);
    near_box = {envelope.length + 0.04, envelope.width + 0.04};
    init_ode_once();
    world = dWorldCreate();
    dWorldSetGravity(world, 0, 0, -kGravity);
    dWorldSetERP(world, config.erp);
    dWorldSetCFM(world, 0.0);
    dWorldSetQuickStepNumIterations(world, config.iterations);
    dWorldSetQuickStepW(world, config.sor);
    // Gazebo caps every robot contact's push-out at the bodies' max_vel and leaves no surface layer.
    dWorldSetContactMaxCorrectingVel(world, config.max_correcting_velocity);
    dWorldSetContactSurfaceLayer(world, 0.0);
    dWorldSetDamping(world, config.damping, config.damping);
    obstacles = dHashSpaceCreate(nullptr);
    dHashSpaceSetLevels(obstacles, -3, 3);
    for (std::size_t i = 0; i < cylinders.size(); ++i) {
      const Circle& cyl = cylinders[i];
      dGeomID g = dCreateCylinder(obstacles, cyl.radius, kCylinderLength);
      dGeomSetPosition(g, cyl.center.x, cyl.center.y, 0.0);
      dGeomSetData(g, reinterpret_cast<void*>(static_cast<std::intptr_t>(i + 1)));
    }
    contacts = dJointGroupCreate(0);
  }

  ~Impl() {
    destroy_robot();
    if (contacts) dJointGroupDestroy(contacts);
    if (obstacles) dSpaceDestroy(obstacles);
    if (world) dWorldDestroy(world);
  }

  void destroy_robot() {
    if (robot_space) dSpaceDestroy(robot_space);  // destroys its geoms too (cleanup mode on)
    robot_space = nullptr;
    for (auto& j : hinges)
      if (j) dJointDestroy(j), j = nullptr;
    for (auto& w : wheels)
      if (w) dBodyDestroy(w), w = nullptr;
    if (base) dBodyDestroy(base);
    base = nullptr;
  }

  /// World position of a point given relative to base_link at `pose` (the robot level on z = 0).
  static std::array<double, 3> world_point(const Pose2& pose, double x, double y, double z) {
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    return {pose.x + c * x - s * y, pose.y + s * x + c * y, kBaseLinkHeight + z};
  }

  void create_robot(const Pose2& pose) {
    destroy_robot();
    dMatrix3 rotation;
    dRFromAxisAndAngle(rotation, 0, 0, 1, pose.yaw);
    robot_space = dSimpleSpaceCreate(nullptr);

    base = dBodyCreate(world);
    dMass m;
    dMassSetParameters(&m, kBaseMass, 0, 0, 0, kIxx, kIyy, kIzz, kIxy, kIxz, kIyz);
    dBodySetMass(base, &m);
    const auto com = world_point(pose, kBaseCom[0], kBaseCom[1], kBaseCom[2]);
    dBodySetPosition(base, com[0], com[1], com[2]);
    dBodySetRotation(base, rotation);
    dGeomID box = dCreateBox(robot_space, kChassisBox[0], kChassisBox[1], kChassisBox[2]);
    dGeomSetBody(box, base);
    dGeomSetOffsetPosition(box, -kBaseCom[0], -kBaseCom[1], kChassisBoxZ - kBaseCom[2]);

    dMatrix3 axis_to_y;  // ODE cylinders lie along their local z; a wheel spins about body y
    dRFromAxisAndAngle(axis_to_y, 1, 0, 0, M_PI / 2);
    const double axis_x = -std::sin(pose.yaw), axis_y = std::cos(pose.yaw);
    for (std::size_t k = 0; k < 4; ++k) {
      dBodyID w = dBodyCreate(world);
      dMassSetParameters(&m, kWheelMass, 0, 0, 0, kWheelIxx, kWheelIyy, kWheelIzz, 0, 0, 0);
      dBodySetMass(w, &m);
      const auto p = world_point(pose, kWheelSideX[k] * kWheelX, kWheelSideY[k] * kWheelY, kWheelZ);
      dBodySetPosition(w, p[0], p[1], p[2]);
      dBodySetRotation(w, rotation);
      dGeomID g = dCreateCylinder(robot_space, config.wheel_radius, kWheelWidth);
      dGeomSetBody(g, w);
      dGeomSetOffsetRotation(g, axis_to_y);
      dJointID j = dJointCreateHinge(world, nullptr);
      dJointAttach(j, w, base);
      dJointSetHingeAnchor(j, p[0], p[1], p[2]);
      dJointSetHingeAxis(j, axis_x, axis_y, 0.0);
      // gazebo_ros_control sets fmax to the URDF effort limit, which is absent: DBL_MAX.
      dJointSetHingeParam(j, dParamFMax, dInfinity);
      dJointSetHingeParam(j, dParamVel, 0.0);
      wheels[k] = w;
      hinges[k] = j;
    }
  }

  /// diff_drive_controller update: the speed limiter toward the target, then wheel speeds.
  void controller_update() {
    const double h = config.step;
    const auto limit = [h](double target, double previous, double acc, double vmax) {
      const double v = previous + std::clamp(target - previous, -acc * h, acc * h);
      return std::clamp(v, -vmax, vmax);
    };
    limited.linear = limit(target.linear, limited.linear, limits.max_linear_acceleration, limits.max_linear_velocity);
    limited.angular = limit(target.angular, limited.angular, limits.max_angular_acceleration, limits.max_angular_velocity);
    const double ws = config.wheel_separation_multiplier * config.wheel_separation;
    const double left = (limited.linear - limited.angular * 0.5 * ws) / config.wheel_radius;
    const double right = (limited.linear + limited.angular * 0.5 * ws) / config.wheel_radius;
    for (std::size_t k = 0; k < 4; ++k) dJointSetHingeParam(hinges[k], dParamVel, kWheelSideY[k] > 0 ? left : right);
  }

  /// Wheel-ground contacts as Gazebo's cylinder-plane collider makes them: the deepest rim point of
  /// each of the wheel's two faces, normal = the ground's.
  void add_ground_contacts() {
    const double h = config.step;
    const double erp = h * config.contact_kp / (h * config.contact_kp + config.contact_kd);
    const double cfm = 1.0 / (h * config.contact_kp + config.contact_kd);
    const dReal* rb = dBodyGetRotation(base);
    double fx = rb[0], fy = rb[4];
    const double fn = std::hypot(fx, fy);
    fx /= fn, fy /= fn;
    for (dBodyID w : wheels) {
      const dReal* c = dBodyGetPosition(w);
      const dReal* r = dBodyGetRotation(w);
      const double ax = r[1], ay = r[5], az = r[9];  // spin axis (body y) in the world
      double dx = az * ax, dy = az * ay, dz = -1.0 + az * az;  // "down" within the wheel plane
      const double dn = std::sqrt(dx * dx + dy * dy + dz * dz);
      dx /= dn, dy /= dn, dz /= dn;
      for (double side : {-0.5, 0.5}) {
        const double px = c[0] + config.wheel_radius * dx + side * kWheelWidth * ax;
        const double py = c[1] + config.wheel_radius * dy + side * kWheelWidth * ay;
        const double pz = c[2] + config.wheel_radius * dz + side * kWheelWidth * az;
        if (pz >= 0.0) continue;
        dContact contact{};
        contact.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
        if (config.heading_aligned_friction) {
          contact.surface.mode |= dContactFDir1;
          contact.fdir1[0] = fx, contact.fdir1[1] = fy, contact.fdir1[2] = 0.0;
        }
        contact.surface.mu = config.wheel_friction;
        contact.surface.soft_erp = erp;
        contact.surface.soft_cfm = cfm;
        contact.geom.pos[0] = px, contact.geom.pos[1] = py, contact.geom.pos[2] = pz;
        contact.geom.normal[0] = 0, contact.geom.normal[1] = 0, contact.geom.normal[2] = 1;
        contact.geom.depth = -pz;
        dJointAttach(dJointCreateContact(world, contacts, &contact), w, nullptr);
      }
    }
  }

  double side_rate(double sign) const {
    double sum = 0.0;
    for (std::size_t k = 0; k < 4; ++k)
      if (kWheelSideY[k] == sign) sum += dJointGetHingeAngleRate(hinges[k]);
    return 0.5 * sum;
  }

  /// One 1 ms physics update: controller, contacts, quick-step.
  void physics_update() {
    controller_update();
    add_ground_contacts();
    {
      const std::lock_guard<std::mutex> lock(ode_random_mutex);
      dRandSetSeed(random_seed);
      dWorldQuickStep(world, config.step);
      random_seed = dRandGetSeed();
    }
    dJointGroupEmpty(contacts);
    sim_time += config.step;
  }

  Pose2 true_pose() const {
    const dReal* p = dBodyGetPosition(base);
    const dReal* r = dBodyGetRotation(base);
    // base_link = COM - R * com_offset
    const double x = p[0] - (r[0] * kBaseCom[0] + r[1] * kBaseCom[1] + r[2] * kBaseCom[2]);
    const double y = p[1] - (r[4] * kBaseCom[0] + r[5] * kBaseCom[1] + r[6] * kBaseCom[2]);
    return {x, y, std::atan2(r[4], r[0])};
  }

  /// Obstacle contact of any robot geom now (the near_box test first).
  int obstacle_contact(const Pose2& pose) const {
    if (!index.intersects_rectangle(pose, near_box)) return -1;
    int hit = -1;
    dSpaceCollide2(reinterpret_cast<dGeomID>(robot_space), reinterpret_cast<dGeomID>(obstacles), &hit, &near_callback);
    return hit;
  }
};

OdeJackalPlant::OdeJackalPlant(const OdeJackalConfig& config, const DriveLimits& limits,
                               const std::vector<Circle>& cylinders) {
  config.validate();
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    const Circle& c = cylinders[i];
    if (!(c.radius > 0.0) || !std::isfinite(c.radius) || !std::isfinite(c.center.x) || !std::isfinite(c.center.y))
      throw WorldError("cylinder " + std::to_string(i) + ": the ODE plant needs a positive, finite radius and centre");
  }
  impl_ = std::make_unique<Impl>(config, limits, cylinders);
  reset(Pose2{});
}

OdeJackalPlant::~OdeJackalPlant() = default;

void OdeJackalPlant::reset(const Pose2& pose) {
  Impl& m = *impl_;
  m.create_robot(pose);
  m.random_seed = 0;
  m.target = m.limited = {};
  m.v_window.assign(static_cast<std::size_t>(m.config.velocity_rolling_window), 0.0);
  m.window_head = 0;
  const int settle = static_cast<int>(std::lround(kSettleTime / m.config.step));
  for (int i = 0; i < settle; ++i) m.physics_update();
  m.sim_time = 0.0;
  hit_ = -1;
  state_ = PlantState{};
  state_.pose = m.true_pose();
  odom_ = Odometry{};
  odom_.pose = state_.pose;
}

bool OdeJackalPlant::set_target(const VelocityCommand& command) {
  Impl& m = *impl_;
  if (!std::isfinite(command.linear) || !std::isfinite(command.angular)) {
    m.target = {};
    return false;
  }
  m.target.linear = std::clamp(command.linear, -m.limits.max_linear_velocity, m.limits.max_linear_velocity);
  m.target.angular = std::clamp(command.angular, -m.limits.max_angular_velocity, m.limits.max_angular_velocity);
  return true;
}

void OdeJackalPlant::step(double dt) {
  Impl& m = *impl_;
  const int substeps = std::max(1, static_cast<int>(std::lround(dt / m.config.step)));
  hit_ = -1;
  const double r = m.config.wheel_radius;
  for (int i = 0; i < substeps; ++i) {
    m.physics_update();
    // The EKF's view: forward speed from the wheel encoders (the diff_drive_controller's odometry),
    // yaw rate and absolute yaw from the IMU, so the position drifts when the wheels slip.
    const double v_wheels = 0.5 * r * (m.side_rate(+1.0) + m.side_rate(-1.0));
    const Pose2 pose = m.true_pose();
    m.v_window[m.window_head] = v_wheels;
    m.window_head = (m.window_head + 1) % m.v_window.size();
    odom_.pose.x += v_wheels * std::cos(pose.yaw) * m.config.step;
    odom_.pose.y += v_wheels * std::sin(pose.yaw) * m.config.step;
    odom_.pose.yaw = pose.yaw;
    if (hit_ < 0) hit_ = m.obstacle_contact(pose);
  }
  double v_mean = 0.0;
  for (double v : m.v_window) v_mean += v;
  odom_.linear_velocity = v_mean / static_cast<double>(m.v_window.size());
  odom_.angular_velocity = dBodyGetAngularVel(m.base)[2];

  state_.pose = m.true_pose();
  const dReal* lv = dBodyGetLinearVel(m.base);
  const dReal* av = dBodyGetAngularVel(m.base);
  // base_link velocity = COM velocity + w x (base_link - COM); only the planar part matters here.
  const double c = std::cos(state_.pose.yaw), s = std::sin(state_.pose.yaw);
  const double ox = -(c * kBaseCom[0] - s * kBaseCom[1]), oy = -(s * kBaseCom[0] + c * kBaseCom[1]);
  const double vx = lv[0] - av[2] * oy, vy = lv[1] + av[2] * ox;
  state_.linear_velocity = c * vx + s * vy;
  state_.lateral_velocity = -s * vx + c * vy;
  state_.angular_velocity = av[2];
}

bool OdeJackalPlant::collided(const CylinderIndex&, const CollisionBody&, int* which) const {
  if (hit_ < 0) return false;
  if (which) *which = hit_;
  return true;
}

VelocityCommand OdeJackalPlant::controller_output() const { return impl_->limited; }
double OdeJackalPlant::left_wheel_rate() const { return impl_->side_rate(+1.0); }
double OdeJackalPlant::right_wheel_rate() const { return impl_->side_rate(-1.0); }

}  // namespace ddpnav
