<!-- The simulator node alone; include it from a robot's launch file. -->
<launch>
  <arg name="model_path" default=""              doc="GF model file; empty: the embedded default nodule"/>
  <arg name="frame_id" default="deformable_object" doc="object frame of contacts, wrench and surface"/>
  <arg name="shear_modulus" default="10000"      doc="shear modulus G [Pa]"/>
  <arg name="publish_rate" default="30"          doc="deformed-surface rate [Hz]; 0: after every solve"/>
  <arg name="node_name" default="deformable_sim"/>
  <arg name="output" default="screen"/>
  <node pkg="deformable_gf" type="deformable_sim" name="$(arg node_name)" output="$(arg output)" required="true">
    <param name="model_path" value="$(arg model_path)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="shear_modulus" value="$(arg shear_modulus)"/>
    <param name="publish_rate" value="$(arg publish_rate)"/>
  </node>
</launch>
