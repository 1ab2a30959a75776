# Measured GFs (thesis 6.2), the robot side: probe planning (6.2.1), the synthetic probing
# robot, and the ROS tools that turn plans into poses and recorded bags into measurement
# files. The planning and the synthetic robot are ROS-free (folder measured).
add_library(deformable_gf_probe_plan
  src/measured/probe_plan.cpp
)
target_link_libraries(deformable_gf_probe_plan PUBLIC deformable_gf_core PRIVATE yaml-cpp)

add_executable(gf_probe_plan src/tools/gf_probe_plan.cpp)
target_link_libraries(gf_probe_plan deformable_gf_probe_plan)
set(DGF_MEASURED_TOOLS gf_probe_plan)

set_target_properties(${DGF_MEASURED_TOOLS} PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_measured_pipeline test/measured/test_probe_plan.cpp test/measured/main.cpp)
  target_link_libraries(test_measured_pipeline deformable_gf_probe_plan deformable_gf_precompute)
  target_compile_definitions(test_measured_pipeline PRIVATE DGF_GF_PROBE_PLAN="$<TARGET_FILE:gf_probe_plan>")
  add_dependencies(test_measured_pipeline gf_probe_plan)
endif()

install(TARGETS deformable_gf_probe_plan ${DGF_MEASURED_TOOLS}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
