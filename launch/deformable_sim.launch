<!-- The simulator node alone; include it from a robot's launch file (remaps placed
     before the <include> apply to it). Parameters come from `config`
     (config/deformable_sim.yaml), then `tools` (e.g. config/tools_urdf.yaml) if given;
     each other arg overrides its parameter when it is not empty. -->
<launch>
  <arg name="config" default="$(find deformable_gf)/config/deformable_sim.yaml"/>
  <arg name="tools" default=""           doc="yaml file with a ~tools list; empty: no tools (~contacts input)"/>
  <arg name="tool_description" default="" doc="URDF file of the tool links; empty: none"/>
  <arg name="model_path" default=""      doc="GF model file; empty: the config's (default: embedded nodule)"/>
  <arg name="zones" default=""           doc="zone file of a multizone object, instead of model_path"/>
  <arg name="frame_id" default=""        doc="object frame"/>
  <arg name="shear_modulus" default=""   doc="shear modulus G [Pa]"/>
  <arg name="publish_rate" default=""    doc="graphics rate [Hz]; 0: after every solve"/>
  <arg name="haptic_rate" default=""     doc="haptic loop rate [Hz]; 0: off"/>
  <arg name="contact_mode" default=""    doc="frictionless | sticking"/>
  <arg name="solve_on_pose" default=""   doc="true: solve every tool pose in order (deterministic replay)"/>
  <arg name="node_name" default="deformable_sim"/>
  <arg name="output" default="screen"/>
  <arg name="required" default="true"/>
  <node pkg="deformable_gf" type="deformable_sim" name="$(arg node_name)" output="$(arg output)" required="$(arg required)">
    <rosparam command="load" file="$(arg config)"/>
    <rosparam if="$(eval tools != '')" command="load" file="$(arg tools)"/>
    <param if="$(eval tool_description != '')" name="tool_description" textfile="$(arg tool_description)"/>
    <param if="$(eval model_path != '')" name="model_path" value="$(arg model_path)"/>
    <param if="$(eval zones != '')" name="zones" value="$(arg zones)"/>
    <param if="$(eval frame_id != '')" name="frame_id" value="$(arg frame_id)"/>
    <param if="$(eval shear_modulus != '')" name="shear_modulus" type="double" value="$(arg shear_modulus)"/>
    <param if="$(eval publish_rate != '')" name="publish_rate" type="double" value="$(arg publish_rate)"/>
    <param if="$(eval haptic_rate != '')" name="haptic_rate" type="double" value="$(arg haptic_rate)"/>
    <param if="$(eval contact_mode != '')" name="contact_mode" value="$(arg contact_mode)"/>
    <param if="$(eval solve_on_pose != '')" name="solve_on_pose" type="bool" value="$(arg solve_on_pose)"/>
  </node>
</launch>
