<!-- ddpnav as a robot's navigation stack: the move_base action server, /front/scan and
     /odometry/filtered in, /cmd_vel out. This is the file that replaces move_base_DWA.launch in the
     BARN Challenge's run.py (README, "ROS 1"). Other topic names: remap them here, e.g.
     <remap from="front/scan" to="scan"/>. Planner parameters: <param name="config/ddp/..."/>. -->
<launch>
  <arg name="planner" default="ddp"/>
  <arg name="max_speed" default="1.5"/>
  <arg name="seed_from" default=""/>
  <arg name="config_dir" default=""/>            <!-- empty: the shipped config/ -->
  <arg name="scan" default="front/scan"/>
  <arg name="odom" default="odometry/filtered"/>
  <arg name="cmd_vel" default="cmd_vel"/>
  <arg name="required" default="false"/>        <!-- true: the launch ends when the node does -->
  <arg name="sync_inputs" default="false"/>     <!-- true only with a lock-step simulator (ddpnav_sim_node) -->

  <node pkg="ddpnav" type="ddpnav_node" name="ddpnav_node" output="screen" required="$(arg required)">
    <param name="planner" value="$(arg planner)"/>
    <param name="max_speed" value="$(arg max_speed)"/>
    <param name="seed_from" value="$(arg seed_from)"/>
    <param name="config_dir" value="$(arg config_dir)"/>
    <param name="sync_inputs" value="$(arg sync_inputs)"/>
    <remap from="front/scan" to="$(arg scan)"/>
    <remap from="odometry/filtered" to="$(arg odom)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
