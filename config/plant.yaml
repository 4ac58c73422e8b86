# The simulated robot as a physical body (src/sim/plant.hpp), the simulation rates and the BARN
# harness's rules. This is the "world" side: planners never read it (their model is robot.yaml).
# Every value is range-checked when loaded (src/sim/plant.cpp, src/sim/simulation_config.cpp).

rates:
  # Physics (plant integration + collision checks). Gazebo runs ODE at 1000 Hz in the BARN worlds;
  # 200 Hz moves the robot at most 1 cm per step at 2 m/s, below a quarter of the cylinder radius.
  physics: 200     # Hz, [100, 10000]
  # The planners' control rate: the paper's code and move_base run at 20 Hz.
  control: 20      # Hz, [1, 200]; at most physics

harness:
  # the-barn-challenge run.py (HEAD bf5a226): 100 s timeout counted from the start of motion,
  # success within 1 m of the goal, the clock starts after 0.1 m of motion, and the loop samples
  # goal and time every 0.1 s (0 here = every physics step). Collisions end the run at once.
  timeout: 100           # s, [1, 3600]
  goal_tolerance: 1.0    # m, [0.01, 10]
  motion_threshold: 0.1  # m, [0, 5]
  poll_period: 0.1       # s, [0, 10]

collision_body:
  # Jackal collision envelope, chassis and wheels (jackal.urdf.xacro: wheels at x = +-0.131
  # r = 0.098, track 0.37559 + 0.04 wheel width): 0.458 x 0.416 m centred on base_link.
  length: 0.458    # m, [0.05, 5]
  width: 0.416     # m, [0.05, 5]

# true: no lag, latency, slip or noise (the sections below are still read and checked, and the
# limits still apply). For tests and for separating planner errors from plant effects.
ideal: false

limits:
  # jackal_control/config/control.yaml (diff_drive_controller, melodic-devel).
  max_linear_velocity: 2.0        # m/s, [0.01, 20]
  max_angular_velocity: 4.0       # rad/s, [0.01, 50]
  max_linear_acceleration: 20.0   # m/s^2, [0.01, 1000]
  max_angular_acceleration: 25.0  # rad/s^2, [0.01, 1000]

tracking:
  # Wheel velocity loop lag. Assumption: no measured value exists for the Jackal; Gazebo's velocity
  # joints track almost at once, a real motor driver takes tens of ms. 0.05 s sits in between.
  velocity_time_constant: 0.05   # s, [0, 2]; 0 = no lag
  # Command latency in control periods: one period (50 ms) for the ROS transport, the controller
  # manager and the motor driver (assumption, as the task brief asks).
  command_latency_cycles: 1      # [0, 10]

slip:
  # Skid-steer yaw loss. Assumption: control.yaml's wheel_separation_multiplier 1.5 is the
  # controller's own compensation; we leave 5 % uncompensated.
  yaw_rate_efficiency: 0.95      # [0.5, 1.5]
  # Sideways slide in turns, v_lateral = -k v w (outward). Assumption: 2 cm/s at 2 m/s, 1 rad/s.
  lateral_slip_coefficient: 0.01 # s, [0, 0.2]

noise:
  # Achieved velocities differ from the tracked ones by a relative Gauss-Markov error (a stopped
  # robot does not drift). Assumption: 2 % (1 sigma), correlated over 0.2 s.
  linear_velocity: 0.02    # relative std, [0, 0.5]
  angular_velocity: 0.02   # relative std, [0, 0.5]
  correlation_time: 0.2    # s, [0.001, 10]

odometry:
  # Odometry frame = world frame. The harness's EKF fuses absolute IMU yaw and its drift over a
  # 10 m run is small, so the pose is exact by default. Measured velocities (encoders + IMU)
  # carry white noise; assumption: 1 cm/s and 0.01 rad/s.
  position_noise: 0.0            # m, [0, 1]
  yaw_noise: 0.0                 # rad, [0, 0.5]
  linear_velocity_noise: 0.01    # m/s, [0, 1]
  angular_velocity_noise: 0.01   # rad/s, [0, 2]
