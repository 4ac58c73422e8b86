# The navigator (src/navigation/navigator.hpp) and the perception products it builds each cycle.
# Every value is range-checked when loaded; the range is given after each key.

navigator:
  # Local goal = the global-path point at arc length local_goal_speed_gain * v_max + local_goal_base
  # ahead of the robot: 2 v_max + 1 m is the paper's code (Jackal.cpp, NORMAL mode: 4.0 m at 1.5 m/s).
  local_goal_base: 1.0          # m, [0, 20]
  local_goal_speed_gain: 2.0    # s, [0, 20]
  # The global path is recomputed at least every replan_every_cycles cycles (0.5 s), and at once
  # when a cell within the A* inflation (plus a cell) of the path turns into an obstacle, when the
  # robot is more than replan_deviation from the path, or, while the path does not reach the goal,
  # whenever the map changes. Replanning every cycle as navfn at 20 Hz (the paper's move_base
  # setup) costs ~0.4 ms a cycle on the 24 x 24 m map for paths that rarely change; these triggers
  # replan on what could change the path (ours). 1 = every cycle.
  replan_every_cycles: 10       # cycles, [1, 1000]
  # About one footprint length: planners cut corners of the 0.1 m-cell path by less than this.
  replan_deviation: 0.5         # m, [0.05, 100]
  # Scan returns farther than this are left out of the local products (distance field, costmap).
  # The paper's code keeps returns within 2 v + 1 m (4 m at 1.5 m/s); 6 m covers the 2 s rollout
  # at 2 m/s plus the footprint. (The field itself keeps only returns within max_distance of its
  # window, so a smaller window drops more of them.)
  obstacle_range: 6.0           # m, [0.5, 100]
  # The control period told to the planner: the paper's dt = 1/20 s (RunMP.cpp).
  control_period: 0.05          # s, [0.001, 1]
  # A partial global path (goal unreachable on the map) shorter than this gives no direction;
  # then the local goal is the global goal itself. Our choice: about one robot length.
  min_partial_path: 0.3         # m, [0, 10]
  # Stuck handling (ours, for every planner): a robot that stays within stuck_distance of one spot
  # for stuck_time seconds of odometry time has failed to pass where the global path leads (a gap
  # A* finds open but the footprint and margins do not fit, or a planner oscillating at its mouth).
  # The narrowest point of the path within keep_out_search ahead (least obstacle distance on the
  # A* map) becomes a keep-out disk of keep_out_radius for A*, which then routes another way; at
  # most max_keep_outs are kept (oldest dropped), and all are dropped when they leave the goal
  # unreachable. move_base's recoveries (clear costmaps, rotate) never reroute, so the paper's
  # robots stay stuck until the timeout. stuck_time 0 = off.
  stuck_time: 6.0               # s, [0, 1000]
  stuck_distance: 0.5           # m, [0.01, 10]
  keep_out_radius: 0.3          # m, [0.05, 5]: closes a gap up to 2 (0.3 + inflation_radius) wide
  keep_out_search: 1.5          # m, [0, 10]
  max_keep_outs: 8              # [1, 1000]
  # The distance field and costmap cover reach_time * v_max + local_reach_margin around the robot
  # (at most their half_extent below): the farthest a rollout can reach. reach_time is the
  # planner's own rollout reach (its horizon plus its actuation delay: dwa, mppi and log-mppi
  # 1.05 s, dwa-ddp 1.85 s, mppi-ddp and log-mppi-ddp 2.05 s) plus local_reach_slack, or
  # local_reach_time for a planner that reports none (the DDP system, whose modes differ:
  # 2.0 s horizon + 0.05 s delay + slack). 0.5 m = the footprint's half diagonal (0.33 m,
  # robot.yaml), the window's snapping to its cells (up to 0.05 m) and slack. At 1.5 m/s a 1 s
  # planner's window is 2.15 m (86 cells a side), a 2 s one's 3.65 m (146); the full window is 240.
  # tests/navigation/navigator_test.cpp checks every planner's rollouts stay inside.
  local_reach_time: 2.1         # s, [0.1, 60]
  local_reach_slack: 0.05       # s, [0, 10]
  local_reach_margin: 0.5       # m, [0, 10]
  # The rolling costmap is Log-MPPI's collision input and costs as much as the distance field:
  # auto builds it only for planners that read it (Planner::uses_costmap(): log-mppi, log-mppi-ddp),
  # always / never force it.
  costmap: auto                 # auto | always | never

global_planner:
  # Cells whose centre is nearer than this to an occupied cell are blocked for A*: the planner
  # footprint's inscribed radius (0.215 m) plus 5 mm, so that every gap the robot fits through
  # broadside stays open on the map (the local planner checks the real footprint). The paper's
  # navfn setup blocks 0.265 m (footprint 0.42 x 0.33 padded by 0.1).
  inflation_radius: 0.22        # m, [0, 5]
  # Beyond it, each metre costs 1 + cost_weight exp(-cost_decay (d - inflation_radius)) up to
  # cost_range further out, so paths keep to the middle of gaps (navfn/costmap_2d inflation in
  # spirit; weight 3 = GlobalPlanner's cost_factor in the paper's global_planner_params.yaml).
  cost_range: 1.0               # m, [0, 20]
  cost_weight: 3.0              # [0, 1000]
  cost_decay: 3.0               # 1/m, [0, 100]
  # 0 = no bound (the whole map, 57,600 cells); the plan always terminates anyway.
  max_expansions: 0             # [0, 1e8]

distance_field:
  # The shared obstacle-distance input of every planner (SPEC 3), rebuilt each cycle around the
  # robot. 5 cm cells: a clearance overestimates by at most a cell diagonal (7 cm), by < 2 mm for
  # 99 % of queries near obstacles with clearance_refined (tests/perception/distance_field_test.cpp).
  resolution: 0.05              # m, [0.005, 1]
  half_extent: 6.0              # m, [0.5, 50]: at most; the navigator sizes it to the rollout reach
  max_distance: 3.0             # m, [0.05, 50]: no cost term looks farther (the paper's obs cost ends at 1 m)
  point_capacity: 4096          # [16, 1048576]: reserved points (a Jackal scan has 720)
  # Two layers: these 0.05 m cells within near_half_extent of the robot (the first second of a
  # horizon at 2 m/s), far_resolution cells over the rest of the window. Far out a rollout is
  # planned again many times before it is driven; 0.15 m cells there cost a ninth of the near
  # cells' propagation (docs/PERFORMANCE.md, "The distance field in two layers", and "The far
  # layer at 0.15 m": overestimate p99 7 cm there, against 3.5 cm at 0.1 m). 0: one layer.
  near_half_extent: 2.0         # m, [0, 50]
  far_resolution: 0.15          # m, [0.005, 1]
  # A stopped robot's next scan differs from the last by range noise only (1 mm): the last build
  # stands while the window's cells stay put and every point lies within this of the point at its
  # index in that build's input (docs/PERFORMANCE.md, "Keeping the field of a stopped robot").
  # 0: rebuild every cycle. Only after reuse_after such cycles in a row (each still rebuilt from
  # its own scan): in a stop the fresh range noise can let a planner that found no valid command
  # see one again (DWA on barn:290 at 1.0 m/s after 41 cycles), and keeping the field from the
  # first still cycle lengthened DWA's stops until the back-up (stall_time 8 s); 10 s is past it.
  reuse_tolerance: 0.01         # m, [0, 1]
  reuse_after: 200              # control cycles, [0, 1e6]: 10 s at 20 Hz

costmap:
  # Log-MPPI's collision input (Mohamed et al.: 240 x 240 cells at 0.05 m, footprint radius 0.22 m,
  # log-MPPI_ros mppi_params_sim.yaml). Inflation as costmap_2d's defaults (inflation_radius 0.55,
  # cost_scaling_factor 10). Cells beyond the rollout reach are never read, so the navigator sizes
  # the window to that reach (navigator.local_reach_time) within this half extent.
  resolution: 0.05              # m, [0.005, 1]
  half_extent: 6.0              # m, [0.5, 50]
  inscribed_radius: 0.22        # m, [0, 5]
  inflation_radius: 0.55        # m, [0, 10], >= inscribed_radius
  cost_scaling: 10.0            # 1/m, [0, 1000]
  point_capacity: 4096          # [16, 1048576]

occupancy_grid:
  # The global planner's map, accumulated in the odometry frame and laid around the midpoint of
  # start and goal on the first cycle: 24 x 24 m holds BARN's 10 m start-goal run with 7 m to
  # spare on every side. 0.1 m cells as the paper's global costmap (8 x 20 m at 0.1 m).
  resolution: 0.1               # m, [0.01, 2]
  width: 24.0                   # m, [1, 500]
  height: 24.0                  # m, [1, 500]
  # Rays are traced this far (move_base's raytrace_range is 5 m in the paper's setup; BARN's
  # obstacle field is 4.5 m wide, so 8 m sees across it).
  max_ray_range: 8.0            # m, [0.1, 100]
  # OctoMap's sensor model: hit probability 0.7, miss 0.4 (log-odds 0.85, -0.4), clamped to
  # [0.12, 0.97] (log-odds -2.0, 3.5) so that a cell can change its mind within ~9 scans.
  hit_log_odds: 0.85            # [0.01, 10]
  miss_log_odds: -0.4           # [-10, 0]
  min_log_odds: -2.0            # [-50, 0]
  max_log_odds: 3.5             # [0, 50]
  # Occupied when more likely occupied than free; unknown cells (0) are free for A*.
  occupied_threshold: 0.0       # [min_log_odds, max_log_odds)

recovery:
  # The navigator's back-up recovery, the same for every planner (src/navigation/backup_recovery.hpp;
  # docs/DDP.md "A back-up recovery for every planner"). Nav2's progress checker gives the robot
  # movement_time_allowance (10 s) to move required_movement_radius (0.5 m) before its behaviour
  # tree backs up (BackUp: backup_dist 0.30 m at backup_speed 0.05 m/s, time_allowance 10 s),
  # spins and waits; move_base's recoveries only clear costmaps and rotate. Ours: a robot that has
  # stayed within stall_distance of one spot for stall_time while commanded to stop or creep backs
  # up along its own recent path (or straight back when that path is not behind it), its footprint
  # checked against the scan's points and the remembered ones behind the laser, then the planner
  # drives again. Cycles in which the planner runs its own recovery (the DDP system) restart the
  # timer. stall_time 0 = off.
  stall_time: 8.0          # s, [0, 1000]: our choice, tuned on gen:1001-1060 (3 s helped less): after the
                           #   stuck handling (stuck_time 6 s) had its chance to reroute; Nav2 waits 10 s
  stall_distance: 0.15     # m, [0, 10]: our choice: less than a footprint width; odometry noise stays well inside
  stall_heading: 0.5       # rad, [0, 10]: our choice: a robot turning in place this far is making progress
                           #   (Nav2's PoseProgressChecker counts rotation too); a pinned DWA's heading wanders less
  creep_speed: 0.1         # m/s, [0, 2]: our choice: a planner commanding more is driving, not stalled
  backup_distance: 0.4     # m, [0, 5]: our choice: room to turn the 0.66 m footprint diagonal; below
                           #   the stuck handling's stuck_distance (0.5 m), so a robot that drives back
                           #   into the same pocket still gets its keep-out zone
  min_distance: 0.1        # m, [0, backup_distance]: our choice: a shorter clear way back is not worth it
  backup_speed: 0.2        # m/s, [0, 2]: the DDP system's recovery.reverse_speed (paper code 0.1 .. 0.5)
  margin: 0.02             # m, [0, 1]: DWA's and the DDP system's collision margin (dwa.yaml, ddp.yaml)
  check_distance: 0.3      # m, [0, 5]: our choice: checked ahead each cycle, several times the stop distance at 0.2 m/s
  time_limit: 5.0          # s, [0, 100]: our choice: twice backup_distance / backup_speed plus the plant's lag
  lookahead: 0.25          # m, [0, 5]: our choice: pure pursuit along the recorded path (5 path points)
  trail_length: 3.0        # m, [0, 20]: our choice: the recent path kept (60 points, 5 cm apart)
  memory_radius: 1.5       # m, [0, 10]: the DDP system's recovery.memory_radius
  # At most max_attempts back-ups while the robot stays within attempt_radius of where the first of
  # them started: a planner that cannot use the room is not helped by more (Nav2's recovery
  # subtree retries 6 times for the whole task). 0 = no cap.
  max_attempts: 3          # [0, 1000]: our choice, tuned on gen:1001-1060 (without a cap a robot beside a
                           #   wall was backed 2 m along it in 25 back-ups and timed out, gen:1046 DWA)
  attempt_radius: 1.0      # m, [0, 100]: our choice: a little more than two back-ups
