<!-- Records a contact sequence into a bag: the tool poses (tf, tf_static and the pose
     topics given), the simulator's contact state and wrenches. Start it next to a
     running deformable_sim; stop it with Ctrl-C. Replay with launch/demo_tool.launch
     (bag:=...) or rosbag play with its clock option. -->
<launch>
  <arg name="bag" doc="output bag file"/>
  <arg name="pose_topics" default="/phantom/pose" doc="space-separated PoseStamped topics"/>
  <arg name="sim" default="/deformable_sim" doc="namespace of the simulator node"/>
  <arg name="tools" default="probe" doc="space-separated tool names (for their wrench topics)"/>
  <node pkg="rosbag" type="record" name="record_contacts" output="screen"
        args="-O $(arg bag) /tf /tf_static $(arg pose_topics) $(arg sim)/contact_state $(arg sim)/wrench $(arg sim)/support_wrench $(arg sim)/contacts $(eval ' '.join([arg('sim') + '/' + t + '/wrench' for t in arg('tools').split()]))"/>
</launch>
