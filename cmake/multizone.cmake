# Multizone models (thesis 5.1): zones bonded at traction and held seams (elastic kinematic
# chains), rigid zones, the condensed seam system, contact on any zone solved with it, the
# zone file (no ROS).
add_library(deformable_gf_multizone
  src/multizone/zone.cpp
  src/multizone/zone_response.cpp
  src/multizone/seam_matching.cpp
  src/multizone/multizone_checks.cpp
  src/multizone/seam_factor.cpp
  src/multizone/held_seams.cpp
  src/multizone/multizone_solver.cpp
  src/multizone/multizone_response.cpp
  src/multizone/multizone_responses.cpp
  src/multizone/zone_file.cpp
  src/multizone/union_model.cpp
)
target_link_libraries(deformable_gf_multizone PUBLIC deformable_gf_core PRIVATE yaml-cpp)

# Zones cut from one mesh along planes and precomputed by FEM (gf_zones). CGAL
# (header-only) meshes the cross-sections, in src/zonecut/cap_mesh_cgal.cpp only.
if(NOT TARGET CGAL::CGAL)  # cmake/remesh.cmake may have found it already
  find_package(CGAL REQUIRED)
endif()
add_library(deformable_gf_zonecut
  src/zonecut/plane_cut.cpp
  src/zonecut/cutter.cpp
  src/zonecut/cap_lift.cpp
  src/zonecut/cap_mesh_cgal.cpp
  src/zonecut/zone_precompute.cpp
)
target_link_libraries(deformable_gf_zonecut PUBLIC deformable_gf_multizone deformable_gf_precompute PRIVATE CGAL::CGAL)

add_executable(gf_zones src/tools/gf_zones.cpp)
target_link_libraries(gf_zones deformable_gf_zonecut)
set_target_properties(gf_zones PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# Multizone chains against one FEM precompute of the whole (bench/suite.list).
add_executable(bench_multizone bench/bench_multizone.cpp)
target_link_libraries(bench_multizone deformable_gf_simulation deformable_gf_precompute)
add_dependencies(benchmarks bench_multizone)

if(CATKIN_ENABLE_TESTING)
  # Zones precomputed by FEM against the FEM of their union (its own binary: it needs only
  # the precompute, and builds without test_core).
  catkin_add_gtest(test_multizone test/multizone/test_multizone_union.cpp test/multizone/test_multizone_seams.cpp
    test/multizone/test_multizone_chain.cpp test/multizone/test_zone_file.cpp test/multizone/test_zone_cut.cpp
    test/multizone/test_union_model.cpp test/multizone/test_zoned_object.cpp test/multizone/test_zone_hold_interior.cpp
    test/multizone/test_zone_group_cut.cpp
    test/multizone/main.cpp)
  target_link_libraries(test_multizone deformable_gf_zonecut deformable_gf_multizone deformable_gf_precompute deformable_gf_simulation)
  target_compile_definitions(test_multizone PRIVATE DGF_GF_ZONES="$<TARGET_FILE:gf_zones>")
  add_dependencies(test_multizone gf_zones)
endif()

# The elastic finger example (launch/finger_demo.launch): a 16 x 16 x 48 mm finger cut at
# the knuckle (z = 24 mm) into two zones bonded at a held seam, each held on its back face
# (y = 0) by its link; the distal zone rides the URDF link phalanx. Made at build time and
# installed beside the default model (the node finds it as models://finger/zones.yaml).
set(DGF_MODELS_DIR ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/models)
set(DGF_FINGER_ZONES ${DGF_MODELS_DIR}/finger/zones.yaml)
set(_py ${PYTHON_EXECUTABLE})
add_custom_command(OUTPUT ${DGF_FINGER_ZONES}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DGF_MODELS_DIR}/finger
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/make_box_off.py ${DGF_MODELS_DIR}/finger/finger.off
    --cells 4,4,12 --spacing 0.004
  COMMAND $<TARGET_FILE:gf_zones> --mesh ${DGF_MODELS_DIR}/finger/finger.off --plane 0,0,0.024,0,0,1 --seam held --element linear
    --fix-below 0,1,0,1e-9 --out ${DGF_MODELS_DIR}/finger --quiet
  COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/set_zone_frame.py ${DGF_FINGER_ZONES} --zone zone1 --frame phalanx
    --translation 0,0,-0.024
  DEPENDS gf_zones scripts/make_box_off.py scripts/set_zone_frame.py
  COMMENT "Cutting and precomputing the elastic finger example's zones")
add_custom_target(finger_model ALL DEPENDS ${DGF_FINGER_ZONES})
if(CATKIN_ENABLE_TESTING)
  add_dependencies(test_install finger_model)  # installed: check_install.sh starts the node on it
endif()
install(DIRECTORY ${DGF_MODELS_DIR}/finger DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/models)

if(CATKIN_ENABLE_TESTING)
  # The node on a multizone object: a 40 x 20 x 20 mm block cut in two bonded cubes by
  # gf_zones, and one model of the whole block to compare with.
  set(DGF_ZONES_block ${DGF_TEST_MODELS}/block_zones/zones.yaml)
  set(DGF_MODEL_block ${DGF_TEST_MODELS}/block.h5)
  set(_block ${DGF_TEST_MODELS}/block.off)
  add_custom_command(OUTPUT ${_block}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${DGF_TEST_MODELS}
    COMMAND ${_py} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/make_box_off.py ${_block} --cells 10,5,5 --spacing 0.004
    DEPENDS scripts/make_box_off.py
    COMMENT "Writing the test block's surface")
  add_custom_command(OUTPUT ${DGF_ZONES_block}
    COMMAND $<TARGET_FILE:gf_zones> --mesh ${_block} --plane 0.02,0,0,1,0,0 --fix-below 0,0,1,1e-9 --element linear
      --out ${DGF_TEST_MODELS}/block_zones --quiet
    DEPENDS gf_zones ${_block}
    COMMENT "Cutting the test block into two zones for the rostests")
  set(DGF_ZONES_block_bem ${DGF_TEST_MODELS}/block_zones_bem/zones.yaml)
  add_custom_command(OUTPUT ${DGF_ZONES_block_bem}
    COMMAND $<TARGET_FILE:gf_zones> --mesh ${_block} --plane 0.02,0,0,1,0,0 --fix-below 0,0,1,1e-9 --method bem
      --out ${DGF_TEST_MODELS}/block_zones_bem --quiet
    DEPENDS gf_zones ${_block}
    COMMENT "Cutting the test block into two BEM zones for the rostests")
  add_custom_command(OUTPUT ${DGF_MODEL_block}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${DGF_TEST_MODELS}
    COMMAND $<TARGET_FILE:gf_precompute> --mesh ${_block} --fix-below 0,0,1,1e-9 --element linear --output ${DGF_MODEL_block} --quiet
    DEPENDS gf_precompute ${_block}
    COMMENT "Precomputing the whole test block for the rostests")
  add_custom_target(test_zone_models DEPENDS ${DGF_ZONES_block} ${DGF_ZONES_block_bem} ${DGF_MODEL_block})
  add_dependencies(test_zone_models test_models)  # one rule per file at a time (see model_kinds.cmake)
  add_dependencies(tests test_zone_models)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/rostest/zones.test "<launch>\n  <!-- generated by cmake/multizone.cmake -->\n"
    "  <include file=\"${CMAKE_CURRENT_SOURCE_DIR}/test/ros/zones.test\">\n"
    "    <arg name=\"zones\" value=\"${DGF_ZONES_block}\"/>\n"
    "    <arg name=\"bem_zones\" value=\"${DGF_ZONES_block_bem}\"/>\n"
    "    <arg name=\"whole_model\" value=\"${DGF_MODEL_block}\"/>\n"
    "    <arg name=\"block_off\" value=\"${_block}\"/>\n  </include>\n</launch>\n")
  add_rostest(${CMAKE_CURRENT_BINARY_DIR}/rostest/zones.test
    DEPENDENCIES deformable_sim test_zone_models ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/finger.test DEPENDENCIES deformable_sim finger_model ${PROJECT_NAME}_generate_messages_py)
endif()
