# MPPI (Williams et al. 2016) for planners "mppi" and "mppi-ddp": a warm-started control sequence,
# Gaussian perturbations per step, rollouts, weights exp(-(S - S_min) / temperature), weighted
# average. The two planners differ ONLY in the schedule section they read. Every value is
# range-checked when the planner is built (src/planning/*.cpp); unknown keys are an error.

limits:
  min_linear_velocity: 0.0     # m/s, [-10, 0]: forward only, as the paper's MPPI
  max_angular_velocity: 2.0    # rad/s, [0.01, 20]: the paper's normal-mode cap

sampling:
  # The paper's "MPPI" draws 600 samples of 20 steps (Nav2 recommends 1000-2000). On every 4th
  # BARN world (60 worlds x 3 speeds, 1 trial), 600 samples with exact_check_distance 0.15 came
  # within one to three worlds of 1000 with 0.5 at every speed, at 35 to 55 % less compute per
  # episode (issue 5's notes; BM_Plan in benchmarks/planning_benchmarks.cpp gives the cycle cost).
  samples: 600                 # [2, 100000]
  # Per-step std of the perturbation. Nav2's defaults are vx 0.2, wz 0.4; the paper's code jitters
  # (0.1, 0.05) around uniformly drawn nominal pairs. White noise averages out over the horizon,
  # so w needs more spread than the paper's to explore turns around obstacles.
  linear_std: 0.25             # m/s, [0, 10]
  angular_std: 0.6             # rad/s, [0, 20]
  noise: gaussian              # gaussian | normal_log_normal
  # Correlation time of the perturbations along a sample (Ornstein-Uhlenbeck; 0 = white noise).
  # Our choice: with white noise the first control barely correlates with a sample's cost (it is
  # one step of twenty), so the mean creeps (0.66 m/s after 2 s from rest in free space, tests);
  # 0.5 s lets whole-horizon speed and turn offsets be selected (0.95 m/s after 0.5 s).
  noise_correlation_time: 0.5  # s, [0, 100]
  # lambda, in cost units (our costs are O(1): metres to the goal, 0..1 fractions). Nav2: 0.3.
  temperature: 0.1             # [1e-6, 1e6]
  # all: Williams' average over every collision-free sample. best_n: the paper's code, only the N
  # lowest-cost collision-free samples (with rank_weighting, times ((N - k) / N)^2).
  averaging: all               # all | best_n
  best_n: 10                   # [1, 100000]
  rank_weighting: false
  # One sample is the all-stop sequence, so braking is always evaluated.
  include_stop_sample: true

collision:
  margin: 0.02                 # m, [0, 1]; see dwa.yaml
  exact_check_distance: 0.15   # m, [0, 10]; see dwa.yaml
  escape_tolerance: 0.02       # m, [0, 0.5]
  circle_refinement_points: 4  # 0 or [4, 256]; see dwa.yaml
  sweep_subdivisions: 3        # [0, 8]; see dwa.yaml
  # Late collisions guide instead of veto (issue 11; ddp.yaml's hard_horizon does the same): a
  # sample whose first collision comes after hard_horizon + v / braking_deceleration (v its speed
  # at its last clear state) stays valid, scored as braking to a stop there. Our choice: the
  # baseline's whole horizon, 1.0 s, so only a longer (DDP) horizon's far steps are affected;
  # 0 = every collision rejects the sample. Deceleration: the Jackal's wheel-ground mu 0.5
  # (jackal.urdf.xacro) x 9.81, what its tyres can brake at (the controller allows 20).
  hard_horizon: 0.0            # s, [0, 60]
  braking_deceleration: 4.9    # m/s^2, [0.1, 100]

schedule:
  # The paper's MPPI: 20 uniform steps of 0.05 s (1.0 s), every footprint point checked.
  baseline:
    type: uniform
    steps: 20                  # [1, 1000]
    dt: 0.05                   # s, [0.001, 10]
  # The paper's MPPI-DDP: T = 2.0 s, K = 20, p = 1.7 (DDPMPPIPlanner.cpp), with the decremental
  # footprint-point rule.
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
    # n of the footprint-point rule N_t = min(16, ceil(n (1 - (t/K)^p))) (robot.yaml has 16 points).
    # Ours: 32, so all 16 points are checked over the first 14 steps (0.55 s) and the count falls to
    # the corners over the last six (with n = 16 edge points drop from 0.065 s on).
    # With n = 16 MPPI-DDP crept into gaps until no sample was valid (gen:1055 at 1.0 and 1.5 m/s;
    # docs/DDP.md), most likely as its later steps, checked with few points, found open gaps the
    # body does not fit; the uniform-step baseline checks all points. Held-out gen:1001-1060,
    # gazebo, success at 1.0/1.5/2.0 m/s: n = 16 96.7/95.0/91.7, n = 32 100/100/93.3 (MPPI
    # 100/98.3/86.7); BARN checks in docs/DDP.md.
    footprint_points: 32       # [0, 256]

path:
  spacing: 0.1                 # m, [0.01, 1]
  max_points: 256              # [8, 100000]

critics:
  # Weights after the paper's MPPI gains (goal 0.8, obs 0.5, path 0.7, speed 0.1, aw 0.8 that it
  # forgot to add), for our unnormalised terms (see dwa.yaml for each term's meaning).
  goal:
    weight: 0.5
    power: 1
  progress:                    # m of local path left beyond the rollout's end (see dwa.yaml)
    weight: 1.0
    power: 1
  obstacle:
    weight: 1.0
    power: 2
    influence_distance: 0.5    # m, [0.01, 5]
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
    # Penalises step-to-step changes inside a sequence too: MPPI samples are white noise.
    sequence_scale: 0.1        # [0, 100]
  speed:
    weight: 0.1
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
