# Precompiled headers: parsing Eigen, GoogleTest and the standard library is a large share
# of every unit's compile time. Only third-party headers go in (an edit of a project header
# would otherwise rebuild whole targets); the units still include what they use, the PCH
# only comes first. GCC uses a PCH only where the macros and options it was made with
# match the unit's (it parses the headers as text otherwise), so the PCHs are made by
# targets that define nothing of their own, and each group below shares one.
if(NOT COMMAND target_precompile_headers)  # CMake < 3.16: the units parse their headers
  return()
endif()

set(DGF_PCH_HEADERS <algorithm> <array> <atomic> <chrono> <cmath> <cstdint> <cstdio> <cstdlib> <cstring>
  <filesystem> <fstream> <functional> <limits> <list> <map> <memory> <mutex> <numeric> <optional>
  <random> <set> <sstream> <stdexcept> <string> <thread> <unordered_map> <utility> <variant> <vector>
  <Eigen/Core> <Eigen/Geometry> <Eigen/LU> <Eigen/Eigenvalues> <Eigen/Sparse> <yaml-cpp/yaml.h>)

# The shared libraries (position-independent code). The core's export macro is switched off,
# as no source reads it and the other libraries would not define it. Precompute is compiled
# with -fopenmp (Eigen then parallelises its products) and has a PCH of its own; the CGAL
# libraries (-frounding-math) have one unit each that includes CGAL and take none.
set_target_properties(deformable_gf_core PROPERTIES DEFINE_SYMBOL "")
target_precompile_headers(deformable_gf_core PRIVATE ${DGF_PCH_HEADERS})
foreach(t deformable_gf_contact deformable_gf_measured deformable_gf_simulation deformable_gf_multizone)
  target_precompile_headers(${t} REUSE_FROM deformable_gf_core)
endforeach()
target_precompile_headers(deformable_gf_precompute PRIVATE ${DGF_PCH_HEADERS})

# The executables without GoogleTest: tools, benchmarks, the node and the ROS tools.
target_precompile_headers(gf_info PRIVATE ${DGF_PCH_HEADERS})
foreach(t gf_precompute gf_merge gf_solve gf_estimate gf_compress gf_remesh gf_zones gf_probe_plan gf_synthetic_probe
    bench_precompute_cma bench_precompute_methods bench_capacitance_updating bench_fem_baseline bench_fem_columns
    bench_element_order bench_interior_sizing bench_hierarchical_levels bench_wavelet_compression bench_multizone
    bench_model_memory bench_measured_estimation ${DGF_SUITE_BENCHES}
    deformable_sim make_demo_bag gf_probe_poses gf_synthetic_probe_bag)
  target_precompile_headers(${t} REUSE_FROM gf_info)
endforeach()

if(CATKIN_ENABLE_TESTING)
  # The test binaries on the libraries (the others have no Eigen on their include path),
  # GoogleTest included.
  target_precompile_headers(test_realtime PRIVATE ${DGF_PCH_HEADERS} <gtest/gtest.h>)
  foreach(t test_core test_multizone test_simulation test_measured test_measured_pipeline test_node test_tools)
    target_precompile_headers(${t} REUSE_FROM test_realtime)
  endforeach()
endif()
