<?xml version="1.0"?>
<!-- A two-segment elastic finger (launch/finger_demo.launch): the base segment rides the
     link finger_base, the distal segment the link phalanx, which turns about x at the
     knuckle (z = 0.024 m, on the finger's back face y = 0); negative angles curl the
     finger towards +y, onto the obstacle, a rigid box fixed to the base. The elastic
     segments are GF zones (models/finger/zones.yaml), not links: their visuals here are
     only for RViz. -->
<robot name="elastic_finger">
  <link name="finger_base">
    <visual>
      <origin xyz="0.008 -0.003 0.012"/>
      <geometry><box size="0.016 0.006 0.024"/></geometry>
    </visual>
  </link>
  <link name="phalanx">
    <visual>
      <origin xyz="0.008 -0.003 0.012"/>
      <geometry><box size="0.016 0.006 0.024"/></geometry>
    </visual>
  </link>
  <joint name="knuckle" type="revolute">
    <parent link="finger_base"/>
    <child link="phalanx"/>
    <origin xyz="0 0 0.024"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="1.0" velocity="1.0"/>
  </joint>
  <link name="obstacle">
    <collision>
      <geometry><box size="0.03 0.01 0.016"/></geometry>
    </collision>
    <visual>
      <geometry><box size="0.03 0.01 0.016"/></geometry>
    </visual>
  </link>
  <!-- its face y = 0.0175 is 1.5 mm in front of the finger's pad (y = 0.016), beside the tip -->
  <joint name="obstacle_mount" type="fixed">
    <parent link="finger_base"/>
    <child link="obstacle"/>
    <origin xyz="0.008 0.0225 0.038"/>
  </joint>
</robot>
