# Measured GFs (thesis 6.2), the robot side: probe planning (6.2.1), the synthetic probing
# robot, and the ROS tools that turn plans into poses and recorded bags into measurement
# files. The planning and the synthetic robot are ROS-free: library deformable_gf_measured
# (CMakeLists.txt lists its sources).
add_executable(gf_probe_plan src/tools/gf_probe_plan.cpp)
target_link_libraries(gf_probe_plan deformable_gf_measured)
add_executable(gf_synthetic_probe src/tools/gf_synthetic_probe.cpp)
target_link_libraries(gf_synthetic_probe deformable_gf_measured)

# ROS tools (src/ros_tools): plan -> PoseArray, synthetic robot -> bag, bag -> measurements
find_package(Open3D REQUIRED)  # point-to-plane ICP of the rest pose
add_executable(gf_probe_poses src/ros_tools/gf_probe_poses.cpp)
target_link_libraries(gf_probe_poses deformable_gf_measured ${catkin_LIBRARIES} yaml-cpp)
add_executable(gf_synthetic_probe_bag src/ros_tools/gf_synthetic_probe_bag.cpp)
target_link_libraries(gf_synthetic_probe_bag deformable_gf_measured ${catkin_LIBRARIES})
add_executable(gf_bag_to_measurements src/ros_tools/gf_bag_to_measurements.cpp src/ros_tools/icp_registration.cpp)
target_link_libraries(gf_bag_to_measurements deformable_gf_measured ${catkin_LIBRARIES} Open3D::Open3D)
foreach(t gf_probe_poses gf_synthetic_probe_bag gf_bag_to_measurements)
  target_include_directories(${t} PRIVATE ${catkin_INCLUDE_DIRS} ${CMAKE_CURRENT_SOURCE_DIR}/src/tools)
endforeach()

set(DGF_MEASURED_TOOLS gf_probe_plan gf_synthetic_probe gf_probe_poses gf_synthetic_probe_bag gf_bag_to_measurements)
set_target_properties(${DGF_MEASURED_TOOLS} PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Without a ROS master: the round trip runs the tools (the bag ones read and write bags only).
  catkin_add_gtest(test_measured_pipeline test/measured/test_probe_plan.cpp test/measured/test_synthetic_probing.cpp
    test/measured/test_bag_round_trip.cpp test/measured/main.cpp)
  target_link_libraries(test_measured_pipeline deformable_gf_measured deformable_gf_precompute yaml-cpp)
  target_compile_definitions(test_measured_pipeline PRIVATE
    DGF_GF_PROBE_PLAN="$<TARGET_FILE:gf_probe_plan>"
    DGF_GF_SYNTHETIC_PROBE="$<TARGET_FILE:gf_synthetic_probe>"
    DGF_GF_SYNTHETIC_PROBE_BAG="$<TARGET_FILE:gf_synthetic_probe_bag>"
    DGF_GF_BAG_TO_MEASUREMENTS="$<TARGET_FILE:gf_bag_to_measurements>"
    DGF_GF_PROBE_POSES="$<TARGET_FILE:gf_probe_poses>"
    DGF_GF_PRECOMPUTE="$<TARGET_FILE:gf_precompute>")
  add_dependencies(test_measured_pipeline ${DGF_MEASURED_TOOLS} gf_precompute)
endif()

install(TARGETS ${DGF_MEASURED_TOOLS}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  add_rostest(test/ros/record_probing.test DEPENDENCIES gf_precompute ${DGF_MEASURED_TOOLS} ${PROJECT_NAME}_generate_messages_py)
endif()
