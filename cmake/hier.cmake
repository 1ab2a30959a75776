# Hierarchical constraints, hierarchical GFs, hierarchical CMA, graceful degradation
# (thesis 3.4-3.6, 5.3): NAME=hier.
if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE test/core/test_hierarchical.cpp)
endif()
add_executable(bench_hierarchical_levels bench/bench_hierarchical_levels.cpp)
target_link_libraries(bench_hierarchical_levels deformable_gf_precompute)
add_dependencies(benchmarks bench_hierarchical_levels)  # scripts/run_benchmarks.sh builds the benchmarks target
if(CATKIN_ENABLE_TESTING)
  target_compile_definitions(test_core PRIVATE DGF_BENCH_HIER="$<TARGET_FILE:bench_hierarchical_levels>")
  add_dependencies(test_core bench_hierarchical_levels)
endif()
