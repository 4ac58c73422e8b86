# The standalone DDP navigation system (planner "ddp", src/planning/ddp_system_*.cpp).
# Every value is range-checked when loaded (src/planning/ddp_system_config.cpp); the range of each
# key is given in brackets. "paper code" = yuanjielu-64/barn_challenge_lu (../shared/notes/paper-code.md);
# "ours" = chosen here and tuned on the BARN worlds (docs/DDP.md has the tuning log).
# Speeds are fractions of the run's max speed (--max-speed), so one file serves 1.0, 1.5 and 2.0 m/s
# (the paper's code edited C++ constants per speed instead).

# Decremental schedule, paper code: T = 2.0 s, K = 20, p = 1.7 (intervals 0.0123 .. 0.167 s).
# The number of footprint points checked per step, N_t = ceil(n (1 - (t/K)^p)), uses
# robot.yaml footprint.points (n = 16).
schedule:
  type: decremental  # uniform | decremental | two_level
  horizon: 2.0       # s, [0.01, 60]
  steps: 20          # [1, 1000]
  exponent: 1.7      # [0.1, 10]

sampling:
  # Per-step Gaussian jitter on the nominal (v, w), paper code (DDP.hpp linear/angular_stddev).
  linear_stddev: 0.05   # m/s, [0, 2]
  angular_stddev: 0.05  # rad/s, [0, 5]
  # Dynamic window half-widths around the measured velocity, paper code (calc_dynamic_window).
  window_linear: 1.0    # m/s, [0.01, 10]
  window_angular: 1.25  # rad/s, [0.01, 20]
  # Ours: sample 0 repeats the last command, sample 1 drives straight at the window's top speed
  # (the paper's intended 5 % warm start never fired, notes §4.1).
  warm_start: true
  # Two-segment samples (ours): this share of the random samples switches to a second turn rate
  # at a time drawn in [switch_time_min, switch_time_max]; straighten_fraction of those go
  # straight after it. One constant arc cannot express "turn, then straight through the gap".
  switch_fraction: 0.5      # [0, 1]; 0 = the paper's single-arc samples
  switch_time_min: 0.2      # s, [0, 60]
  switch_time_max: 1.2      # s, [0, 60]
  straighten_fraction: 0.5  # [0, 1]
  # Ours: this share of the switching samples also slows at the switch, to a speed uniform in
  # [0, v] ("fast now, slower at the clutter ahead"); 0 = off. With the exit rule above, on
  # gen:1001-1060 under gazebo: mean time at 2.0 m/s 8.28 -> 7.91 s (docs/DDP.md); Table I
  # (docs/RESULTS.md) is made with 0.5.
  slow_fraction: 0.5        # [0, 1]

selection:
  best_count: 10       # N, paper code; [1, 1000]
  temperature: 1.0     # lambda of exp(-(J - Jmin)/lambda) over normalised costs, paper code; [1e-6, 1e6]
  rank_factor: true    # times ((N - k)/N)^2, paper code
  # The command is the weighted mean over the N best of each sequence's time-weighted mean over
  # its first command_horizon seconds: >= horizon is the paper's sum_j u_j dt_j / T, 0 the first
  # step. Two-segment samples need a short window (their later turn rate is not for now).
  command_horizon: 0.3   # s, [0, 60]

costs:
  # Obstacle term: sum over steps of 1/c - 1/influence for body clearance c < influence (ours; the
  # paper's code used 4 - c + 1/c below 1 m and fixed penalties below 0.1 m).
  obstacle_influence: 1.0  # m, [0.01, 5]
  obstacle_floor: 0.02     # m: clearances below count as this, [0.001, 1]
  # Goal term: the closest approach to the local goal over the horizon (ours; the paper's code
  # averages the distance over the last quarter, which makes the robot brake for a near goal
  # that it only needs to pass within 1 m). Heading term: the paper's last-quarter mean of the
  # bearing error (as (1 - cos)/2), skipping poses nearer the goal than this:
  heading_min_distance: 1.0  # m, [0, 10]
  # Each step a late collision cuts off (after the mode's hard_horizon) costs truncated_step_cost
  # x a touching step in the obstacle term at max speeds up to truncated_full_cost_from, rising
  # linearly to the full cost (as much as touching) at truncated_full_cost_at (ours). At 1.0 m/s
  # the full cost made the high-speed mode slow in clutter: a fast sample that meets a cylinder
  # 1-2 m ahead was charged for it while a slow one never got there, and the base stops within
  # 0.1 m from 1 m/s. Without it at 1.0 m/s, gen:1001-1060 x 3 trials: score 0.4942 -> 0.4977
  # (gazebo), 0.4787 -> 0.4820 (field); BARN trial 0: 0.4917 -> 0.4931, 0.4826 -> 0.4874. At 1.5
  # and 2.0 m/s it lost on BARN under field or held-out at 2.0, so the full cost stays there
  # (docs/DDP.md "The time lost at 1.0 m/s"). 1, or from = at = 0: the full cost at every speed.
  truncated_step_cost: 0.0        # [0, 1]
  truncated_full_cost_from: 1.0   # m/s, [0, 10]
  truncated_full_cost_at: 1.5     # m/s, [0, 10]
  # Min-max normalisation over the valid samples, as in the paper's code, but the range of each term
  # is never taken below these (ours): in open space a 1 mm spread in the obstacle term must not
  # weigh as much as a 1 m spread in goal distance.
  normalization_floor:
    goal: 0.2         # m, [0, 1e6]
    obstacle: 2.0     # [0, 1e6]
    path: 0.1         # m
    progress: 0.2     # m
    smoothness: 0.05  # squared fraction of the mode limits
    heading: 0.05     # (1 - cos error)/2
    angular: 0.2      # rad/s

modes:
  high_speed:
    speed_fraction: 1.0            # of --max-speed, [0.05, 1]
    # The paper's code adapts |w| <= 2 / 1.5 / 1.0 to the speed; a lateral acceleration bound
    # |w| <= a/|v| does the same continuously (ours).
    max_angular_velocity: 2.0      # rad/s, [0.1, 20]
    max_lateral_acceleration: 3.0  # m/s^2, 0 = off, [0, 100]
    # paper code 800; [16, 20000]. 400, 600 and 800 give the same success (100 %) and score (within
    # 0.002) over the 240 BARN worlds at 1.0 / 1.5 / 2.0 m/s (docs/DDP.md); 400 costs 0.56 ms a
    # cycle against 0.84 ms for 600 (ddpnav_benchmarks BM_DdpSystemCycle).
    samples: 400
    margin: 0.05                   # m, paper code 0.15 (normal); [0, 0.5]
    min_length: 0.3                # m, paper code 0.3; [0, 5]
    # A collision found in a step that starts before this rejects the sample; a later one only
    # truncates it (its lost steps cost as much as touching). The paper's code rejects any
    # collision over the horizon (= 2.0); late steps check few footprint points with long
    # intervals, a coarse bound that would veto every way through a narrow gap (ours).
    hard_horizon: 1.0              # s, [0, 60]
    lookahead: 0.0                 # m, 0 = the navigator's local goal (2 v_max + 1 m); [0, 20]
    weights:                       # paper code (normal): goal 0.9, obs 0.3, ori 0.2; [0, 100]
      goal: 0.9
      obstacle: 0.3
      path: 0.3
      progress: 0.3
      smoothness: 0.05
      heading: 0.2
      angular: 0.05
  low_speed:
    speed_fraction: 0.5            # paper code: LOW = v/2
    max_angular_velocity: 2.5      # rad/s, paper code (low, adaptive 1.5 .. 2.5)
    max_lateral_acceleration: 3.0
    samples: 800                   # paper code 1080
    margin: 0.03                   # m, paper code 0.03
    min_length: 0.1                # m, paper code 0.1
    hard_horizon: 0.5              # s: >= 13 of 16 footprint points are checked before 0.5 s
    lookahead: 1.75                # m, paper code LOW look-ahead 2 v + 0.25 at v = 0.75
    weights:                       # paper code (low): goal 0.8, obs 0.2, ori 0.1
      goal: 0.8
      obstacle: 0.2
      path: 0.3
      progress: 0.3
      smoothness: 0.05
      heading: 0.1
      angular: 0.05
  recovery:
    speed_fraction: 0.4            # paper code 0.8 m/s at v = 1.5 (fraction ~0.5)
    min_linear_velocity: 0.0       # m/s, [-2, 0]; backing up is a separate, checked move
    max_angular_velocity: 2.5
    max_lateral_acceleration: 0.0
    samples: 800
    margin: 0.02                   # m, paper code 0.03
    min_length: 0.1                # m, paper code 0.1
    hard_horizon: 0.5              # s
    lookahead: 0.8                 # m, paper code 0.8 (recovery)
    weights:
      goal: 0.8
      obstacle: 0.2
      path: 0.3
      progress: 0.3
      smoothness: 0.0
      heading: 0.1
      angular: 0.0

# Timed switches on the measured speed |v| (paper code, velocityCallback).
transitions:
  high_to_low_gain: 0.5      # high -> low when |v| < 0.5 v_max + 0.1 ...  [0, 1]
  high_to_low_offset: 0.1    # m/s, [-1, 2]
  high_to_low_time: 0.5      # ... for 0.5 s, [0, 10]
  low_to_high_gain: 0.8      # low -> high when |v| >= 0.8 v_low + 0.1 (capped at 0.95 v_low) ...  [0, 1]
  low_to_high_offset: 0.1    # m/s, [-1, 2]
  low_to_high_time: 0.5      # ... for 0.5 s, [0, 10]
  # Ours: low -> high also when |v| >= 0.95 x the last low-speed command for low_to_high_time while
  # that command is >= 0.85 v_low (low speed drives the best-N mean of its window, under the fixed
  # threshold above; docs/DDP.md "Why the DDP system is slower than MPPI at 1.0 m/s"). Gain 0 = off.
  # Chosen on gen:1001-1060 (gazebo score 0.489 -> 0.493 at 1.0 m/s), confirmed on BARN (docs/DDP.md).
  low_to_high_command_gain: 0.95  # [0, 1]
  low_to_high_saturation: 0.85    # of v_low, [0, 2]
  low_to_brake_speed: 0.15   # low -> brake when |v| < 0.15 m/s ...  [0, 2]
  low_to_brake_time: 0.5     # ... for 0.5 s, [0, 10]
  brake_stopped_speed: 0.05  # brake -> recovery once |v| < this (paper code 0.1), [0.001, 1]
  brake_max_time: 1.0        # s, or after this long in any case (ours), [0.05, 10]

recovery:
  max_time: 6.0              # s: recovery always hands back to low speed after this (ours), [0.5, 60]
  success_cycles: 5          # planned cycles that end recovery, paper code 5; [1, 1000]
  path_lookahead: 1.0        # m along the path: the direction to turn toward, [0.1, 10]
  aligned_heading: 0.3       # rad: beyond this heading error recovery turns in place (paper 0.2), [0.01, 3.14]
  rotate_speed: 1.5          # rad/s, paper code |w| in [0.5, 1]; [0.05, 10]
  # s of turning one way without closing the heading error before trying the other way (ours)
  rotate_flip_time: 1.5      # [0.1, 30]
  front_blocked_distance: 0.1  # m, paper code front_obs <= 0.1; [0, 1]
  reverse_speed: 0.2         # m/s, paper code 0.1 .. 0.5; [0.01, 2]
  reverse_time: 1.0          # s, [0.05, 10]
  reverse_distance: 0.3      # m, [0.01, 5]
  # Ours (issue 11), 0 = off: when recovery's turn keeps flipping (clear only a few degrees each
  # way) and the full reverse_distance back-up is blocked, it backs up as far as checked clear (in
  # 5 cm steps) if that is at least this far; else the robot only wiggled (barn:242 under ideal with
  # turn_in_place on: a timeout). 0.05 ties or gains on gen:1001-1060 x 3 and BARN trial 0 under
  # gazebo, field and ideal (docs/DDP.md, thirteenth session; within the noise).
  short_reverse_distance: 0.05  # m, [0, 5]
  # The laser sees 270 degrees; points that fall behind it are remembered so that rotating and
  # backing up are checked against them (ours).
  memory_radius: 1.5         # m, [0.5, 5]
  memory_fov_half_angle: 2.2 # rad (laser half FOV 2.356), [0, 3.14159]
  # Ours (issue 11): a recovery that begins within repeat_radius of where repeat_visits of the last
  # four began has driven back into a place it failed to pass; the planner reports the way blocked
  # there (PlanDiagnostics::blocked_ahead, 0.2 m ahead of its front) and the navigator, if the
  # global path still leads there, closes it with a keep-out zone at once instead of after its
  # stuck_time. radius 0 = off. 0.3 lost on gen:1001-1060 under field (it fired where the robot
  # crept along a wall, gen:1046); 0.1 fires only where recovery begins again at the same pose
  # (barn:275) and ties or gains on both world sets under gazebo, field and ideal (docs/DDP.md,
  # thirteenth session; the gains are within the noise).
  repeat_radius: 0.1         # m, [0, 5]
  repeat_visits: 2           # [1, 3]
  # Ours (issue 11), off by default (it lowered the score on gen:1001-1060 under field, docs/DDP.md):
  # back-ups and turns in place checked with 64 outline points instead of robot.yaml's 16. Beside a
  # row of cylinders 6 cm away the 16-point bound reads 0-4 cm and cut each back-up after 1-2 cm
  # (barn:209 under field); 64 points read within 2 mm.
  dense_move_check: false

# Ours (issue 11): a turn in place outside recovery. The high- and low-speed modes cannot turn in
# place (a sample must travel min_length), so a robot whose path swings behind it (A* switching
# ways round a block, barn:242) drove on, braked and waited for recovery (back-up, then turn).
# In high or low speed, when the path point recovery.path_lookahead ahead lies more than
# heading_error off the heading and the measured |v| <= max_speed, the robot turns toward it in
# place at recovery.rotate_speed (each cycle checked as recovery's turns: 0.6 rad clear) until within
# recovery.aligned_heading; a turn that lasts max_time ends and waits until the robot is aligned again.
turn_in_place:
  heading_error: 0.0         # rad, 0 = off, [0, 3.14]
  max_speed: 0.3             # m/s, [0, 2]
  max_time: 3.0              # s, [0.1, 30]

# Speed limit from the body clearance: full speed above full_speed_clearance, ramping down to
# min_speed_fraction of the mode's max speed at min_speed_clearance (ours; the paper's code slows
# through its low-speed mode only), but never below min_speed (or the mode's speed if lower).
slowdown:
  min_speed_clearance: 0.05  # m, [0, 5]
  full_speed_clearance: 0.3  # m, [0, 10]
  min_speed_fraction: 0.6    # [0, 1]
  # Ours (issue 11): from 1 m/s the base stops within 0.1 m at its tyres' mu g (0.5 x 9.81 m/s^2,
  # jackal.urdf.xacro), so slowing below it near obstacles buys little stopping room but made the
  # robot slow at 1.0 m/s (score 0.467 against MPPI's 0.496). 60 held-out worlds (gen:2001-2060,
  # 1 trial, gazebo): score 0.467 / 0.482 / 0.491 -> 0.489 / 0.494 / 0.494 at 1.0 / 1.5 / 2.0 m/s,
  # success 100 % in both (docs/DDP.md has field and ideal). 0 = the fraction rule alone.
  min_speed: 1.0             # m/s, [0, 10]

# The command planned now acts only after the actuation delay; until then the last command drives
# the robot. Rollouts start from the state predicted over the delay (ours; the paper's code plans
# from the measured state). Defaults match the plant (plant.yaml: 1 control period of latency,
# 0.05 s velocity lag); on a robot, measure them.
latency:
  delay: 0.05                   # s, 0 = off, [0, 1]
  velocity_time_constant: 0.05  # s, 0 = none, [0, 2]

collision:
  # Footprint points are skipped when the whole-body circle already proves this clearance (m);
  # the obstacle term then sees the circle's (lower) clearance. 0.15 halves the cycle cost against
  # 0.5 with the same success on every 8th world (docs/DDP.md); 0.08 loses 3 %.
  exact_check_distance: 0.15  # [0, 10]
  # A robot already inside its margin may still move if it keeps its clearance minus this (m).
  escape_tolerance: 0.02     # [0, 0.5]

# Wall-clock budget per cycle (ms); 0 = off: the fixed sample counts above are used, so a
# simulation is reproducible. On a robot, set e.g. 20: the sample count is cut to what fits.
compute_budget_ms: 0.0       # [0, 1000]
