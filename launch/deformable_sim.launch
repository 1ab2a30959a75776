<!-- The simulator node alone; include it from a robot's launch file.
     Parameters come from `config` (see config/deformable_sim.yaml); each arg below
     overrides its parameter when it is not empty. -->
<launch>
  <arg name="config" default="$(find deformable_gf)/config/deformable_sim.yaml"/>
  <arg name="model_path" default=""    doc="GF model file; empty: the config's (default: embedded nodule)"/>
  <arg name="frame_id" default=""      doc="object frame of contacts, wrench and surface"/>
  <arg name="shear_modulus" default="" doc="shear modulus G [Pa]"/>
  <arg name="publish_rate" default=""  doc="deformed-surface rate [Hz]; 0: after every solve"/>
  <arg name="node_name" default="deformable_sim"/>
  <arg name="output" default="screen"/>
  <node pkg="deformable_gf" type="deformable_sim" name="$(arg node_name)" output="$(arg output)" required="true">
    <rosparam command="load" file="$(arg config)"/>
    <param if="$(eval model_path != '')" name="model_path" value="$(arg model_path)"/>
    <param if="$(eval frame_id != '')" name="frame_id" value="$(arg frame_id)"/>
    <param if="$(eval shear_modulus != '')" name="shear_modulus" type="double" value="$(arg shear_modulus)"/>
    <param if="$(eval publish_rate != '')" name="publish_rate" type="double" value="$(arg publish_rate)"/>
  </node>
</launch>
