# Multizone models (thesis 5.1): zones bonded at traction and held seams (elastic kinematic
# chains), rigid zones, the condensed seam system, contact on any zone solved with it (no ROS).
add_library(deformable_gf_multizone
  src/multizone/zone.cpp
  src/multizone/zone_response.cpp
  src/multizone/seam_matching.cpp
  src/multizone/multizone_checks.cpp
  src/multizone/seam_factor.cpp
  src/multizone/held_seams.cpp
  src/multizone/multizone_solver.cpp
  src/multizone/multizone_response.cpp
)
target_link_libraries(deformable_gf_multizone PUBLIC deformable_gf_core)

if(CATKIN_ENABLE_TESTING)
  # Zones precomputed by FEM against the FEM of their union (its own binary: it needs only
  # the precompute, and builds without test_core).
  catkin_add_gtest(test_multizone test/multizone/test_multizone_union.cpp test/multizone/test_multizone_seams.cpp
    test/multizone/test_multizone_chain.cpp
    test/multizone/main.cpp)
  target_link_libraries(test_multizone deformable_gf_multizone deformable_gf_precompute)
endif()
