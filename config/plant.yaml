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
  # The Jackal's collision geoms in plan view, which is what Gazebo, the harness's contact
  # sensor and our ODE plant test (jackal.urdf.xacro; ../shared/notes/jackal-physics.md section 1):
  # the chassis box centred on base_link and four wheels, each seen from above a 2r x width
  # rectangle. Their envelope is 0.458 x 0.416 m; judging with that rectangle instead also hit
  # cylinders in the gaps between the wheels and 2 cm in front of the box (docs/PLANT.md).
  chassis_length: 0.420  # m, [0.05, 5]
  chassis_width: 0.310   # m, [0.05, 5]
  wheel_x: 0.131         # m, [0.01, 5]: wheel centres at (+-wheel_x, +-wheel_y)
  wheel_y: 0.187795      # m, [0.01, 5]: half the wheel separation, 0.37559 / 2
  wheel_radius: 0.098    # m, [0.01, 1]
  wheel_width: 0.040     # m, [0.01, 1]

# The plant profile: which model moves the body and with what parameters (config/plants/NAME.yaml,
# or a path to a profile file; the CLI's --plant NAME sets it). ideal: exact; gazebo: the fast plant
# fitted to the ODE Jackal by `ddpnav calibrate` (docs/PLANT.md); field: gazebo plus real-hardware
# effects; ode: the ODE rigid-body Jackal (the physics engine Gazebo runs).
profile: gazebo

limits:
  # jackal_control/config/control.yaml (diff_drive_controller, melodic-devel).
  max_linear_velocity: 2.0        # m/s, [0.01, 20]
  max_angular_velocity: 4.0       # rad/s, [0.01, 50]
  max_linear_acceleration: 20.0   # m/s^2, [0.01, 1000]
  max_angular_acceleration: 25.0  # rad/s^2, [0.01, 1000]
