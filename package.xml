<?xml version="1.0"?>
<package format="2">
  <name>deformable_gf</name>
  <version>0.1.0</version>
  <description>
    Real-time linear-elastostatic deformable objects for robots and haptic devices:
    precomputed Green's functions and the capacitance matrix algorithm give contact
    forces at haptic rates and the deformed surface for display.
  </description>
  <maintainer email="dev@deformable-gf.invalid">deformable_gf developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>std_srvs</depend>
  <depend>shape_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>urdfdom</depend>
  <depend>bullet</depend>
  <depend>tf2_eigen</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosbag</depend>
  <depend>eigen</depend>
  <depend>hdf5</depend>
  <depend>assimp</depend>
  <depend>suitesparse</depend>
  <depend>tetgen</depend>
  <depend>openssl</depend>
  <depend>zlib</depend>
  <depend>yaml-cpp</depend>
  <depend>cgal</depend>
  <depend>libopen3d-dev</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>liblapack-dev</depend>
  <depend>libopenblas-dev</depend>
  <build_depend>libspectra-dev</build_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>calculix-ccx</test_depend>
</package>
