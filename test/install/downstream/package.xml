<?xml version="1.0"?>
<package format="2">
  <name>dgf_downstream</name>
  <version>0.0.1</version>
  <description>A package that builds against deformable_gf's install space (test fixture).</description>
  <maintainer email="maintainers@example.com">deformable_gf</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>deformable_gf</depend>
</package>
