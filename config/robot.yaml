# The robot as the planners model it (Clearpath Jackal, BARN Challenge setup). The simulator's
# plant has its own parameters (plant.yaml); this file is only what the planner side believes.
# Every value is range-checked when loaded (src/model/robot_spec.cpp).

footprint:
  # Planner footprint of the paper's code (Robot_config::getSize, data/ParamsRobot.txt):
  # 0.508 m long x 0.430 m wide, centred on base_link. The harness's collision envelope is
  # smaller (0.458 x 0.416), so this already carries 2.5 / 0.7 cm of padding per side.
  length: 0.508      # m, [0.05, 5]
  width: 0.430       # m, [0.05, 5]
  # Boundary points for decremental collision checks: 4 corners + 12 edge points (our choice;
  # the paper states the rule but its code checks the whole rectangle). Coverage gap 0.064 m.
  points: 16         # [4, 256]

limits:
  # Jackal controller limits as used by the paper's code (data/ParamsRobot.txt): v in [0, 2.0],
  # |w| <= 3 rad/s, accelerations 20 m/s^2 and 25 rad/s^2. The speed setting of a run
  # (1.0 / 1.5 / 2.0 m/s) caps max_linear_velocity further.
  max_linear_velocity: 2.0         # m/s, [0.01, 10]
  # Reverse is needed for recovery (the paper's code backs up at -0.1 .. -0.5 m/s).
  min_linear_velocity: -0.5        # m/s, [-10, 0]
  max_angular_velocity: 3.0        # rad/s, [0.01, 20]
  max_linear_acceleration: 20.0    # m/s^2, [0.01, 100]
  max_angular_acceleration: 25.0   # rad/s^2, [0.01, 200]

laser_mount:
  # Hokuyo UST-10 0.055 m ahead of base_link (barn/README.md: front_mount +0.12, laser offset
  # -0.065). The paper's code ignores this offset; we do not.
  x: 0.055     # m, [-2, 2]
  y: 0.0       # m, [-2, 2]
  yaw: 0.0     # rad, [-pi, pi]
