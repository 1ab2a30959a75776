<!-- The tool demo with RViz and the shipped display configuration (needs Debian's
     rviz package: scripts/install_deps.sh with the option with-rviz). -->
<launch>
  <arg name="bag" default="$(find deformable_gf)/data/probe_scrape.bag"/>
  <include file="$(find deformable_gf)/launch/demo_tool.launch">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="rviz" value="true"/>
  </include>
</launch>
