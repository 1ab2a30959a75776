<!-- Records a probing session into a bag for gf_bag_to_measurements: the probe's wrench
     (geometry_msgs/WrenchStamped), /tf and /tf_static (the probe's pose, the camera, the
     object's rest pose), the depth camera's sensor_msgs/PointCloud2 and any tracked-marker
     geometry_msgs/PointStamped topics. With object_pose given it also publishes the rest
     pose as a static transform world_frame -> object_frame, so the bag holds the
     registration it was recorded with. Stop it with Ctrl-C. -->
<launch>
  <arg name="bag" doc="output bag file"/>
  <arg name="wrench_topic" default="/probe/wrench" doc="WrenchStamped of the probe (force on the object)"/>
  <arg name="cloud_topic" default="/camera/depth/points" doc="PointCloud2 of the observed surface ('' for none)"/>
  <arg name="marker_topics" default="" doc="space-separated PointStamped topics of tracked markers"/>
  <arg name="world_frame" default="world" doc="parent frame of the object's rest pose"/>
  <arg name="object_frame" default="deformable_object" doc="frame of the rest mesh"/>
  <arg name="object_pose" default="" doc="'x y z roll pitch yaw' of object_frame in world_frame ('': already on tf)"/>
  <node if="$(eval arg('object_pose') != '')" pkg="deformable_gf" type="publish_rest_pose.py" name="object_rest_pose">
    <param name="pose" value="$(arg object_pose)"/>
    <param name="parent" value="$(arg world_frame)"/>
    <param name="child" value="$(arg object_frame)"/>
  </node>
  <node pkg="rosbag" type="record" name="record_probing" output="screen"
        args="$(eval '-O ' + str(arg('bag')) + ' /tf /tf_static ' + str(arg('wrench_topic')) + ' ' + str(arg('cloud_topic')) + ' ' + str(arg('marker_topics')))"/>
</launch>
