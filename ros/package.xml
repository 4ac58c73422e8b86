<?xml version="1.0"?>
<!-- Lets roslaunch, rosrun and rostest find ddpnav's nodes without catkin: the build copies this
     file next to the executables (build/ros_package/ddpnav) and scripts/ros_env.sh puts that folder
     on ROS_PACKAGE_PATH. -->
<package format="2">
  <name>ddpnav</name>
  <version>0.1.0</version>
  <description>Decremental Dynamics Planning navigation: ddpnav_node (move_base action server) and ddpnav_sim_node</description>
  <maintainer email="ddpnav@example.invalid">ddpnav</maintainer>
  <license>see the ddpnav repository</license>
  <depend>roscpp</depend>
  <depend>actionlib</depend>
  <depend>move_base_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>rospy</depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
