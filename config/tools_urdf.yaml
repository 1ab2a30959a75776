# The probe of urdf/probe_tool.urdf (tip sphere + shaft cylinder) as a tool; its pose
# comes from phantom/pose. Set pose_topic: "" to take it from tf2 instead (the frame
# probe_link in the object frame).
tools:
  - name: probe
    urdf_link: probe_link
    device: phantom
