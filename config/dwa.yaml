# DWA (Fox, Burgard, Thrun 1997) for planners "dwa" and "dwa-ddp". The two differ ONLY in the
# schedule section they read (schedule.baseline / schedule.ddp); everything else is shared, so a
# comparison measures the fidelity schedule and nothing else. Every value is range-checked when the
# planner is built (src/planning/*.cpp); unknown keys are an error.

limits:
  # The speed setting of a run (1.0 / 1.5 / 2.0 m/s) is PlannerOptions::max_speed, not a key here.
  # Forward only, as the paper's DWA (v in [max(v0 - 1, 0), ...]).
  min_linear_velocity: 0.0     # m/s, [-10, 0]; never below robot.yaml's min_linear_velocity
  # The paper's code caps |w| at 2 rad/s in normal mode (Robot_config::update_angular_velocity).
  max_angular_velocity: 2.0    # rad/s, [0.01, 20]; never above robot.yaml's

sampling:
  # The paper's DWAPlanner grid: 20 v values x 18 w values (+ a w = 0 column when the window
  # straddles it), over v0 +- 1.0 m/s and w0 +- 1.25 rad/s (20 m/s^2 and 25 rad/s^2 times 0.05 s).
  linear_samples: 20           # [1, 1000]
  angular_samples: 18          # [1, 1000]
  window_linear: 1.0           # m/s, [0, 20]
  window_angular: 1.25         # rad/s, [0, 50]
  # Fox et al.'s admissible velocities (our numbers): an arc that meets an obstacle is still
  # admissible when its clear run lasts min_free_time + v / braking_deceleration, and is scored as
  # braking at its last clear state. Without it a long constant-command horizon (DWA-DDP's 1.8 s)
  # rejects every arc into a cluttered gap. 0 = every rollout clear over the whole horizon (DWB).
  braking_deceleration: 5.0    # m/s^2, [0, 100]
  min_free_time: 0.5           # s, [0, 60]

collision:
  # Required body clearance over every step's sweep (our choice: the planner footprint already
  # carries 2.5 cm of padding over the Jackal's envelope, see robot.yaml).
  margin: 0.02                 # m, [0, 1]
  # Beyond this clearance proven by the whole-body circle (or the four corners) the other
  # footprint points are not queried, and the obstacle critic sees that lower bound. 0.15 (as
  # ddp.yaml) instead of 0.5 cut dwa's episodes 10 to 30 % and, with 600 samples, the mppi
  # family's 35 to 55 %, with success within one to three of 60 worlds per speed (every 4th BARN
  # world, 1 trial; issue 5's notes).
  exact_check_distance: 0.15   # m, [0, 10]
  # Inside the margin already, rollouts that keep the current clearance minus this stay valid.
  escape_tolerance: 0.02       # m, [0, 0.5]
  # Steps the schedule leaves with the whole-body circle only (the last ones of a decremental
  # schedule) are refined with this many footprint points where the circle cannot prove
  # exact_check_distance: the 0.67 m circle alone would reject every rollout ending in a 0.5 m gap.
  # 0 = the circle alone. The paper's code: circle for far obstacles, the rectangle for near ones.
  circle_refinement_points: 4  # 0 or [4, 256]
  # Where the bound over a step's sweep fails although both checked states are clear, bisect the
  # motion up to this many times: passing an obstacle at D per step otherwise costs D / 2 of
  # clearance (7.5 cm at 1.5 m/s and 0.1 s), which closes gaps the body fits through.
  sweep_subdivisions: 3        # [0, 8]

schedule:
  # The paper's DWA: 20 uniform steps of 0.05 s (a 1.0 s horizon), every footprint point checked.
  # For an equal-horizon comparison use e.g. --set dwa.schedule.baseline.dt=0.09.
  baseline:
    type: uniform
    steps: 20                  # [1, 1000]
    dt: 0.05                   # s, [0.001, 10]
  # The paper's DWA-DDP: T = 1.8 s, K = 20, p = 1.3 (DDPDWAPlanner.cpp), checking a shrinking
  # prefix of the robot's footprint points (robot.yaml footprint.points) along the horizon.
  ddp:
    type: decremental
    # Horizon: ours, 1.0 s (the baseline's), not the paper's 1.8 s. Under a plant that brakes and
    # turns worse than the model (the gazebo and field profiles) the paper's horizon rejects nearly
    # every sample in clutter at speed and the planner asks for a stop the base cannot make
    # (docs/DDP.md, issue 11); at 1.0 s the variant keeps K = 20, p = 1.3 and the decremental
    # footprint points, at the baseline's compute. Chosen on held-out generated worlds
    # (gen:1001-1060), confirmed on BARN under gazebo, field and ideal (docs/DDP.md tables).
    horizon: 1.0               # s, [0.01, 60]; paper 1.8
    steps: 20                  # [1, 1000]
    exponent: 1.3              # [0.1, 10]

path:
  # The local path the path critic measures against: resampled every 0.1 m, at most this many points.
  spacing: 0.1                 # m, [0.01, 1]
  max_points: 256              # [8, 100000]

critics:
  # Costs in natural units (m, or 0..1 fractions), weight * raw^power, summed. Our weights: the
  # paper's DWA gains (goal 0.7, obs 0.7, path 0.7, aw 0.2 that it forgot to add) adapted to
  # unnormalised terms, where the goal term is metres to the local goal.
  goal:                        # m from the rollout's end to the local goal
    weight: 0.5                # [0, 1e6]
    power: 1                   # [0.5, 4]
  # Our addition: m of local path left beyond the rollout end's projection on it. The straight-
  # line goal term alone stops a 1 s DWA in front of a blob that the path goes around.
  progress:
    weight: 1.0
    power: 1
  obstacle:                    # ((d - min clearance) / d)+, d = influence_distance
    weight: 1.0
    power: 2
    influence_distance: 0.5    # m, [0.01, 5]
  path:                        # mean m from the rollout to the local path
    weight: 0.7
    power: 1
    evaluation_points: 4       # [1, 100]
  # Our addition: |heading error to the path point `lookahead` beyond the rollout end| / pi. Turns
  # the robot toward a path that leaves behind it (Nav2's PathAngleCritic); without it a
  # forward-only DWA facing away from the path has no reason to rotate and stays put.
  path_angle:
    weight: 0.5
    power: 1
    lookahead: 0.5             # m, [0, 10]
  heading:                     # |heading error to the local goal| / pi at the rollout's end
    weight: 0.2
    power: 1
    min_distance: 0.3          # m, [0, 5]: nearer than this the bearing is ignored
  angular_velocity:            # time-mean (w / w_max)^2
    weight: 0.2
    power: 1
  smoothness:                  # ((dv / v_max)^2 + (dw / w_max)^2) from the previous command
    weight: 0.1
    power: 1
    sequence_scale: 0.0        # [0, 100]: DWA sequences are constant
  speed:                       # (1 - mean v / v_max)+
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
  # Rollouts copied into PlanDiagnostics::rollouts when the caller asks for them.
  max_rollouts: 64             # [0, 100000]
