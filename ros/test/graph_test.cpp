// Tests of ddpnav_node in a real ROS graph (run by rostest: ros/test/*.test, from scripts/ros_test.sh).
// Node tests (node_io.test): this program is the robot, in lock-step on sim time: it publishes the
// scan, odometry and /clock of each 20 Hz cycle, waits for the node's /cmd_vel and integrates it,
// so the results do not depend on how loaded the machine is. World tests (world_match.test):
// ddpnav_sim_node is the robot; this program is the action client and checks the verdict.
#include <actionlib/client/simple_action_client.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <cmath>
#include <condition_variable>
#include <limits>
#include <mutex>
#include <vector>

#include "bench/episode_job.hpp"
#include "conversions.hpp"
#include "node_replica.hpp"
#include "parameters.hpp"

namespace ddpnav::ros1 {
namespace {

using Client = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

move_base_msgs::MoveBaseGoal goal_at(double x, double y, const std::string& frame) {
  move_base_msgs::MoveBaseGoal g;
  g.target_pose.header.frame_id = frame;
  g.target_pose.pose.position.x = x;
  g.target_pose.pose.position.y = y;
  g.target_pose.pose.orientation.w = 1.0;
  return g;
}

/// A kinematic robot in an empty world, driven by /cmd_vel in lock-step with /clock.
class LockstepRobot {
 public:
  LockstepRobot() {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 1);
    scan_pub_ = nh_.advertise<sensor_msgs::LaserScan>("front/scan", 1);
    odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odometry/filtered", 1);
    cmd_sub_ = nh_.subscribe("cmd_vel", 10, &LockstepRobot::on_command, this);
    scan_.header.frame_id = "front_laser";
    scan_.angle_min = -2.35619f;
    scan_.angle_increment = 4.71238f / 719.0f;
    scan_.angle_max = 2.35619f;
    scan_.range_min = 0.1f;
    scan_.range_max = 30.0f;
    scan_.ranges.assign(720, std::numeric_limits<float>::infinity());
    const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
    // Every connection up before the first cycle: on a loaded machine the node's scan and odometry
    // subscriptions can connect after its /clock one, and the first inputs (hence the first answer)
    // were lost (GoalInUnknownFrameIsRejectedWithAReason timed out at t 1.05 at load 7).
    while ((cmd_sub_.getNumPublishers() == 0 || clock_pub_.getNumSubscribers() == 0 ||
            scan_pub_.getNumSubscribers() == 0 || odom_pub_.getNumSubscribers() == 0) &&
           ros::WallTime::now() < until)
      ros::WallDuration(0.05).sleep();
    rosgraph_msgs::Clock c;  // a valid time before anything waits for one (actionlib does)
    c.clock = ros::Time(t_);
    clock_pub_.publish(c);
  }

  /// One cycle: inputs (unless switched off), clock, then the command that answers it.
  geometry_msgs::Twist step() {
    t_ += 0.05;
    const ros::Time stamp(t_);
    if (publish_odometry) {
      nav_msgs::Odometry o;
      o.header.stamp = stamp;
      o.header.frame_id = "odom";
      o.pose.pose.position.x = x_;
      o.pose.pose.position.y = y_;
      o.pose.pose.orientation = quaternion_of(yaw_);
      o.twist.twist.linear.x = v_;
      o.twist.twist.angular.z = w_;
      odom_pub_.publish(o);
    }
    if (publish_scan) {
      scan_.header.stamp = stamp;
      scan_pub_.publish(scan_);
    }
    ros::WallDuration(0.002).sleep();  // inputs before the clock, as the simulator node does
    const int before = answers();
    rosgraph_msgs::Clock c;
    c.clock = stamp;
    clock_pub_.publish(c);
    std::unique_lock<std::mutex> lock(mutex_);
    EXPECT_TRUE(answered_.wait_for(lock, std::chrono::seconds(5), [&] { return answers_ > before; })) << "t " << t_;
    v_ = last_.linear.x;
    w_ = last_.angular.z;
    yaw_ += w_ * 0.05;
    x_ += v_ * std::cos(yaw_) * 0.05;
    y_ += v_ * std::sin(yaw_) * 0.05;
    return last_;
  }
  void run(int cycles) {
    for (int i = 0; i < cycles; ++i) step();
  }
  int answers() {
    std::lock_guard<std::mutex> lock(mutex_);
    return answers_;
  }
  double speed() const { return v_; }
  sensor_msgs::LaserScan& scan() { return scan_; }
  bool publish_odometry = true, publish_scan = true;

 private:
  void on_command(const geometry_msgs::Twist& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    last_ = msg;
    ++answers_;
    answered_.notify_all();
  }
  ros::NodeHandle nh_;
  ros::Publisher clock_pub_, scan_pub_, odom_pub_;
  ros::Subscriber cmd_sub_;
  sensor_msgs::LaserScan scan_;
  std::mutex mutex_;
  std::condition_variable answered_;
  geometry_msgs::Twist last_;
  int answers_ = 0;
  double t_ = 1.0, x_ = 0.0, y_ = 0.0, yaw_ = 0.0, v_ = 0.0, w_ = 0.0;
};

LockstepRobot& robot() {
  static LockstepRobot r;
  return r;
}

Client& client() {
  robot();  // the clock first: the client's constructor waits for a valid sim time
  static Client c("move_base", false);
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(20.0);
  while (!c.isServerConnected() && ros::WallTime::now() < until) {
    robot().step();  // the server's clock-driven parts need time to pass
  }
  return c;
}

/// Sends a goal and steps until the server has accepted (or refused) it.
void send(const move_base_msgs::MoveBaseGoal& g) {
  client().sendGoal(g);
  for (int i = 0; i < 40 && client().getState() == actionlib::SimpleClientGoalState::PENDING; ++i) robot().step();
}

TEST(NodeGraph, GoalInUnknownFrameIsRejectedWithAReason) {
  send(goal_at(5.0, 0.0, "no_such_frame"));
  EXPECT_EQ(client().getState(), actionlib::SimpleClientGoalState::REJECTED);
  EXPECT_NE(client().getState().getText().find("no_such_frame"), std::string::npos) << client().getState().getText();
  EXPECT_EQ(robot().step().linear.x, 0.0);
}

TEST(NodeGraph, DrivesThenPreemptStopsTheRobot) {
  send(goal_at(20.0, 0.0, "odom"));
  ASSERT_EQ(client().getState(), actionlib::SimpleClientGoalState::ACTIVE);
  for (int i = 0; i < 60 && robot().speed() < 0.5; ++i) robot().step();
  ASSERT_GT(robot().speed(), 0.5) << "the robot never got going";
  client().cancelGoal();
  for (int i = 0; i < 20 && !client().getState().isDone(); ++i) robot().step();
  EXPECT_EQ(client().getState(), actionlib::SimpleClientGoalState::PREEMPTED);
  robot().step();  // the cycle that was under way when the cancel came
  for (int i = 0; i < 10; ++i) {
    const geometry_msgs::Twist c = robot().step();
    EXPECT_EQ(c.linear.x, 0.0);
    EXPECT_EQ(c.angular.z, 0.0);
  }
  EXPECT_EQ(robot().speed(), 0.0);
}

TEST(NodeGraph, StaleOdometryGivesZeroCommandAndRecovers) {
  send(goal_at(20.0, 0.0, "odom"));
  for (int i = 0; i < 40 && robot().speed() < 0.3; ++i) robot().step();
  ASSERT_GT(robot().speed(), 0.3);
  robot().publish_odometry = false;
  robot().run(6);  // 0.3 s without odometry: past the 0.25 s watchdog
  for (int i = 0; i < 5; ++i) EXPECT_EQ(robot().step().linear.x, 0.0) << "cycle " << i;
  robot().publish_odometry = true;
  double fastest = 0.0;
  for (int i = 0; i < 20; ++i) fastest = std::max(fastest, robot().step().linear.x);
  EXPECT_GT(fastest, 0.2) << "the node did not recover when odometry came back";
  client().cancelGoal();
  robot().run(3);
}

TEST(NodeGraph, NanAndInfRangesKeepCommandsFiniteAndSafe) {
  send(goal_at(20.0, 0.0, "odom"));
  auto& ranges = robot().scan().ranges;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < ranges.size(); ++i) ranges[i] = i % 3 == 0 ? nan : i % 3 == 1 ? inf : -inf;
  bool moved = false;
  for (int i = 0; i < 40; ++i) {
    const geometry_msgs::Twist c = robot().step();
    ASSERT_TRUE(std::isfinite(c.linear.x) && std::isfinite(c.angular.z));
    EXPECT_LE(c.linear.x, 1.5 + 1e-9);
    moved = moved || c.linear.x > 0.1;
  }
  EXPECT_TRUE(moved) << "no obstacles were reported, so the robot should drive";
  ranges.assign(ranges.size(), inf);
  client().cancelGoal();
  robot().run(3);
}

/// A parameter of the graph as text (rostest sets them from the .test file's args).
std::string param_text(const std::string& name, const std::string& fallback) {
  XmlRpc::XmlRpcValue v;
  if (!ros::param::get(name, v)) return fallback;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeString) return static_cast<std::string>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return std::to_string(static_cast<int>(v));
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return std::to_string(static_cast<double>(v));
  return fallback;
}

/// The episode the graph runs, as the nodes' parameters name it: world, seed, trial, speed, planner.
EpisodeJob job_of_the_graph() {
  EpisodeJob job;
  job.world = param_text("/ddpnav_sim/world", "barn:0");
  job.planner = param_text("/ddpnav_node/planner", "ddp");
  job.max_speed = std::stod(param_text("/ddpnav_node/max_speed", "1.5"));
  job.seed = std::stoull(param_text("/ddpnav_sim/seed", "1"));
  job.trial = std::stoi(param_text("/ddpnav_sim/trial", "0"));
  return job;
}

/// The simulator node's configuration overrides: its ~config/... and its ~plant.
std::vector<std::string> simulator_overrides() {
  ros::NodeHandle sim("/ddpnav_sim");
  std::vector<std::string> overrides = read_config_overrides(sim);
  const std::string plant = param_text("/ddpnav_sim/plant", "default");
  if (plant != "default" && !plant.empty()) overrides.push_back("plant.profile=" + plant);
  return overrides;
}

/// The graph's episode in this process with what the nodes exchange (node_replica.hpp): the
/// controller node's own parameters, the simulator's conversions. The graph must give it bit for bit.
nlohmann::json nodes_in_process() {
  ros::NodeHandle node("/ddpnav_node");
  const NodeParameters params = read_node_parameters(node);
  const double time_origin = std::stod(param_text("/ddpnav_sim/time_origin", "1.0"));
  return run_through_nodes(job_of_the_graph(), params, simulator_overrides(), DDPNAV_BARN_DIR, time_origin);
}

/// What `ddpnav run` gives for the same world, planner, speed, seed, trial and plant profile.
nlohmann::json ddpnav_run_of_the_graph() {
  NodeParameters config;
  config.overrides = simulator_overrides();
  return run_episode_job(job_of_the_graph(), make_config(config), DDPNAV_BARN_DIR);
}

/// What ddpnav_node shows of its work during a run: action feedback, the global path, the rollout
/// markers (published only while someone subscribes, as here) and the cycle-time diagnostic.
struct NodeOutputs {
  NodeOutputs() {
    ros::NodeHandle nh;
    subs.push_back(nh.subscribe<nav_msgs::Path>("/ddpnav_node/global_path", 10, [this](const nav_msgs::Path::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex);
      path_poses = std::max(path_poses, m->poses.size());
    }));
    subs.push_back(nh.subscribe<visualization_msgs::MarkerArray>(
        "/ddpnav_node/rollouts", 10, [this](const visualization_msgs::MarkerArray::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          markers = std::max(markers, m->markers.size());
        }));
    subs.push_back(nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 10, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex);
          for (const auto& status : m->status)
            for (const auto& kv : status.values)
              if (kv.key == "cycle_ms_mean" && std::stod(kv.value) > 0.0) ++cycle_time_reports;
        }));
  }
  void on_feedback(const move_base_msgs::MoveBaseFeedbackConstPtr& f) {
    std::lock_guard<std::mutex> lock(mutex);
    ++feedbacks;
    last_feedback = {f->base_position.pose.position.x, f->base_position.pose.position.y};
  }
  std::vector<ros::Subscriber> subs;
  std::mutex mutex;
  std::size_t path_poses = 0, markers = 0;
  int cycle_time_reports = 0, feedbacks = 0;
  Vec2 last_feedback;
};

// world_*.test: ddpnav_sim_node is the robot and ddpnav_node the navigation stack; this program is
// the action client. The simulator's verdict must be `ddpnav run`'s for the same episode: the
// harness judges the true pose while the node sees only the plant's odometry estimate (which
// drifts under the gazebo and field profiles). The action then ends as succeeded: after the
// verdict the robot drives on to the node's own 0.5 m goal tolerance.
TEST(WorldGraph, BarnWorldThroughTheActionInterfaceAsDdpnavRun) {
  Client c("move_base", true);
  ASSERT_TRUE(c.waitForServer(ros::Duration(60.0)));
  std::vector<double> goal{0.0, 10.0};
  ros::param::get("/ddpnav_sim/goal_in_odom", goal);
  NodeOutputs seen;
  // Connect before the goal: on a quiet machine the whole episode takes a fraction of a wall second,
  // which can be over before a fresh subscription's handshake is done.
  const ros::WallTime connect_until = ros::WallTime::now() + ros::WallDuration(30.0);
  for (const auto& sub : seen.subs)
    while (sub.getNumPublishers() == 0 && ros::WallTime::now() < connect_until) ros::WallDuration(0.01).sleep();
  c.sendGoal(goal_at(goal[0], goal[1], "odom"), Client::SimpleDoneCallback(), Client::SimpleActiveCallback(),
             [&seen](const move_base_msgs::MoveBaseFeedbackConstPtr& f) { seen.on_feedback(f); });
  const nlohmann::json expected = nodes_in_process();
  const nlohmann::json cli = ddpnav_run_of_the_graph();
  // Sim time runs as fast as the node answers; wait on the wall clock.
  const ros::WallTime until = ros::WallTime::now() + ros::WallDuration(300.0);
  while (!c.getState().isDone() && ros::WallTime::now() < until) ros::WallDuration(0.05).sleep();
  XmlRpc::XmlRpcValue result;
  for (int i = 0; i < 100 && !ros::param::get("/ddpnav_sim/result", result); ++i) ros::WallDuration(0.05).sleep();
  ASSERT_EQ(result.getType(), XmlRpc::XmlRpcValue::TypeStruct) << "the simulator set no ~result";
  SCOPED_TRACE("the nodes in process: " + expected.dump());
  // Transport, lock-step and the node's callbacks must add nothing: the same episode, bit for bit.
  EXPECT_EQ(static_cast<std::string>(result["status"]), expected["status"].get<std::string>());
  EXPECT_EQ(static_cast<int>(result["cycles"]), expected["cycles"].get<int>());
  EXPECT_EQ(static_cast<double>(result["time"]), expected["time"].get<double>());
  EXPECT_EQ(static_cast<double>(result["distance"]), expected["distance"].get<double>());
  EXPECT_EQ(static_cast<double>(result["final_pose"][0]), expected["x"].get<double>());
  EXPECT_EQ(static_cast<double>(result["final_pose"][1]), expected["y"].get<double>());
  EXPECT_EQ(static_cast<double>(result["final_pose"][2]), expected["yaw"].get<double>());
  // `ddpnav run` sees the world frame in doubles; the nodes see odometry shifted to the start, yaw
  // through a quaternion, float32 scan geometry and nanosecond stamps. A planner may carry those
  // last bits on to a slightly different episode (centimetres), never to another verdict here.
  SCOPED_TRACE("ddpnav run: " + cli.dump());
  EXPECT_EQ(static_cast<std::string>(result["status"]), cli["status"].get<std::string>());
  RecordProperty("distance_minus_ddpnav_run", std::to_string(static_cast<double>(result["distance"]) -
                                                              cli["distance"].get<double>()));
  if (expected["status"] == "success") {
    EXPECT_EQ(c.getState(), actionlib::SimpleClientGoalState::SUCCEEDED) << c.getState().getText();
  }
  std::lock_guard<std::mutex> lock(seen.mutex);
  EXPECT_GT(seen.feedbacks, 50) << "feedback once per cycle";
  if (expected["status"] == "success") {
    EXPECT_LT(distance(seen.last_feedback, {goal[0], goal[1]}), 0.5 + 0.1) << "the last feedback pose is at the goal";
  }
  EXPECT_GT(seen.path_poses, 10u) << "nav_msgs/Path of the global path";
  EXPECT_GT(seen.markers, 1u) << "MarkerArray of the chosen and sampled rollouts";
  EXPECT_GE(seen.cycle_time_reports, 2) << "cycle time on /diagnostics once a second of sim time";
}

}  // namespace
}  // namespace ddpnav::ros1

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "ddpnav_graph_test");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  const int result = RUN_ALL_TESTS();
  ros::shutdown();
  return result;
}
