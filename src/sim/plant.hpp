// The robot as a physical body (not the planner's model): velocity tracking with lag and
// acceleration limits, turning slip and velocity noise; integrated at the physics rate.
#pragma once

#include <cstdint>

#include "config/config.hpp"
#include "config/param_table.hpp"
#include "msgs/messages.hpp"
#include "sim/plant_model.hpp"
#include "sim/random.hpp"

namespace ddpnav {

// No defaults (members are zero until read): every value comes from plant.yaml's `limits` and a
// profile (config/plants/*.yaml; `ideal` is the exact plant), declared once in the tables below.
struct PlantConfig {
  // Jackal diff_drive_controller limits (jackal_control/config/control.yaml).
  double max_linear_velocity{};        // m/s (both directions)
  double max_angular_velocity{};       // rad/s
  double max_linear_acceleration{};   // m/s^2
  double max_angular_acceleration{};  // rad/s^2
  double velocity_time_constant{};    // s, first-order lag of the wheel velocity loop (0 = none)
  int command_latency_cycles{};          // control periods between a command and its effect
  double yaw_rate_efficiency{};       // achieved / commanded yaw rate at rest (skid steering)
  double lateral_slip_coefficient{};  // s: sideways velocity = -k v w (outward in a turn)
  // Yaw authority changes with speed: the efficiency goes from yaw_rate_efficiency at rest to
  // that times yaw_rate_gain_at_speed, as 1 - exp(-|v| / yaw_rate_speed_scale). (A skid-steer's wheels
  // that already slide forward resist turning less, so with the controller's 1.5 track multiplier
  // the ODE Jackal turns faster than commanded at speed.)
  double yaw_rate_gain_at_speed{};
  double yaw_rate_speed_scale{};       // m/s
  // Friction-limited sideways slide: the body's lateral velocity obeys
  // dvy/dt = -v w - a_max tanh(vy / v_slip), so a turn needing more centripetal acceleration than
  // a_max slides outward. 0 = off (only the kinematic coefficient above).
  double max_lateral_acceleration{};   // m/s^2
  double lateral_slip_velocity{};     // m/s
  // Skid-steer dynamics (section `skid`; friction 0 = off, then the kinematic effects above act).
  // The body is a mass on four Coulomb wheel contacts (equal loads) whose surface speeds are the
  // diff_drive_controller's wheel speeds: traction-limited acceleration, yaw authority and the
  // outward slide in fast turns all follow from friction, as in the ODE Jackal.
  double skid_friction{};              // mu (0 = off)
  double skid_slip_velocity{};        // m/s, regularisation of the Coulomb law
  double skid_yaw_inertia_ratio{};  // m^2, Izz / mass (ODE Jackal: 0.558 / 19.53)
  double skid_contact_track{};     // m, left-right distance of the contacts
  double skid_contact_wheelbase{};   // m, front-rear distance of the contacts
  double skid_wheel_separation{}; // m, the controller's 1.5 x 0.37559
  bool skid_world_axes{};             // friction pyramid on world axes (ODE's), else isotropic
  double linear_velocity_noise{};     // relative std of the achieved forward speed
  double angular_velocity_noise{};    // relative std of the achieved yaw rate
  double noise_correlation_time{};     // s, Gauss-Markov correlation (rate independent)
  // Odometry (odom frame = world frame here): white Gaussian noise per reading.
  double odom_position_noise{};          // m
  double odom_yaw_noise{};               // rad
  double odom_linear_velocity_noise{};  // m/s
  double odom_angular_velocity_noise{}; // rad/s
  // Odometry drift (the pose is integrated from wheel speed and IMU yaw): a wheel-speed scale error
  // and a yaw drift rate.
  double odom_linear_scale_error{};      // relative
  double odom_yaw_drift_rate{};          // rad/s

  /// Reads the command limits (plant.yaml's `limits`) and a fast profile's sections tracking,
  /// slip, noise and odometry. Every value is required and range-checked.
  static PlantConfig from_config(const ConfigNode& limits, const ConfigNode& profile);
  /// Reads only what every profile has: the limits, tracking.command_latency_cycles and the
  /// odometry noise (the ODE profile's shared part); the rest stays ideal.
  static PlantConfig shared_from_config(const ConfigNode& limits, const ConfigNode& profile);
  /// Throws std::invalid_argument naming the key for a value outside its declared range.
  void validate() const;
  /// validate() for what shared_from_config reads (the ODE profile's part).
  void validate_shared() const;
};

/// The keys, members and ranges from_config reads: plant.yaml's `limits` section, the part every
/// profile has (shared_from_config) and the fast plant's own sections.
const ParamTable<PlantConfig>& plant_limit_params();
const ParamTable<PlantConfig>& plant_shared_params();
const ParamTable<PlantConfig>& plant_fast_params();

class Plant final : public PlantModel {
 public:
  Plant(const PlantConfig& config, std::uint64_t seed);

  void reset(const Pose2& pose) override;
  bool set_target(const VelocityCommand& command) override;
  void step(double dt) override;
  const PlantState& state() const override { return state_; }
  Odometry odometry() const override;
  /// The body rectangle against the cylinders at the pose after the last step.
  bool collided(const CylinderIndex& index, const CollisionBody& body, int* which) const override;

  /// The tracked wheel-controller velocities (before slip and noise).
  double tracked_linear() const { return v_; }
  double tracked_angular() const { return w_; }
  const PlantConfig& config() const { return config_; }
  /// Achieved / tracked yaw rate at forward speed v.
  double yaw_efficiency(double v) const;
  /// Puts the body in a moving state (calibration starts a fast-plant window from an ODE state):
  /// the tracked velocities become the state's, the slide its lateral velocity.
  void reset_moving(const PlantState& state);

 private:
  PlantConfig config_;
  RandomStream rng_;
  PlantState state_;
  VelocityCommand target_;
  double v_ = 0.0, w_ = 0.0;              // tracked velocities
  double noise_v_ = 0.0, noise_w_ = 0.0;  // Gauss-Markov states (relative)
  double slide_ = 0.0;                    // friction-limited lateral velocity (m/s)
  double vx_ = 0.0, vy_ = 0.0, omega_ = 0.0;  // skid dynamics: world-frame body velocity
  int skid_substeps_per_second_ = 0;          // explicit-integration rate the friction law needs
  void kinematic_motion(double dt, double vb, double wb, double yaw_mid);
  void skid_motion(double dt, double vc, double wc);
  Odometry odom_;
  double odom_yaw_offset_ = 0.0;          // accumulated yaw drift (rad)
  bool exact_odometry_ = false;           // nothing makes the odometry differ from the true state
};

}  // namespace ddpnav
