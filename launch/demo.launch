<!-- The demo: the simulator on the default model, and the shipped poke sequence played
     through it frame by frame; ends when the sequence is done. -->
<launch>
  <arg name="bag" default="$(find deformable_gf)/data/nodule_poke.bag"/>
  <arg name="png" default="$(env PWD)/deformable_gf_demo.png"/>
  <arg name="model_path" default=""/>
  <include file="$(find deformable_gf)/launch/deformable_sim.launch">
    <arg name="model_path" value="$(arg model_path)"/>
    <arg name="publish_rate" value="0"/>
    <arg name="output" value="log"/>
  </include>
  <node pkg="deformable_gf" type="play_contact_bag.py" name="play_contact_bag" output="screen" required="true">
    <param name="bag" value="$(arg bag)"/>
    <param name="png" value="$(arg png)"/>
  </node>
</launch>
