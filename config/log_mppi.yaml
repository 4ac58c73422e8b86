# Log-MPPI (Mohamed, Yin, Liu 2022) for planners "log-mppi" and "log-mppi-ddp": MPPI whose
# perturbations are normal x log-normal (NLN, heavier tails), checking collisions on the rolling
# costmap built from the scan with a binary obstacle cost, as log-MPPI_ros does. The two planners
# differ ONLY in the schedule section they read. Every value is range-checked when the planner is
# built (src/planning/*.cpp); unknown keys are an error.

limits:
  min_linear_velocity: 0.0     # m/s, [-10, 0]
  max_angular_velocity: 2.0    # rad/s, [0.01, 20]

sampling:
  samples: 600                 # [2, 100000]; as mppi.yaml
  # log-MPPI_ros uses std [0.045, 0.047] and lambda 0.169 where its MPPI uses [0.152, 0.166] and
  # 0.572. We keep those ratios against our mppi.yaml (0.25 / 0.6, lambda 0.1): the NLN factor
  # exp(mu + sigma z) with mu = exp(v/2), sigma = sqrt(exp(v)(exp(v) - 1)), v = mean std, then gives
  # an effective std of 0.25 / 0.57, i.e. MPPI's, with heavier tails.
  linear_std: 0.075            # m/s, [0, 10]
  angular_std: 0.17            # rad/s, [0, 20]
  noise: normal_log_normal     # gaussian | normal_log_normal
  # Correlation time of the perturbations along a sample (Ornstein-Uhlenbeck; 0 = white noise),
  # as mppi.yaml.
  noise_correlation_time: 0.5  # s, [0, 100]
  temperature: 0.03            # [1e-6, 1e6]: 0.1 x 0.169 / 0.572
  averaging: all               # all | best_n
  best_n: 10                   # [1, 100000]
  rank_weighting: false
  include_stop_sample: true

collision:
  # Only escape_tolerance/margin matter to the distance-field checker, which Log-MPPI does not
  # use; they are kept for the shared reader. The costmap decides collisions: the centre cell at
  # or above INSCRIBED (253), and a footprint point (DDP variant, early steps) on a cell at or
  # above point_cost_threshold (254 = LETHAL, an obstacle cell, as Nav2's footprint check).
  margin: 0.0                  # m, [0, 1]
  exact_check_distance: 0.5    # m, [0, 10]
  escape_tolerance: 0.02       # m, [0, 0.5]
  circle_refinement_points: 4  # 0 or [4, 256]; see dwa.yaml
  sweep_subdivisions: 0        # [0, 8]; distance field only
  point_cost_threshold: 254    # [1, 254]
  # A robot already standing in a colliding cell may drive out: a sample's hits are forgiven until
  # its first clear state if that comes within this time (our choice; otherwise every sample of
  # such a cycle is in collision and the planner can only stop, for ever). Log-MPPI-DDP's footprint
  # points hit whenever the body is within a cell of an obstacle, and 0.5 s of forgiven hits let
  # its averaged command drive into it: over the 240 BARN worlds (1 trial) 0.1 s cut its collisions
  # from 10.4 / 12.5 % to 0.8 / 4.6 % at 1.5 / 2.0 m/s (success 87.1 -> 92.1 / 85.4 -> 85.8 %);
  # Log-MPPI (centre only) is unchanged.
  escape_time: 0.1             # s, [0, 10]
  # Stuck in colliding cells: the plant's lag put the body 2-7 cm from an obstacle, where a
  # footprint point already lies on its cell, and no sample clears within escape_time, so every
  # sample is rejected and the planner stops for ever (Log-MPPI-DDP's `field` timeouts, docs/DDP.md).
  # Each such cycle doubles the window, up to this, and then a forgiven state may come no more than
  # stuck_escape_tolerance closer to the scan points than the start, measured exactly (the costmap
  # has no depth, the points do). Back to escape_time once the start is clear. 0 = off; otherwise
  # >= escape_time. Our choice: a window as long as the 1 s horizon. BARN trial 0 under field,
  # 1.5 / 2.0 m/s: success 228 -> 231 / 199 -> 204 of 240, collisions 2 -> 2 / 20 -> 21; held-out
  # gen:1001-1060, 2 trials: field 107 -> 114 / 91 -> 95 of 120, gazebo 115 -> 117 / 101 -> 101
  # (docs/DDP.md "Log-MPPI-DDP's stuck escape").
  stuck_escape_time: 1.0       # s, [0, 10]
  # Our choice: 0, the measured one. 5 mm let the robot creep in a little each cycle (barn:99,
  # barn:236 and barn:242 at 1.5 m/s under field became collisions after 34-48 s); a floor instead
  # (states keep 2 cm, or the least clearance since stuck) turned most stops into collisions (BARN
  # field 2.0 m/s: 38 of 240). With 0 a robot pinned along a wall stays pinned (a rectangle cannot
  # turn away without a rear corner coming closer), as it was without the escape.
  stuck_escape_tolerance: 0.0  # m, [0, 0.1]
  # Late collisions guide instead of veto (issue 11; ddp.yaml's hard_horizon does the same): a
  # sample whose first collision comes after hard_horizon + v / braking_deceleration (v its speed
  # at its last clear state) stays valid, scored as braking to a stop there. Our choice: the
  # baseline's whole horizon, 1.0 s, so only a longer (DDP) horizon's far steps are affected;
  # 0 = every collision rejects the sample. Deceleration: the Jackal's wheel-ground mu 0.5
  # (jackal.urdf.xacro) x 9.81, what its tyres can brake at (the controller allows 20).
  hard_horizon: 0.0            # s, [0, 60]
  braking_deceleration: 4.9    # m/s^2, [0.1, 100]

schedule:
  # Log-MPPI: 20 uniform steps of 0.05 s (1.0 s), the centre point only (footprint_points 0).
  baseline:
    type: uniform
    steps: 20                  # [1, 1000]
    dt: 0.05                   # s, [0.001, 10]
    footprint_points: 0        # [0, 256]: 0 = centre only
  # Log-MPPI-DDP: the MPPI-DDP intervals (T = 2.0, K = 20, p = 1.7) and a few footprint points
  # early: N_t = ceil(8 (1 - (t/K)^p)) of the ordered points (corners first) while N_t >= 4,
  # then the centre only.
  ddp:
    type: decremental
    # Horizon: ours, 1.0 s (the baseline's), not the paper's 2.0 s. Under a plant that brakes and
    # turns worse than the model (the gazebo and field profiles) the paper's horizon rejects nearly
    # every sample in clutter at speed and the planner asks for a stop the base cannot make
    # (docs/DDP.md, issue 11); at 1.0 s the variant keeps K = 20, p = 1.7 and the decremental
    # footprint points, at the baseline's compute. Chosen on held-out generated worlds
    # (gen:1001-1060), confirmed on BARN under gazebo, field and ideal (docs/DDP.md tables).
    horizon: 1.0               # s, [0.01, 60]; paper 2.0
    steps: 20                  # [1, 1000]
    exponent: 1.7              # [0.1, 10]
    footprint_points: 16       # [0, 256]

path:
  spacing: 0.1                 # m, [0.01, 1]
  max_points: 256              # [8, 100000]

critics:
  # As mppi.yaml, without the distance-field obstacle term: Log-MPPI's obstacle cost is binary.
  # The optional costmap term (time-mean inflation cost / 253) is off, as in log-MPPI_ros.
  goal:
    weight: 0.5
    power: 1
  progress:                    # m of local path left beyond the rollout's end (see dwa.yaml)
    weight: 1.0
    power: 1
  path:
    weight: 0.7
    power: 1
    evaluation_points: 4
  path_angle:                  # see dwa.yaml
    weight: 0.5
    power: 1
    lookahead: 0.5             # m, [0, 10]
  heading:
    weight: 0.2
    power: 1
    min_distance: 0.3
  angular_velocity:
    weight: 0.2
    power: 1
  smoothness:
    weight: 0.1
    power: 1
    sequence_scale: 0.1
  speed:
    weight: 0.1
    power: 1
  costmap:
    weight: 0.0
    power: 1

# The command planned now acts only after the actuation delay; until then the last command drives
# the robot. Rollouts start from the state predicted over the delay (ours, as ddp.yaml; Nav2's MPPI
# predicts one period ahead too; the paper's code plans from the measured state). Defaults match
# the simulated plant (plant.yaml: one control period of latency, 0.05 s velocity lag); on a robot,
# measure them.
latency:
  delay: 0.05                   # s, 0 = off, [0, 1]
  velocity_time_constant: 0.05  # s, 0 = none, [0, 2]

# The decremental model schedule (issue 11; src/model/actuator_dynamics.hpp, docs/DDP.md "Model
# schedule"): rollout steps that start before rich_horizon use the rich model of the base (the
# velocity lag of `latency`, a yaw-rate lag, the yaw rate reached per commanded rad/s and its growth
# with speed, the path's curvature capped by friction), later steps the unicycle. Its values come
# from here or, with identification: online, from recursive least squares on the command and
# odometry history (the delay in whole control periods, both lags, the yaw-rate gain), which falls
# back to these values until min_samples cycles with changing commands are in and whenever an
# estimate leaves its bounds. Both planners of this file read the same section, so a baseline and
# its DDP variant always compare like for like.
dynamics:
  model: kinematic               # kinematic | rich; our choice: kinematic, the paper's model
  rich_horizon: 0.5              # s, [0, 60]; our choice
  identification: off            # off | online; our choice
  # An ideal base reaches the commanded yaw rate: 1 and 0 (a skid-steer one turns faster at speed;
  # identification measures it).
  yaw_rate_gain: 1.0             # [0.3, 3]
  yaw_rate_gain_per_speed: 0.0   # 1/(m/s), [-1, 2]
  yaw_time_constant: 0.05        # s, [0, 2]; as latency.velocity_time_constant (an assumption)
  # The Jackal's wheel-ground mu 0.5 (jackal.urdf.xacro, shared/notes/jackal-physics.md) x 9.81.
  max_lateral_acceleration: 4.9  # m/s^2, 0 = no cap, [0, 100]
  min_samples: 40                # cycles, [10, 1000]; our choice: 2 s at 20 Hz

diagnostics:
  max_rollouts: 64             # [0, 100000]
