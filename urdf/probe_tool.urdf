<?xml version="1.0"?>
<!-- A hand-held probe: a spherical tip (radius 8 mm) on a cylindrical shaft. The link
     frame is at the centre of the tip; the shaft runs along +z. -->
<robot name="deformable_gf_probe">
  <link name="probe_link">
    <visual>
      <geometry><sphere radius="0.008"/></geometry>
    </visual>
    <collision name="tip">
      <geometry><sphere radius="0.008"/></geometry>
    </collision>
    <collision name="shaft">
      <origin xyz="0 0 0.038" rpy="0 0 0"/>
      <geometry><cylinder radius="0.003" length="0.06"/></geometry>
    </collision>
  </link>
</robot>
