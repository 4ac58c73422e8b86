# The ODE rigid-body Jackal (src/sim/ode_plant.hpp): Gazebo classic's physics engine, rebuilt on
# upstream ODE 0.16 with the values Gazebo uses in the BARN worlds. Sources: the note
# ../shared/notes/jackal-physics.md (sections in brackets). Body masses, inertias and geometry are
# constants in src/sim/ode_plant.cpp (section 1). Every key is required and range-checked.
model: ode

tracking:
  # Command latency in control periods (the episode delays commands by this many 50 ms cycles).
  # Assumption, as for every profile fitted to this one: one period for move_base's cycle and the
  # ROS transport; Gazebo itself adds none.
  command_latency_cycles: 1      # [0, 10]

odometry:
  # White noise added to the EKF's output. The hector IMU's rate noise is 0.005 rad/s (section 1,
  # jackal.gazebo); wheel-speed noise is not modelled by Gazebo (0). Position and yaw noise 0: the
  # EKF pose drifts by itself here (integrated wheel speed under slip).
  position_noise: 0.0            # m, [0, 1]
  yaw_noise: 0.0                 # rad, [0, 0.5]
  linear_velocity_noise: 0.0     # m/s, [0, 1]
  angular_velocity_noise: 0.005  # rad/s, [0, 2]

ode:
  # Solver: the BARN worlds' 1 ms quick-step with SDF 1.6 defaults (section 3).
  step: 0.001                    # s, [0.0001, 0.01]; also the controller period (section 2.3)
  iterations: 50                 # [1, 1000]
  sor: 1.3                       # [0.1, 2]
  erp: 0.2                       # [0, 1], joints
  # Gazebo caps every robot contact's push-out at max_vel 0.01 m/s with min_depth 0 (section 3).
  max_correcting_velocity: 0.01  # m/s, [0, 100]
  damping: 0.0001                # [0, 1], ODEPhysics' hard-coded world damping
  # Wheel-ground contact (section 3): mu = min(0.5, ground 100); kp 1e7 in series with 1e12, kd 1 + 1.
  wheel_friction: 0.5            # [0, 10]
  contact_kp: 9.9999e6           # N/m, [1e3, 1e13]
  contact_kd: 2.0                # N s/m, [0, 1e6]
  # Friction pyramid axes. NOT FOUND in the sources (section 6: whether the wheel or the ground is
  # collision1, so whether fdir1 applies). Chosen: world (dPlaneSpace of the vertical normal gives
  # world x/y axes), which reproduces the heading-dependent in-place turning reported in
  # jackal_simulator#18. `heading` aligns the pyramid with the robot instead (sensitivity: docs/PLANT.md).
  friction_axes: world           # world | heading
  # diff_drive_controller (section 2.1, 2.2): ws = 1.5 x 0.37559 = 0.5634 m, r = 0.098 m.
  wheel_separation: 0.37559      # m, [0.1, 2]
  wheel_separation_multiplier: 1.5  # [0.5, 3]
  wheel_radius: 0.098            # m, [0.02, 0.5]
  velocity_rolling_window: 10    # [1, 1000] updates (10 ms at 1 kHz)
