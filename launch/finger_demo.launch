<!-- A two-segment elastic finger on a small URDF (urdf/elastic_finger.urdf) curling onto
     a rigid obstacle: robot_state_publisher turns the knuckle's joint_states, replayed
     from data/finger_close.bag on simulated time, into the links' tf; deformable_sim runs
     the finger's two GF zones (models://finger/zones.yaml, made by the build: a held seam
     at the knuckle, each zone held on its back face by its link), bonding them anew as
     the knuckle turns. Watch ~obstacle/wrench (the force on the obstacle),
     ~seam/zone0_zone1/wrench (what a knuckle torque sensor reads), ~deformed_mesh and
     /diagnostics; rviz:=true adds RViz. -->
<launch>
  <arg name="bag" default="$(find deformable_gf)/data/finger_close.bag"/>
  <arg name="rate" default="1.0" doc="playback speed"/>
  <arg name="rviz" default="false"/>
  <arg name="output" default="screen"/>
  <arg name="bag_required" default="true" doc="the launch ends when the bag has played"/>
  <arg name="picture" default="" doc="PNG written once the finger has let go: straight and curled onto the obstacle"/>
  <param name="use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(find deformable_gf)/urdf/elastic_finger.urdf"/>
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher"/>
  <include file="$(find deformable_gf)/launch/deformable_sim.launch">
    <arg name="zones" value="models://finger/zones.yaml"/>
    <arg name="frame_id" value="finger_base"/>
    <arg name="tools" value="$(find deformable_gf)/config/tools_finger.yaml"/>
    <arg name="tool_description" value="$(find deformable_gf)/urdf/elastic_finger.urdf"/>
    <arg name="shear_modulus" value="20000"/>
    <arg name="output" value="$(arg output)"/>
  </include>
  <!-- the union is made again whenever the knuckle has turned: at most this often -->
  <param name="deformable_sim/zone_update_rate" value="20"/>
  <!-- rosbag play's clock remapped to the global /clock (see demo_tool.launch) -->
  <node pkg="rosbag" type="play" name="play_joint_states" args="--clock -r $(arg rate) -d 3 $(arg bag)" required="$(arg bag_required)">
    <remap from="clock" to="/clock"/>
  </node>
  <node if="$(eval picture != '')" pkg="deformable_gf" type="finger_picture.py" name="finger_picture" output="screen">
    <param name="png" value="$(arg picture)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find deformable_gf)/rviz/deformable_gf.rviz"/>
</launch>
