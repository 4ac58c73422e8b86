#include "navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ddpnav {

NavigatorConfig NavigatorConfig::from_config(const ConfigNode& yaml) {
  NavigatorConfig c;
  const ConfigNode nav = yaml.child("navigator");
  c.local_goal_base = nav.get_double("local_goal_base", 0.0, 20.0);
  c.local_goal_speed_gain = nav.get_double("local_goal_speed_gain", 0.0, 20.0);
  c.replan_every_cycles = nav.get_int("replan_every_cycles", 1, 1000);
  c.obstacle_range = nav.get_double("obstacle_range", 0.5, 100.0);
  c.control_period = nav.get_double("control_period", 0.001, 1.0);
  c.min_partial_path = nav.get_double("min_partial_path", 0.0, 10.0);
  c.global_planner = GlobalPlannerConfig::from_config(yaml.child("global_planner"));
  c.global_inflation_radius = c.global_planner.inflation_radius;
  return c;
}

namespace {

DistanceFieldConfig field_config(const ConfigNode& yaml) {
  return yaml.has("distance_field") ? DistanceFieldConfig::from_config(yaml.child("distance_field")) : DistanceFieldConfig{};
}
CostmapConfig costmap_config(const ConfigNode& yaml) {
  return yaml.has("costmap") ? CostmapConfig::from_config(yaml.child("costmap")) : CostmapConfig{};
}
OccupancyGridConfig grid_config(const ConfigNode& yaml) {
  return yaml.has("occupancy_grid") ? OccupancyGridConfig::from_config(yaml.child("occupancy_grid")) : OccupancyGridConfig{};
}
GlobalPlannerConfig global_config(const NavigatorConfig& c) {
  GlobalPlannerConfig g = c.global_planner;
  g.inflation_radius = c.global_inflation_radius;
  return g;
}

bool finite_pose(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw); }

}  // namespace

struct Navigator::Impl {
  Impl(const RobotSpec& r, const NavigatorConfig& c, const ConfigNode& yaml, double speed)
      : robot(r), config(c), max_speed(speed), field(field_config(yaml)), costmap(costmap_config(yaml)),
        grid(grid_config(yaml)), global(global_config(c)) {
    points.reserve(4096);
    path.reserve(static_cast<std::size_t>(grid.width_cells() + grid.height_cells()) * 4);
    global.reserve(static_cast<std::size_t>(grid.width_cells()) * static_cast<std::size_t>(grid.height_cells()));
  }

  RobotSpec robot;
  NavigatorConfig config;
  double max_speed;
  DistanceField field;
  RollingCostmap costmap;
  OccupancyGrid grid;
  GlobalPlanner global;
  std::vector<Vec2> points;
  std::vector<Vec2> path;
  std::vector<TrajectorySample> rollouts;
  GlobalPlanResult last_plan;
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
  if (config.replan_every_cycles < 1) throw std::invalid_argument("Navigator: replan_every_cycles must be >= 1");
  impl_ = std::make_unique<Impl>(robot, config, navigation_yaml, max_speed);
}

Navigator::~Navigator() = default;

void Navigator::reset(Vec2 goal_in_odom) {
  impl_->goal = goal_in_odom;
  impl_->have_goal = std::isfinite(goal_in_odom.x) && std::isfinite(goal_in_odom.y);
  impl_->grid_placed = false;
  impl_->path.clear();
  impl_->last_plan = {};
  impl_->cycle = 0;
  trace_ = CycleTrace{};
  planner_->reset();
}

void Navigator::capture_rollouts(bool on) { impl_->capture = on; }
const std::vector<Vec2>& Navigator::global_path() const { return impl_->path; }
const DistanceField& Navigator::distance_field() const { return impl_->field; }
const RollingCostmap& Navigator::costmap() const { return impl_->costmap; }
const OccupancyGrid& Navigator::occupancy_grid() const { return impl_->grid; }
const std::vector<Vec2>& Navigator::obstacle_points() const { return impl_->points; }

VelocityCommand Navigator::compute_command(const LaserScan& scan, const Odometry& odom) {
  Impl& m = *impl_;
  validate_scan_fields(scan);  // the one thing that throws: a scan whose geometry is unusable
  trace_.stamp = odom.stamp;
  trace_.replanned = false;
  trace_.command_sanitized = false;
  PlanDiagnostics& diag = trace_.diagnostics;
  diag.samples_evaluated = diag.samples_valid = 0;
  diag.best_cost = 0.0;
  diag.best_cost_terms.clear();
  diag.chosen.clear();
  diag.fallback = false;
  diag.rollouts = m.capture ? &m.rollouts : nullptr;

  const Pose2& pose = odom.pose;
  if (!m.have_goal || !finite_pose(pose)) {
    // No goal, or odometry we cannot place the robot with: stand still rather than guess.
    diag.mode = m.have_goal ? "bad_odometry" : "no_goal";
    diag.fallback = true;
    trace_.command = {};
    return trace_.command;
  }
  const Vec2 position = pose.position();
  int ix, iy;
  if (!m.grid_placed || !m.grid.to_cell(position, ix, iy)) {
    // The map is laid around start and goal; if the robot ever leaves it, it is laid again around
    // where the robot is now (losing the old map beats planning on no map).
    m.grid.recenter((position + m.goal) * 0.5);
    m.grid_placed = true;
    m.path.clear();
  }

  trace_.scan = scan_to_points(scan, pose, m.config.obstacle_range, m.points);
  m.field.build(m.points, position);
  m.costmap.update(m.points, position);
  m.grid.integrate_scan(scan, pose);

  if (m.cycle % m.config.replan_every_cycles == 0 || m.path.empty()) {
    m.last_plan = m.global.plan(m.grid, position, m.goal, m.path);
    trace_.replanned = true;
  }
  trace_.global_path_found = m.last_plan.reached_goal;
  trace_.global_path_partial = m.last_plan.partial;
  trace_.global_expansions = m.last_plan.expansions;

  const double lookahead = m.config.local_goal_speed_gain * m.max_speed + m.config.local_goal_base;
  Vec2 local_goal = m.goal;
  if (m.path.size() >= 2 && (m.last_plan.reached_goal || m.last_plan.length >= m.config.min_partial_path)) {
    local_goal = point_ahead_on_path(m.path, position, lookahead);
    // A partial path that ends next to the robot gives no direction: aim at the goal itself.
    if (!m.last_plan.reached_goal && distance(local_goal, position) < m.config.min_partial_path) local_goal = m.goal;
  }
  trace_.local_goal = local_goal;

  PlanningRequest request;
  request.odometry = &odom;
  request.distance_field = &m.field;
  request.costmap = &m.costmap;
  request.obstacle_points = &m.points;
  request.local_goal = local_goal;
  request.global_goal = m.goal;
  request.global_path = &m.path;
  request.time_step = m.config.control_period;
  VelocityCommand cmd = planner_->plan(request, diag);

  if (!std::isfinite(cmd.linear) || !std::isfinite(cmd.angular)) {
    cmd = {};
    trace_.command_sanitized = true;
  }
  const double v_max = std::min(m.max_speed, m.robot.limits.max_linear_velocity);
  const double v_min = m.robot.limits.min_linear_velocity;
  const double w_max = m.robot.limits.max_angular_velocity;
  const VelocityCommand clamped{std::clamp(cmd.linear, v_min, v_max), std::clamp(cmd.angular, -w_max, w_max)};
  if (!(clamped == cmd)) trace_.command_sanitized = true;
  trace_.command = clamped;
  ++m.cycle;
  return clamped;
}

}  // namespace ddpnav
