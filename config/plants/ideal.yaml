# The exact plant: no lag, latency, slip or noise (the command limits in plant.yaml still apply).
# For tests and for separating planner errors from plant effects. Keys as in gazebo.yaml.
model: fast
tracking:
  velocity_time_constant: 0.0    # s, [0, 2]
  command_latency_cycles: 0      # [0, 10]
slip:
  yaw_rate_efficiency: 1.0       # [0.5, 1.5]
  yaw_rate_gain_at_speed: 1.0    # [0.3, 3]; efficiency at speed / at rest
  yaw_rate_speed_scale: 1.0      # m/s, [0.01, 10]; speed over which it changes
  lateral_slip_coefficient: 0.0  # s, [0, 0.2]
  max_lateral_acceleration: 0.0  # m/s^2, [0, 100]; 0 = no friction-limited slide
  lateral_slip_velocity: 0.05    # m/s, [0.001, 2]
skid:
  friction: 0.0                  # [0, 5]; 0 = off (the kinematic slip above acts)
  slip_velocity: 0.02            # m/s, [0.005, 1]
  yaw_inertia_ratio: 0.0286      # m^2, [0.005, 0.5]
  contact_track: 0.37559         # m, [0.1, 1]
  contact_wheelbase: 0.262       # m, [0, 1]
  wheel_separation: 0.563385     # m, [0.1, 2]
  friction_axes: world           # world | isotropic
noise:
  linear_velocity: 0.0           # relative std, [0, 0.5]
  angular_velocity: 0.0          # relative std, [0, 0.5]
  correlation_time: 0.2          # s, [0.001, 10]
odometry:
  position_noise: 0.0            # m, [0, 1]
  yaw_noise: 0.0                 # rad, [0, 0.5]
  linear_velocity_noise: 0.0     # m/s, [0, 1]
  angular_velocity_noise: 0.0    # rad/s, [0, 2]
  linear_scale_error: 0.0        # relative, [-0.2, 0.2]
  yaw_drift_rate: 0.0            # rad/s, [-0.1, 0.1]
laser:
  range_noise_stddev: 0.0        # m, [0, 1]
