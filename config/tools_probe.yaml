# One spherical probe driven by a haptic device driver that publishes <device>/pose
# (geometry_msgs/PoseStamped, metres), as the Geomagic/Phantom ROS drivers do.
tools:
  - name: probe
    shape: {type: sphere, radius: 0.008}
    device: phantom         # pose from phantom/pose; a frame other than the object frame goes through tf2
    frame: probe_link       # frame of the probe's wrench (~probe/wrench)
