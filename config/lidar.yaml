# The simulated 2D laser (src/sim/lidar.hpp): the Hokuyo UST-10 as the BARN Challenge Jackal carries
# it (jackal_description urdf/accessories/hokuyo_ust10.urdf.xacro, run.py's JACKAL_LASER_MODEL=ust10).
# Every value is range-checked when loaded (src/sim/lidar.cpp).

rate: 50                 # Hz, [1, 1000]; the urdf's update_rate; at most plant.yaml's rates.physics
beams: 720               # [2, 100000]; the urdf's samples
angle_min: -2.35619      # rad, [-pi, pi]; 270 degrees in all
angle_max: 2.35619       # rad, [-pi, pi]
range_min: 0.1           # m, [0, 10]; nearer returns read -inf (REP 117, as Gazebo's ray sensor)
range_max: 30.0          # m, [0.1, 1000]; no return reads +inf
# Gaussian range noise, 1 sigma. 0.001 m is the Gazebo model the harness (and the paper's
# numbers) used; the real UST-10 is specified at +-40 mm, so 0.01 .. 0.02 is a harsher test.
range_noise_stddev: 0.001  # m, [0, 1]

mount:
  # base_link -> laser: front_mount (0.12, 0, 0.184) + JACKAL_LASER_OFFSET (-0.065, 0, 0.01).
  x: 0.055     # m, [-2, 2]
  y: 0.0       # m, [-2, 2]
  yaw: 0.0     # rad, [-pi, pi]
