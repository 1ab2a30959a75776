<!-- Demo with a URDF tool driven from a bag: the probe of urdf/probe_tool.urdf, its
     poses (phantom/pose, as a haptic device driver publishes them) replayed from
     data/probe_scrape.bag on simulated time. Watch ~probe/wrench (1 kHz haptic loop),
     ~contact_state and ~deformed_mesh; rviz:=true adds RViz. -->
<launch>
  <arg name="bag" default="$(find deformable_gf)/data/probe_scrape.bag"/>
  <arg name="rviz" default="false"/>
  <arg name="rate" default="1.0" doc="playback speed"/>
  <param name="use_sim_time" value="true"/>
  <include file="$(find deformable_gf)/launch/deformable_sim.launch">
    <arg name="tools" value="$(find deformable_gf)/config/tools_urdf.yaml"/>
    <arg name="tool_description" value="$(find deformable_gf)/urdf/probe_tool.urdf"/>
  </include>
  <!-- rosbag play publishes clock relative to its namespace: included in a namespace
       it would publish <ns>/clock and every node on simulated time would wait at t = 0,
       so its clock is remapped to the global /clock -->
  <node pkg="rosbag" type="play" name="play_tool_bag" args="--clock -r $(arg rate) -d 3 $(arg bag)" required="true">
    <remap from="clock" to="/clock"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find deformable_gf)/rviz/deformable_gf.rviz"/>
</launch>
