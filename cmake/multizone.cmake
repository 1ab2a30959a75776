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
  src/multizone/zone_file.cpp
)
target_link_libraries(deformable_gf_multizone PUBLIC deformable_gf_core PRIVATE yaml-cpp)

# Zones cut from one mesh along planes and precomputed by FEM (gf_zones). CGAL
# (header-only) meshes the cross-sections, in src/zonecut/cap_mesh_cgal.cpp only.
if(NOT TARGET CGAL::CGAL)  # cmake/remesh.cmake may have found it already
  find_package(CGAL REQUIRED)
endif()
add_library(deformable_gf_zonecut
  src/zonecut/plane_cut.cpp
  src/zonecut/cap_mesh_cgal.cpp
  src/zonecut/zone_precompute.cpp
)
target_link_libraries(deformable_gf_zonecut PUBLIC deformable_gf_multizone deformable_gf_precompute PRIVATE CGAL::CGAL)

add_executable(gf_zones src/tools/gf_zones.cpp)
target_link_libraries(gf_zones deformable_gf_zonecut)
set_target_properties(gf_zones PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  # Zones precomputed by FEM against the FEM of their union (its own binary: it needs only
  # the precompute, and builds without test_core).
  catkin_add_gtest(test_multizone test/multizone/test_multizone_union.cpp test/multizone/test_multizone_seams.cpp
    test/multizone/test_multizone_chain.cpp test/multizone/test_zone_file.cpp test/multizone/test_zone_cut.cpp
    test/multizone/test_zone_hold_interior.cpp test/multizone/main.cpp)
  target_link_libraries(test_multizone deformable_gf_zonecut deformable_gf_multizone deformable_gf_precompute)
  target_compile_definitions(test_multizone PRIVATE DGF_GF_ZONES="$<TARGET_FILE:gf_zones>")
  add_dependencies(test_multizone gf_zones)
endif()
