cmake_minimum_required(VERSION 3.10)
project(deformable_gf VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp roslib std_msgs std_srvs geometry_msgs visualization_msgs shape_msgs diagnostic_msgs
  tf2 tf2_ros tf2_eigen tf2_msgs sensor_msgs rosbag message_generation)
find_package(Eigen3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(assimp REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
# Bullet's HACD convex decomposition (Debian libbullet-extras-dev; its float64 build)
find_library(HACD_LIBRARY HACD-float64 REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(TETGEN_LIBRARY tet REQUIRED)

add_message_files(FILES ContactConstraints.msg SurfaceTopology.msg DeformedSurface.msg SolveStats.msg
  ContactState.msg)
add_service_files(FILES LoadModel.srv SetConstraintLevel.srv GetStiffness.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

# Public headers include Eigen; the libraries' other dependencies are private.
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES deformable_gf_core deformable_gf_precompute deformable_gf_contact deformable_gf_measured deformable_gf_realtime deformable_gf_simulation deformable_gf_remesh deformable_gf_multizone deformable_gf_zonecut
  CATKIN_DEPENDS message_runtime std_msgs geometry_msgs visualization_msgs shape_msgs diagnostic_msgs
  DEPENDS EIGEN3
)

# ---------------------------------------------------------------------------
# core: the layers common .. io of docs/architecture.md, in that order. No ROS headers
# (as tf2 is to tf2_ros). Every source of the library is listed here and nowhere else.
add_library(deformable_gf_core
  src/common/atomic_file.cpp
  src/mesh/triangle_mesh.cpp
  src/mesh/loop_subdivision.cpp
  src/mesh/subdivision_connectivity.cpp
  src/mesh/mesh_io.cpp
  src/mesh/off_file.cpp
  src/mesh/vertex_selection.cpp
  src/mesh/default_models.cpp
  src/mesh/box_surface.cpp
  src/model/gf_matrix.cpp
  src/model/dense_sum_kernel.cpp
  src/model/dense_sum_avx2.cpp
  src/model/gf_model.cpp
  src/model/model_health.cpp
  src/capacitance/principal_inverse.cpp
  src/capacitance/blas_threads.cpp
  src/capacitance/cost_model.cpp
  src/capacitance/inverse_cache.cpp
  src/cma/capacitance_solver.cpp
  src/cma/constraint_ids.cpp
  src/cma/incremental_deformation.cpp
  src/haptics/contact_stiffness.cpp
  src/haptics/god_object.cpp
  src/haptics/haptic_clamp.cpp
  src/haptics/haptic_safety.cpp
  src/haptics/pressure_mask.cpp
  src/haptics/surface_point.cpp
  src/haptics/surface_stiffness.cpp
  src/haptics/vertex_stiffness.cpp
  src/multires/domain_transform.cpp
  src/multires/wavelet_gf.cpp
  src/multires/wavelet_gf_columns.cpp
  src/multires/definite_compression.cpp
  src/multires/fast_summation_solver.cpp
  src/multires/solver_factory.cpp
  src/multires/hierarchical_basis.cpp
  src/multires/hierarchical_gf.cpp
  src/multires/hierarchical_solver.cpp
  src/multires/coarse_point_mask.cpp
  src/io/model_file.cpp
  src/io/wavelet_gf_file.cpp
  src/io/model_checkpoint.cpp
  src/io/yaml_checks.cpp
  src/io/constraint_file.cpp
  src/io/solution_file.cpp
)
target_include_directories(deformable_gf_core PUBLIC include ${EIGEN3_INCLUDE_DIRS}
  PRIVATE ${HDF5_INCLUDE_DIRS})
# on the one unit that reads it, so that the target's own flags are those of the libraries
# that share its precompiled header (cmake/pch.cmake)
set_source_files_properties(src/model/gf_model.cpp PROPERTIES COMPILE_DEFINITIONS DEFORMABLE_GF_VERSION="${PROJECT_VERSION}")
# Spectra (header-only): Lanczos estimates of extreme eigenvalues (multires/definite_compression)
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsSolver.h REQUIRED)
target_include_directories(deformable_gf_core PRIVATE ${SPECTRA_INCLUDE_DIR})
find_package(LAPACK REQUIRED)
target_link_libraries(deformable_gf_core PRIVATE ${HDF5_C_LIBRARIES} assimp OpenSSL::Crypto ZLIB::ZLIB yaml-cpp ${LAPACK_LIBRARIES} ${CMAKE_DL_LIBS})

# precompute: TetGen volume meshing, FEM assembly, CHOLMOD factorisation, GF columns.
add_library(deformable_gf_precompute
  src/precompute/tet_mesh.cpp
  src/precompute/linear_elasticity.cpp
  src/precompute/quadratic_tet.cpp
  src/precompute/fem_loads.cpp
  src/precompute/support_factor.cpp
  src/precompute/free_dof_solver.cpp
  src/precompute/schur_columns.cpp
  src/precompute/forward_columns.cpp
  src/precompute/fem_precompute.cpp
  src/precompute/rbvp_setup.cpp
  src/precompute/column_plan.cpp
  src/precompute/hierarchical_columns.cpp
  src/precompute/child_process.cpp
  src/precompute/bem_integrals.cpp
  src/precompute/bem_precompute.cpp
  src/precompute/thin_parts.cpp
)
target_include_directories(deformable_gf_precompute PUBLIC ${CHOLMOD_INCLUDE_DIR}
  PRIVATE ${TETGEN_INCLUDE_DIR})
find_package(OpenMP REQUIRED)  # BEM assembly: one collocation row per thread
target_link_libraries(deformable_gf_precompute PUBLIC deformable_gf_core ${CHOLMOD_LIBRARY}
  PRIVATE ${TETGEN_LIBRARY} ${LAPACK_LIBRARIES} OpenMP::OpenMP_CXX)

# contact: rigid tools through Bullet (double precision), tools from URDF (urdfdom, meshes
# as hulls or HACD decompositions), node-based unilateral contact, and the point probe
# (god object whose contacts start from Bullet ray tests on the surface BVH).
add_library(deformable_gf_contact
  src/contact/rigid_tool.cpp
  src/contact/unilateral_contact.cpp
  src/contact/haptic_buffer.cpp
  src/contact/haptic_renderer.cpp
  src/contact/vertex_broadphase.cpp
  src/contact/urdf_tools.cpp
  src/contact/surface_ray_caster.cpp
  src/contact/point_probe.cpp
)
target_link_libraries(deformable_gf_contact PUBLIC deformable_gf_core
  PRIVATE PkgConfig::BULLET PkgConfig::URDFDOM ${HACD_LIBRARY})

# measured: GF models estimated from probing (thesis 6.2): measurement files, robust
# block fits, Laplace fill, odd-vertex inference (no ROS). Contact for Bullet's
# closest-point queries (observed points -> vertices, shifted responses).
add_library(deformable_gf_measured
  src/measured/probe_measurements.cpp
  src/measured/point_mapping.cpp
  src/measured/block_fit.cpp
  src/measured/laplace_fill.cpp
  src/measured/odd_vertex_inference.cpp
  src/measured/fixed_region.cpp
  src/measured/measured_model.cpp
  src/measured/probe_plan.cpp
  src/measured/synthetic_probing.cpp
)
target_link_libraries(deformable_gf_measured PUBLIC deformable_gf_contact deformable_gf_core PRIVATE yaml-cpp)

# command-line tools
add_executable(gf_precompute src/tools/gf_precompute.cpp)
target_link_libraries(gf_precompute deformable_gf_precompute)
add_executable(gf_merge src/tools/gf_merge.cpp)
target_link_libraries(gf_merge deformable_gf_core)
add_executable(gf_info src/tools/gf_info.cpp)
target_link_libraries(gf_info deformable_gf_core)
add_executable(gf_solve src/tools/gf_solve.cpp)
target_link_libraries(gf_solve deformable_gf_core)
add_executable(gf_estimate src/tools/gf_estimate.cpp)
target_link_libraries(gf_estimate deformable_gf_measured)
set_target_properties(gf_precompute gf_merge gf_info gf_solve gf_estimate PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

# The embedded default model, made at build time and remade only when gf_precompute changes.
# The build-time models (this one, the test models of cmake/model_kinds.cmake and
# cmake/multizone.cmake, the finger example) use linear tets: compact shapes without thin
# parts, on which the rostests' tolerances (measured against dense, BEM zones against the
# FEM block, the hierarchical press sweep) are set.
set(DGF_DEFAULT_MODEL ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/models/nodule.h5)
add_custom_command(OUTPUT ${DGF_DEFAULT_MODEL}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}/models
  COMMAND $<TARGET_FILE:gf_precompute> --builtin nodule --element linear --output ${DGF_DEFAULT_MODEL} --quiet
  DEPENDS gf_precompute
  COMMENT "Precomputing the default nodule GF model")
add_custom_target(default_model ALL DEPENDS ${DGF_DEFAULT_MODEL})

# ---------------------------------------------------------------------------
# realtime: the haptic loop thread and its lock-free plumbing (no ROS).
find_package(Threads REQUIRED)
add_library(deformable_gf_realtime src/realtime/haptic_loop.cpp)
target_link_libraries(deformable_gf_realtime PUBLIC deformable_gf_contact Threads::Threads)

# ---------------------------------------------------------------------------
# simulation: one object with its tools, the contact solve, constraint levels, the haptic
# buffer, the support wrench and the deformation (no ROS; the node adapts it).
add_library(deformable_gf_simulation
  src/simulation/constraint_levels.cpp
  src/simulation/node_parameters.cpp
  src/simulation/node_replies.cpp
  src/simulation/simulation.cpp
  src/simulation/simulation_config.cpp
  src/simulation/simulation_diagnostics.cpp
  src/simulation/simulation_step.cpp
  src/simulation/tool_poses.cpp
  src/simulation/tool_specs.cpp
  src/simulation/zoned_object.cpp
)
target_link_libraries(deformable_gf_simulation PUBLIC deformable_gf_realtime deformable_gf_contact deformable_gf_multizone
  deformable_gf_core yaml-cpp)

# ---------------------------------------------------------------------------
# ros: the thin node.
add_executable(deformable_sim
  src/ros/sim_node.cpp
  src/ros/sim_contact.cpp
  src/ros/sim_publish.cpp
  src/ros/sim_zones.cpp
  src/ros/sim_services.cpp
  src/ros/ros_conversions.cpp)
target_include_directories(deformable_sim PRIVATE ${catkin_INCLUDE_DIRS})
target_compile_definitions(deformable_sim PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}")
target_link_libraries(deformable_sim deformable_gf_simulation deformable_gf_realtime ${catkin_LIBRARIES})
add_dependencies(deformable_sim ${PROJECT_NAME}_generate_messages_cpp default_model)

# tool that writes the shipped demo bag (run by hand; the bag is committed):
#   make_demo_bag .ws/devel/share/deformable_gf/models/nodule.h5 data/nodule_poke.bag
add_executable(make_demo_bag src/ros_tools/make_demo_bag.cpp)
target_include_directories(make_demo_bag PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(make_demo_bag deformable_gf_core ${catkin_LIBRARIES})
add_dependencies(make_demo_bag ${PROJECT_NAME}_generate_messages_cpp)

# benchmark
add_executable(bench_precompute_cma bench/bench_precompute_cma.cpp)
target_link_libraries(bench_precompute_cma deformable_gf_precompute)
target_compile_definitions(bench_precompute_cma PRIVATE DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_executable(bench_precompute_methods bench/bench_precompute_methods.cpp)
target_link_libraries(bench_precompute_methods deformable_gf_precompute)
add_executable(bench_capacitance_updating bench/bench_capacitance_updating.cpp)
target_link_libraries(bench_capacitance_updating deformable_gf_precompute)
add_executable(bench_fem_baseline bench/bench_fem_baseline.cpp)
target_link_libraries(bench_fem_baseline deformable_gf_precompute deformable_gf_contact deformable_gf_simulation)
add_executable(bench_fem_columns bench/bench_fem_columns.cpp)
target_link_libraries(bench_fem_columns deformable_gf_precompute)
add_executable(bench_element_order bench/bench_element_order.cpp)
target_link_libraries(bench_element_order deformable_gf_precompute)
target_include_directories(bench_element_order PRIVATE test/core)  # cantilever_beam.h, shared with the tests
target_compile_definitions(bench_element_order PRIVATE DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_executable(bench_interior_sizing bench/bench_interior_sizing.cpp)
target_link_libraries(bench_interior_sizing deformable_gf_precompute)
target_compile_definitions(bench_interior_sizing PRIVATE DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")


# ---------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  catkin_add_gtest(test_core
    test/core/test_mesh.cpp
    test/core/test_subdivision_connectivity.cpp
    test/core/test_child_process.cpp
    test/core/test_model_file.cpp
    test/core/test_model_builder.cpp
    test/core/test_dense_sum.cpp
    test/core/test_fem.cpp
    test/core/test_fem_quadratic.cpp
    test/core/test_fem_graded.cpp
    test/core/test_fem_columns.cpp
    test/core/test_fem_hold_interior.cpp
    test/core/test_support_factor.cpp
    test/core/test_bem.cpp
    test/core/test_model_health.cpp
    test/core/test_verification.cpp
    test/core/test_precompute_runs.cpp
    test/core/test_cma.cpp
    test/core/test_tools.cpp
    test/core/test_tool_safety.cpp
    test/core/test_capacitance_updating.cpp
    test/core/test_incremental_deformation.cpp
    test/core/test_gravity.cpp
    test/core/test_nondimensional.cpp
    test/core/test_mixed_conditions.cpp
    test/core/test_contact.cpp
    test/core/test_haptic_buffer.cpp
    test/core/test_haptic_safety.cpp
    test/core/test_urdf_tools.cpp
    test/core/test_stress_updating.cpp
    test/core/test_haptics_clamp.cpp
    test/core/test_haptics_contact_stiffness.cpp
    test/core/test_haptics_god_object.cpp
    test/core/test_haptics_pressure_mask.cpp
    test/core/test_haptics_surface_stiffness.cpp
    test/core/test_haptics_vertex_stiffness.cpp
    test/core/test_point_probe.cpp
    test/core/test_layering.cpp
    test/core/test_solver_conformance.cpp
    test/core/test_tool_gaps.cpp
    test/core/test_precompute_early_checks.cpp
    test/core/main.cpp)
  # Bullet only to count its allocations (test_point_probe)
  target_link_libraries(test_core deformable_gf_precompute deformable_gf_contact ${HDF5_C_LIBRARIES} PkgConfig::BULLET)
  target_include_directories(test_core PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(test_core PRIVATE
    DGF_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data"
    DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    DGF_GF_PRECOMPUTE="$<TARGET_FILE:gf_precompute>"
    DGF_GF_INFO="$<TARGET_FILE:gf_info>"
    DGF_GF_MERGE="$<TARGET_FILE:gf_merge>"
    DGF_GF_SOLVE="$<TARGET_FILE:gf_solve>"
    DGF_BENCH_FEM_BASELINE="$<TARGET_FILE:bench_fem_baseline>")
  add_dependencies(test_core gf_precompute gf_merge gf_info gf_solve bench_fem_baseline)

  # Real-time properties of the core (heap allocations on the haptic path): its own binary,
  # because it interposes malloc.
  catkin_add_gtest(test_realtime test/realtime/test_update_allocations.cpp test/realtime/count_malloc.cpp
    test/realtime/test_haptic_loop.cpp test/realtime/test_seqlock_loop_stats.cpp test/realtime/main.cpp)
  target_link_libraries(test_realtime deformable_gf_precompute deformable_gf_realtime)

  # Simulation without ROS, on the embedded default model
  catkin_add_gtest(test_simulation test/simulation/test_simulation.cpp test/simulation/test_simulation_levels.cpp
    test/simulation/test_simulation_sticking.cpp
    test/simulation/test_simulation_wavelet.cpp test/simulation/test_node_parameters.cpp test/simulation/test_simulation_probe_levels.cpp
    test/simulation/test_simulation_reports.cpp test/simulation/test_tool_poses.cpp test/simulation/test_node_replies.cpp
    test/simulation/test_simulation_depth_limit.cpp)
  # precompute: the depth-limit test makes quadratic hierarchical GFs in process
  target_link_libraries(test_simulation deformable_gf_simulation deformable_gf_precompute)
  target_compile_definitions(test_simulation PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}"
    DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  add_dependencies(test_simulation default_model)

  # Measured GF models (thesis 6.2) against FEM models as the "real object"
  catkin_add_gtest(test_measured test/measured/test_measured_estimate.cpp test/measured/test_measured_fill.cpp
    test/measured/test_measured_files.cpp test/measured/test_measured_points.cpp test/measured/main.cpp)
  target_link_libraries(test_measured deformable_gf_measured deformable_gf_simulation deformable_gf_precompute ${HDF5_C_LIBRARIES})
  target_include_directories(test_measured PRIVATE ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(test_measured PRIVATE DGF_GF_ESTIMATE="$<TARGET_FILE:gf_estimate>"
    DGF_GF_INFO="$<TARGET_FILE:gf_info>" DGF_GF_COMPRESS="$<TARGET_FILE:gf_compress>")
  add_dependencies(test_measured gf_estimate gf_info gf_compress)

  add_rostest_gtest(test_node test/ros/node.test test/ros/test_node.cpp)
  target_include_directories(test_node PRIVATE ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_node PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}"
    DGF_GF_PRECOMPUTE="$<TARGET_FILE:gf_precompute>"
    DGF_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data"
    DGF_DEMO_BAG="${CMAKE_CURRENT_SOURCE_DIR}/data/nodule_poke.bag")
  target_link_libraries(test_node deformable_gf_simulation ${catkin_LIBRARIES})
  add_dependencies(test_node deformable_sim gf_precompute ${PROJECT_NAME}_generate_messages_cpp)

  add_rostest_gtest(test_tools test/ros/tools.test test/ros/test_tools.cpp)
  target_include_directories(test_tools PRIVATE ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_tools PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}")
  target_link_libraries(test_tools deformable_gf_contact ${catkin_LIBRARIES})
  add_dependencies(test_tools deformable_sim ${PROJECT_NAME}_generate_messages_cpp)

  add_rostest_gtest(test_bag_replay test/ros/bag_replay.test test/ros/test_bag_replay.cpp)
  target_include_directories(test_bag_replay PRIVATE ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_bag_replay PRIVATE DGF_TOOL_BAG="${CMAKE_CURRENT_SOURCE_DIR}/data/probe_scrape.bag")
  target_link_libraries(test_bag_replay ${catkin_LIBRARIES})
  add_dependencies(test_bag_replay deformable_sim)

  add_rostest(test/ros/demo.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/press_sweep.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/slide.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/fuzz.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/staleness.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/moving_frame.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/record_contacts.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)
  add_rostest(test/ros/lift_off.test DEPENDENCIES deformable_sim ${PROJECT_NAME}_generate_messages_py)

  # the install space, with a downstream package built against it (test/install)
  catkin_add_gtest(test_install test/install/test_install.cpp)
  target_compile_definitions(test_install PRIVATE DGF_CHECK_INSTALL="${CMAKE_CURRENT_SOURCE_DIR}/test/install/check_install.sh"
    DGF_BUILD_DIR="${CMAKE_BINARY_DIR}" DGF_CHECK_DEPS="${CMAKE_CURRENT_SOURCE_DIR}/scripts/check_deps.py"
    DGF_PACKAGE_XML="${CMAKE_CURRENT_SOURCE_DIR}/package.xml" DGF_INSTALL_DEPS="${CMAKE_CURRENT_SOURCE_DIR}/scripts/install_deps.sh")
  # what the install rules copy (the generated messages of every language too)
  add_dependencies(test_install deformable_sim gf_precompute gf_merge gf_info gf_solve gf_compress gf_remesh gf_estimate default_model
    ${PROJECT_NAME}_generate_messages)

  add_rostest_gtest(test_bad_start test/ros/bad_start.test test/ros/test_bad_start.cpp)
  target_include_directories(test_bad_start PRIVATE ${catkin_INCLUDE_DIRS})
  target_compile_definitions(test_bad_start PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}")
  target_link_libraries(test_bad_start ${catkin_LIBRARIES})
  add_dependencies(test_bad_start deformable_sim ${PROJECT_NAME}_generate_messages_cpp)
endif()
include(cmake/suite.cmake)
include(cmake/remesh.cmake)
include(cmake/wavelets.cmake)
include(cmake/model_kinds.cmake)
include(cmake/hier.cmake)
include(cmake/measured_pipeline.cmake)
include(cmake/multizone.cmake)
include(cmake/pch.cmake)  # after every target exists

# ---------------------------------------------------------------------------
# install space: the libraries and headers other packages build against, the node and
# the tools, what roslaunch needs, and the default model (the node finds it through the
# package path at run time).
install(TARGETS deformable_gf_core deformable_gf_precompute deformable_gf_contact deformable_gf_measured deformable_gf_realtime deformable_gf_simulation deformable_gf_remesh
  deformable_gf_multizone deformable_gf_zonecut
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS deformable_sim gf_precompute gf_merge gf_info gf_solve gf_compress gf_remesh gf_estimate gf_zones
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config urdf rviz data DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES ${DGF_DEFAULT_MODEL} DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/models)
catkin_install_python(PROGRAMS scripts/play_contact_bag.py scripts/make_tool_bag.py scripts/publish_rest_pose.py
  scripts/finger_picture.py scripts/make_finger_bag.py scripts/set_zone_frame.py scripts/make_box_off.py
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
