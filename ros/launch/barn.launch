<!-- The BARN Challenge harness mirrored without Gazebo: ddpnav_sim_node (the robot and world, sim
     time, lock-step), ddpnav_node (the navigation stack) and barn_client.py (run.py's client).
     roslaunch ddpnav barn.launch world:=barn:0 planner:=ddp max_speed:=1.5
     scripts/ros_barn.sh runs it on a private master and prints the client's JSON line. -->
<launch>
  <arg name="world" default="barn:0"/>          <!-- file, barn:N or gen:SEED -->
  <arg name="planner" default="ddp"/>
  <arg name="max_speed" default="1.5"/>
  <arg name="seed" default="1"/>
  <arg name="trial" default="0"/>
  <arg name="plant" default="default"/>         <!-- plant profile as ddpnav run's plant option: default (plant.yaml's), gazebo, ideal, field, ode -->
  <arg name="barn_dir" default=""/>             <!-- empty: the build's ../shared/barn -->
  <param name="/use_sim_time" value="true"/>

  <node pkg="ddpnav" type="ddpnav_sim_node" name="ddpnav_sim" required="true" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="trial" value="$(arg trial)"/>
    <param name="plant" value="$(arg plant)"/>
    <param name="barn_dir" value="$(arg barn_dir)"/>
  </node>

  <include file="$(find ddpnav)/launch/navigation.launch">
    <arg name="planner" value="$(arg planner)"/>
    <arg name="max_speed" value="$(arg max_speed)"/>
    <!-- the planner seed `ddpnav run` derives from (world, seed, trial), published by the sim -->
    <arg name="seed_from" value="/ddpnav_sim/episode_seed"/>
    <arg name="required" value="true"/>
    <arg name="sync_inputs" value="true"/>  <!-- the simulator is lock-step -->
  </include>

  <node pkg="ddpnav" type="barn_client.py" name="barn_client" required="true" output="screen"/>
</launch>
