# gf_remesh: arbitrary closed meshes -> semi-regular meshes with subdivision connectivity
# (thesis 3.2.6). CGAL (header-only, Debian libcgal-dev) is used in src/remesh/remesh_cgal.cpp only.
find_package(CGAL REQUIRED)
add_library(deformable_gf_remesh
  src/remesh/remesh.cpp
  src/remesh/remesh_cgal.cpp
  src/remesh/mesh_defects.cpp
  src/remesh/displaced_subdivision.cpp
)
target_link_libraries(deformable_gf_remesh PUBLIC deformable_gf_contact PRIVATE CGAL::CGAL)
# CGAL headers warn about Eigen 4x4 quadrics "maybe uninitialized" (false positive).
set_source_files_properties(src/remesh/remesh_cgal.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")

add_executable(gf_remesh src/tools/gf_remesh.cpp)
target_link_libraries(gf_remesh deformable_gf_remesh deformable_gf_precompute)  # TetGen's surface check
set_target_properties(gf_remesh PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test/core/test_remesh.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/test/core/test_remesh_thin.cpp)
  target_link_libraries(test_core deformable_gf_remesh)
  target_compile_definitions(test_core PRIVATE DGF_GF_REMESH="$<TARGET_FILE:gf_remesh>"
    DGF_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(test_core gf_remesh)
endif()
