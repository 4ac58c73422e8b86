# The field profile: gazebo (the fast plant fitted to the ODE Jackal, config/plants/gazebo.yaml)
# plus what real hardware adds and Gazebo leaves out. Values that differ from gazebo.yaml say their
# source or that they are assumptions; keep the rest equal to gazebo.yaml when it is refitted.
model: fast
tracking:
  velocity_time_constant: 0.0123142   # s, [0, 2]; fitted
  # Assumption: one 50 ms period for move_base's cycle and the ROS transport, as in the ode profile.
  # Assumption: one more period (50 ms) than gazebo for the real motor driver and its serial link.
  command_latency_cycles: 2   # [0, 10]
slip:
  yaw_rate_efficiency: 1   # [0.5, 1.5]; not used while skid.friction > 0
  yaw_rate_gain_at_speed: 1   # [0.3, 3]; not used while skid.friction > 0
  yaw_rate_speed_scale: 1   # m/s, [0.01, 10]; not used while skid.friction > 0
  lateral_slip_coefficient: 0   # s, [0, 0.2]; not used while skid.friction > 0
  max_lateral_acceleration: 0   # m/s^2, [0, 100]; not used while skid.friction > 0
  lateral_slip_velocity: 0.05   # m/s, [0.001, 2]; not used while skid.friction > 0
skid:
  friction: 0.479227   # [0, 5]; fitted
  slip_velocity: 0.00512647   # m/s, [0.005, 1]; fitted
  yaw_inertia_ratio: 0.0279876   # m^2, [0.005, 0.5]; fitted
  contact_track: 0.387864   # m, [0.1, 1]; fitted
  contact_wheelbase: 0.263371   # m, [0, 1]; fitted
  # diff_drive_controller: 1.5 x 0.37559 (jackal_control control.yaml, URDF).
  wheel_separation: 0.563385   # m, [0.1, 2]
  # The ODE profile's friction pyramid axes (world, a choice; see ode.yaml).
  friction_axes: world   # world | isotropic
noise:
  # Floor, tyres and battery: assumption, 2 % (1 sigma) correlated over 0.2 s (the former default).
  linear_velocity: 0.02   # relative std, [0, 0.5]
  angular_velocity: 0.02   # relative std, [0, 0.5]
  correlation_time: 0.2   # s, [0.001, 10]
odometry:
  # As the ode profile: the hector IMU's 0.005 rad/s rate noise (jackal.gazebo); the pose drifts
  # by itself (wheel speed integrated along the IMU yaw misses the slide).
  position_noise: 0   # m, [0, 1]
  yaw_noise: 0   # rad, [0, 0.5]
  linear_velocity_noise: 0   # m/s, [0, 1]
  angular_velocity_noise: 0.005   # rad/s, [0, 2]
  # Odometry drift. Assumptions: the wheel radius off by 2 % (tyre wear and load), and an IMU
  # heading drift of 0.002 rad/s (about 7 degrees over a 60 s run).
  linear_scale_error: 0.02   # relative, [-0.2, 0.2]
  yaw_drift_rate: 0.002   # rad/s, [-0.1, 0.1]
laser:
  # Hokuyo UST-10LX datasheet: accuracy +-40 mm. Assumption: that bound is 2 sigma, so 0.02 m.
  range_noise_stddev: 0.02   # m, [0, 1]
