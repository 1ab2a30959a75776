# The elastic finger example's obstacle (urdf/elastic_finger.urdf, link obstacle) as a
# tool: a rigid box whose pose comes from tf2 (robot_state_publisher publishes it, fixed
# to finger_base); ~obstacle/wrench is the force the finger puts on it.
tools:
  - name: obstacle
    urdf_link: obstacle
