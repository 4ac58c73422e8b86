#include "navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ddpnav {

const ParamTable<NavigatorConfig>& navigator_params() {
  using C = NavigatorConfig;
  static const ParamTable<C> table = {
      {"local_goal_base", &C::local_goal_base, 0.0, 20.0},
      {"local_goal_speed_gain", &C::local_goal_speed_gain, 0.0, 20.0},
      {"replan_every_cycles", &C::replan_every_cycles, 1, 1000},
      {"replan_deviation", &C::replan_deviation, 0.05, 100.0},
      {"obstacle_range", &C::obstacle_range, 0.5, 100.0},
      {"control_period", &C::control_period, 0.001, 1.0},
      {"min_partial_path", &C::min_partial_path, 0.0, 10.0},
      {"stuck_time", &C::stuck_time, 0.0, 1000.0},
      {"stuck_distance", &C::stuck_distance, 0.01, 10.0},
      {"keep_out_radius", &C::keep_out_radius, 0.05, 5.0},
      {"keep_out_search", &C::keep_out_search, 0.0, 10.0},
      {"max_keep_outs", &C::max_keep_outs, 1, 1000},
      {"local_reach_time", &C::local_reach_time, 0.1, 60.0},
      {"local_reach_slack", &C::local_reach_slack, 0.0, 10.0},
      {"local_reach_margin", &C::local_reach_margin, 0.0, 10.0},
  };
  return table;
}

NavigatorConfig NavigatorConfig::from_config(const ConfigNode& yaml) {
  const ConfigNode nav = yaml.child("navigator");
  NavigatorConfig c = read_params(nav, navigator_params());
  const std::string policy = nav.get_string("costmap", {"auto", "always", "never"});
  c.costmap = policy == "always" ? CostmapPolicy::always : policy == "never" ? CostmapPolicy::never : CostmapPolicy::automatic;
  c.global_planner = GlobalPlannerConfig::from_config(yaml.child("global_planner"));
  c.global_inflation_radius = c.global_planner.inflation_radius;
  c.recovery = BackupRecoveryConfig::from_config(yaml.child("recovery"));
  return c;
}

void NavigatorConfig::validate() const {
  check_params(navigator_params(), *this, "NavigatorConfig");
  recovery.validate();
}

const char* to_string(ReplanReason reason) {
  switch (reason) {
    case ReplanReason::none: return "none";
    case ReplanReason::no_path: return "no_path";
    case ReplanReason::periodic: return "periodic";
    case ReplanReason::partial: return "partial";
    case ReplanReason::blocked: return "blocked";
    case ReplanReason::deviated: return "deviated";
    case ReplanReason::stuck: return "stuck";
  }
  return "unknown";
}

namespace {

// Rollouts never leave reach_time * v_max + margin around the robot, and the products answer
// "free" outside their window: a larger window costs build time (cells) and buys nothing. A 1 s
// baseline planner needs about a third of the cells of a 2 s one.
double local_half_extent(const NavigatorConfig& c, double reach_time, double max_speed, double configured) {
  return std::min(configured, reach_time * max_speed + c.local_reach_margin);
}
DistanceFieldConfig field_config(const ConfigNode& yaml, const NavigatorConfig& c, double reach_time, double max_speed) {
  DistanceFieldConfig f = DistanceFieldConfig::from_config(yaml.child("distance_field"));
  f.half_extent = std::max(local_half_extent(c, reach_time, max_speed, f.half_extent), f.resolution);
  return f;
}
CostmapConfig costmap_config(const ConfigNode& yaml, const NavigatorConfig& c, double reach_time, double max_speed) {
  CostmapConfig m = CostmapConfig::from_config(yaml.child("costmap"));
  m.half_extent = std::max(local_half_extent(c, reach_time, max_speed, m.half_extent), m.resolution);
  return m;
}

OccupancyGridConfig grid_config(const ConfigNode& yaml) {
  return OccupancyGridConfig::from_config(yaml.child("occupancy_grid"));
}
GlobalPlannerConfig global_config(const NavigatorConfig& c) {
  GlobalPlannerConfig g = c.global_planner;
  g.inflation_radius = c.global_inflation_radius;
  return g;
}

bool finite_pose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

}  // namespace

struct Navigator::Impl {
  Impl(const RobotSpec& r, const NavigatorConfig& c, const ConfigNode& yaml, double reach_time, double speed)
      : robot(r), config(c), max_speed(speed), field(field_config(yaml, c, reach_time, speed)),
        costmap(costmap_config(yaml, c, reach_time, speed)),
        grid(grid_config(yaml)), global(global_config(c)),
        recovery(c.recovery, r.footprint, r.limits.max_angular_velocity) {
    points.reserve(4096);
    path.reserve(static_cast<std::size_t>(grid.width_cells() + grid.height_cells()) * 4);
    keep_outs.reserve(static_cast<std::size_t>(c.max_keep_outs));
    const std::size_t cells = static_cast<std::size_t>(grid.width_cells()) * static_cast<std::size_t>(grid.height_cells());
    global.reserve(cells);
    corridor.assign(cells, 0);
  }

  /// Replanning is due when the path is missing or old, or when this cycle's map changes or the
  /// robot's position make it doubtful.
  ReplanReason replan_reason(Vec2 position) const {
    if (path.empty()) return ReplanReason::no_path;
    if (cycles_since_plan >= config.replan_every_cycles) return ReplanReason::periodic;
    if (!last_plan.reached_goal) {
      if (grid.occupancy_stamp() != plan_stamp) return ReplanReason::partial;
    } else if (grid.changed_cells_overflowed()) {
      return ReplanReason::blocked;
    } else {
      for (const std::int32_t c : grid.changed_cells())
        if (corridor[static_cast<std::size_t>(c)] == corridor_id && grid.occupied_cell(static_cast<std::size_t>(c)))
          return ReplanReason::blocked;
    }
    if (distance_to_path(path, position) > config.replan_deviation) return ReplanReason::deviated;
    return ReplanReason::none;
  }

  /// Marks the cells whose centre lies within the A* inflation (plus a cell) of a path point: a
  /// cell there turning into an obstacle may block the path.
  void mark_corridor() {
    if (++corridor_id == 0) {
      std::fill(corridor.begin(), corridor.end(), 0u);
      corridor_id = 1;
    }
    const double radius = config.global_inflation_radius + grid.resolution();
    for (const Vec2& p : path) grid.for_each_cell_within(p, radius, [&](std::size_t cell, double) { corridor[cell] = corridor_id; });
  }

  /// Stuck handling (see NavigatorConfig::stuck_time): true when a keep-out zone was added this
  /// cycle, so that the path must be planned again. A planner that said last cycle the way ahead is
  /// impassable (`blocked`, PlanDiagnostics::blocked_ahead) gives the verdict without waiting.
  bool check_stuck(Vec2 position, double stamp, bool blocked, Vec2 blocked_point) {
    if (config.stuck_time <= 0.0 || !std::isfinite(stamp)) return false;
    if (!have_anchor || distance(position, anchor) > config.stuck_distance || stamp < anchor_stamp) {
      anchor = position;
      anchor_stamp = stamp;
      have_anchor = true;
    } else if (stamp - anchor_stamp >= config.stuck_time && path.size() >= 2 && last_plan.reached_goal) {
      anchor_stamp = stamp;  // the next verdict waits another stuck_time
      add_keep_out(narrowest_ahead(position));
      return true;
    }
    if (!blocked || !block_where_planner_failed(blocked_point)) return false;
    anchor = position;  // the new way gets its full stuck_time before the timed verdict
    anchor_stamp = stamp;
    return true;
  }
  /// The planner's verdict: the zone goes where it failed to pass, if the path still leads there
  /// (A* may already have found another way; a zone on that one would send the robot back).
  bool block_where_planner_failed(Vec2 point) {
    if (path.size() < 2 || !last_plan.reached_goal || !std::isfinite(point.x) || !std::isfinite(point.y)) return false;
    if (distance_to_path(path, point) > config.keep_out_radius) return false;
    add_keep_out(point);
    return true;
  }
  void add_keep_out(Vec2 centre) {
    if (keep_outs.size() >= static_cast<std::size_t>(config.max_keep_outs)) keep_outs.erase(keep_outs.begin());
    keep_outs.push_back(centre);
    apply_keep_outs();
  }
  Vec2 narrowest_ahead(Vec2 position) const {
    // The narrowest point of the path ahead (least obstacle distance on the A* map) is where the
    // way is most likely too tight for the robot. Points nearer than the zone's radius are passed
    // over: a zone around the robot itself would not change the path (A* may leave a zone).
    int segment = 0;
    point_ahead_on_path(path, position, 0.0, &segment);
    const auto& dist2 = global.obstacle_distance_squared();
    const int nx = grid.width_cells();
    double walked = 0.0, best = std::numeric_limits<double>::infinity();
    Vec2 narrowest = path[static_cast<std::size_t>(segment) + 1];
    for (std::size_t i = static_cast<std::size_t>(segment) + 1; i < path.size() && walked <= config.keep_out_search; ++i) {
      walked += distance(path[i - 1], path[i]);
      if (walked < config.keep_out_radius && i + 1 < path.size()) continue;
      int ix, iy;
      if (!grid.to_cell(path[i], ix, iy)) break;
      const std::size_t c = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx) + static_cast<std::size_t>(ix);
      const double d2 = c < dist2.size() ? dist2[c] : std::numeric_limits<double>::infinity();
      if (d2 < best) {
        best = d2;
        narrowest = path[i];
      }
    }
    return narrowest;
  }
  void apply_keep_outs() {
    global.clear_keep_outs();
    for (const Vec2& k : keep_outs) global.add_keep_out(grid, k, config.keep_out_radius);
  }
  void clear_keep_outs() {
    keep_outs.clear();
    global.clear_keep_outs();
  }

  /// Lays the map around start and goal on the first cycle; if the robot ever leaves it, it is
  /// laid again around where the robot is now (losing the old map beats planning on no map). A
  /// goal farther than the map reaches pulls the centre only so far that the robot keeps a metre
  /// inside.
  void place_grid(Vec2 position) {
    int ix, iy;
    if (grid_placed && grid.to_cell(position, ix, iy)) return;
    Vec2 centre = (position + goal) * 0.5;
    const double hx = std::max(0.5 * grid.width_cells() * grid.resolution() - 1.0, 0.0);
    const double hy = std::max(0.5 * grid.height_cells() * grid.resolution() - 1.0, 0.0);
    centre.x = std::clamp(centre.x, position.x - hx, position.x + hx);
    centre.y = std::clamp(centre.y, position.y - hy, position.y + hy);
    grid.recenter(centre);
    grid_placed = true;
    path.clear();
    clear_keep_outs();  // zones are grid cells: they do not survive the move
  }

  /// This cycle's scan into every map a consumer needs: the points, the distance field and the
  /// costmap when the planner reads them, and the occupancy grid the global planner searches.
  ScanStatistics perceive(const LaserScan& scan, const Pose2& pose) {
    const Vec2 position = pose.position();
    const ScanStatistics stats = scan_to_points(scan, pose, config.obstacle_range, points);
    // update(): the last build stands while the robot's window and every point stay put (the
    // shipped reuse_tolerance; a stopped robot's scans differ by range noise only).
    if (use_field) field.update(points, position);
    if (use_costmap) costmap.update(points, position);
    grid.integrate_scan(scan, pose);
    return stats;
  }

  /// Plans the global path again when it is due (replan_reason) or the robot is stuck; returns why
  /// it did, or ReplanReason::none when the old path stands.
  ReplanReason update_global_path(Vec2 position, double stamp, bool blocked, Vec2 blocked_point) {
    ReplanReason reason = replan_reason(position);
    if (check_stuck(position, stamp, blocked, blocked_point)) reason = ReplanReason::stuck;  // always asked: it keeps the anchor
    if (reason != ReplanReason::none) {
      last_plan = global.plan(grid, position, goal, path);
      if (!last_plan.reached_goal && !keep_outs.empty()) {
        // The zones cut every way to the goal (or it was never reachable): forget them.
        clear_keep_outs();
        last_plan = global.plan(grid, position, goal, path);
      }
      plan_stamp = grid.occupancy_stamp();
      cycles_since_plan = 0;
      mark_corridor();
    }
    ++cycles_since_plan;
    return reason;
  }

  /// The point the local planner drives to: a lookahead (growing with the speed) along the global
  /// path, or the goal itself when there is no path worth following.
  Vec2 local_goal(Vec2 position) const {
    const double lookahead = config.local_goal_speed_gain * max_speed + config.local_goal_base;
    Vec2 local = goal;
    if (path.size() >= 2 && (last_plan.reached_goal || last_plan.length >= config.min_partial_path)) {
      local = point_ahead_on_path(path, position, lookahead);
      // A partial path that ends next to the robot gives no direction: aim at the goal itself.
      if (!last_plan.reached_goal && distance(local, position) < config.min_partial_path) local = goal;
    }
    return local;
  }

  /// What the local planner sees: odometry, this cycle's maps (those it uses) and the goals.
  PlanningRequest request(const Odometry& odom, Vec2 target) const {
    PlanningRequest r;
    r.odometry = &odom;
    r.distance_field = use_field ? &field : nullptr;
    r.costmap = use_costmap ? &costmap : nullptr;
    r.obstacle_points = &points;
    r.local_goal = target;
    r.global_goal = goal;
    r.global_path = &path;
    r.time_step = config.control_period;
    return r;
  }

  /// The navigator's promise, whatever the planner did: a finite command within the robot's and
  /// the planner's limits. A non-finite command becomes a stop; `sanitized` says either happened.
  VelocityCommand limit_command(VelocityCommand cmd, double planner_speed_limit, bool& sanitized) const {
    if (!std::isfinite(cmd.linear) || !std::isfinite(cmd.angular)) {
      cmd = {};
      sanitized = true;
    }
    const double v_max = std::min({max_speed, robot.limits.max_linear_velocity, planner_speed_limit});
    const double v_min = std::max(robot.limits.min_linear_velocity, -planner_speed_limit);
    const double w_max = robot.limits.max_angular_velocity;
    const VelocityCommand clamped{std::clamp(cmd.linear, v_min, v_max), std::clamp(cmd.angular, -w_max, w_max)};
    if (!(clamped == cmd)) sanitized = true;
    return clamped;
  }

  RobotSpec robot;
  NavigatorConfig config;
  double max_speed;
  DistanceField field;
  RollingCostmap costmap;
  OccupancyGrid grid;
  GlobalPlanner global;
  BackupRecovery recovery;
  std::vector<Vec2> points;
  std::vector<Vec2> path;
  std::vector<TrajectorySample> rollouts;
  GlobalPlanResult last_plan;
  std::uint64_t plan_stamp = 0;           // the grid's occupancy stamp when the path was planned
  int cycles_since_plan = 0;
  std::vector<std::uint32_t> corridor;    // per grid cell: corridor_id when near the current path
  std::uint32_t corridor_id = 0;
  bool use_costmap = false;
  bool use_field = true;
  std::vector<Vec2> keep_outs;            // centres of the keep-out zones, oldest first
  Vec2 anchor;                            // where the robot was when stuck_time started counting
  double anchor_stamp = 0.0;
  bool have_anchor = false;
  Vec2 goal;
  bool have_goal = false;
  bool grid_placed = false;
  bool capture = false;
  long cycle = 0;
};

Navigator::Navigator(std::unique_ptr<Planner> planner, const RobotSpec& robot, const NavigatorConfig& config,
                     const ConfigNode& navigation_yaml, double max_speed)
    : planner_(std::move(planner)) {
  if (!planner_) throw std::invalid_argument("Navigator: planner is null");
  if (!std::isfinite(max_speed) || max_speed <= 0.0)
    throw std::invalid_argument("Navigator: max_speed must be finite and > 0, got " + std::to_string(max_speed));
  robot.validate();
  config.validate();
  const double planner_reach = planner_->rollout_reach_time();
  if (!std::isfinite(planner_reach) || planner_reach < 0.0)
    throw std::invalid_argument("Navigator: planner '" + planner_->name() + "' reports a rollout reach time of " +
                                std::to_string(planner_reach) + " s; it must be finite and >= 0");
  const double reach_time = planner_reach > 0.0 ? planner_reach + config.local_reach_slack : config.local_reach_time;
  impl_ = std::make_unique<Impl>(robot, config, navigation_yaml, reach_time, max_speed);
  impl_->use_field = planner_->uses_distance_field();
  impl_->use_costmap = config.costmap == CostmapPolicy::always ||
                       (config.costmap == CostmapPolicy::automatic && planner_->uses_costmap());
}

Navigator::~Navigator() = default;

void Navigator::reset(Vec2 goal_in_odom) {
  impl_->goal = goal_in_odom;
  impl_->have_goal = std::isfinite(goal_in_odom.x) && std::isfinite(goal_in_odom.y);
  impl_->grid_placed = false;
  impl_->path.clear();
  impl_->last_plan = {};
  impl_->cycles_since_plan = 0;
  impl_->cycle = 0;
  impl_->have_anchor = false;
  impl_->clear_keep_outs();
  impl_->recovery.reset();
  trace_ = CycleTrace{};
  planner_->reset();
}

void Navigator::capture_rollouts(bool on) { impl_->capture = on; }
const std::vector<Vec2>& Navigator::global_path() const { return impl_->path; }
const DistanceField& Navigator::distance_field() const { return impl_->field; }
const RollingCostmap& Navigator::costmap() const { return impl_->costmap; }
bool Navigator::builds_costmap() const { return impl_->use_costmap; }
bool Navigator::builds_distance_field() const { return impl_->use_field; }
const OccupancyGrid& Navigator::occupancy_grid() const { return impl_->grid; }
const std::vector<Vec2>& Navigator::obstacle_points() const { return impl_->points; }

VelocityCommand Navigator::compute_command(const LaserScan& scan, const Odometry& odom) {
  Impl& m = *impl_;
  validate_scan_fields(scan);  // the one thing that throws: a scan whose geometry is unusable
  trace_.stamp = odom.stamp;
  trace_.replanned = false;
  trace_.replan_reason = ReplanReason::none;
  trace_.command_sanitized = false;
  trace_.backing_up = false;
  PlanDiagnostics& diag = trace_.diagnostics;
  const bool blocked = diag.blocked_ahead;  // the planner's verdict of the last cycle
  const Vec2 blocked_point = diag.blocked_point;
  diag.clear();
  diag.rollouts = m.capture ? &m.rollouts : nullptr;

  const Pose2& pose = odom.pose;
  if (!m.have_goal || !finite_pose(pose)) {
    // No goal, or odometry we cannot place the robot with: stand still rather than guess.
    diag.mode = m.have_goal ? PlanMode::bad_odometry : PlanMode::no_goal;
    diag.fallback = true;
    trace_.command = {};
    return trace_.command;
  }
  const Vec2 position = pose.position();
  m.place_grid(position);
  trace_.scan = m.perceive(scan, pose);
  m.recovery.observe(odom, scan, m.points);
  const ReplanReason reason = m.update_global_path(position, odom.stamp, blocked, blocked_point);
  if (reason != ReplanReason::none) {
    trace_.replanned = true;
    trace_.replan_reason = reason;
  }
  trace_.global_path_found = m.last_plan.reached_goal;
  trace_.global_path_partial = m.last_plan.partial;
  trace_.global_expansions = m.last_plan.expansions;
  trace_.keep_outs = static_cast<int>(m.keep_outs.size());

  const Vec2 local_goal = m.local_goal(position);
  trace_.local_goal = local_goal;
  trace_.command = drive(odom, local_goal);
  trace_.backups = m.recovery.backups_started();
  ++m.cycle;
  return trace_.command;
}

VelocityCommand Navigator::drive(const Odometry& odom, Vec2 local_goal) {
  // The back-up recovery, when one is under way, drives instead of the planner; when it ends (done,
  // timed out or blocked) the planner drives again in the same cycle.
  Impl& m = *impl_;
  const double limit = planner_->speed_limit();
  if (m.recovery.active()) {
    const VelocityCommand backup = m.recovery.command(odom.pose, odom.stamp, m.points);
    if (m.recovery.active()) {
      trace_.backing_up = true;
      return m.limit_command(backup, limit, trace_.command_sanitized);
    }
  }
  const VelocityCommand cmd = planner_->plan(m.request(odom, local_goal), trace_.diagnostics);
  const VelocityCommand sent = m.limit_command(cmd, limit, trace_.command_sanitized);
  if (!m.recovery.watch(odom.pose, odom.stamp, sent, trace_.diagnostics.mode, m.points)) return sent;
  const VelocityCommand backup = m.recovery.command(odom.pose, odom.stamp, m.points);
  if (!m.recovery.active()) return sent;
  trace_.backing_up = true;
  bool ignored = false;  // the back-up replaces the planner's command; whether that was sanitized stays as it was
  return m.limit_command(backup, limit, ignored);
}

}  // namespace ddpnav
