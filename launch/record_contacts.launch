<!-- Records a contact sequence into a bag: the tool poses (tf, tf_static and the pose
     topics given), the simulator's contact state and wrenches. Start it next to a
     running deformable_sim; stop it with Ctrl-C. Replay with launch/demo_tool.launch
     (bag:=...) or rosbag play with its clock option. -->
<launch>
  <arg name="bag" doc="output bag file"/>
  <arg name="pose_topics" default="/phantom/pose" doc="space-separated PoseStamped topics"/>
  <arg name="sim" default="/deformable_sim" doc="namespace of the simulator node"/>
  <arg name="tools" default="probe" doc="space-separated tool names (for their wrench topics)"/>
  <!-- $(eval) must span the whole attribute (roslaunch cannot mix it with other
       substitutions), and arg() is not visible inside a comprehension or lambda: the
       tool wrench topics are built with str.join. -->
  <node pkg="rosbag" type="record" name="record_contacts" output="screen"
        args="$(eval '-O ' + str(arg('bag')) + ' /tf /tf_static ' + str(arg('pose_topics')) + ' ' + str(arg('sim')) + '/contact_state ' + str(arg('sim')) + '/wrench ' + str(arg('sim')) + '/support_wrench ' + str(arg('sim')) + '/contacts' + ((' ' + str(arg('sim')) + '/' + ('/wrench ' + str(arg('sim')) + '/').join(str(arg('tools')).split()) + '/wrench') if str(arg('tools')).split() else ''))"/>
</launch>
