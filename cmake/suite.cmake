# The benchmark and stress suite (docs/benchmarks.md): scripts/run_benchmarks.sh runs every bench
# listed in bench/suite.list; its --quick mode runs in test_benchmarks (Tools.BenchmarkSuiteQuickMode).
set(DGF_SUITE_BENCHES bench_stability bench_haptic_latency bench_scaling bench_skip)
foreach(b ${DGF_SUITE_BENCHES})
  add_executable(${b} bench/${b}.cpp)
  target_link_libraries(${b} deformable_gf_precompute deformable_gf_contact Threads::Threads)
  target_compile_definitions(${b} PRIVATE DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endforeach()
target_link_libraries(bench_skip deformable_gf_simulation)  # times Simulation::step, the node's frame
target_link_libraries(bench_stability deformable_gf_simulation)  # haptic run re-solves through Simulation::step
target_compile_definitions(bench_fem_baseline PRIVATE DGF_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# large-model bench (bench/suite_large.list): the node's simulation on a compressed model
add_executable(bench_model_memory bench/bench_model_memory.cpp)
target_link_libraries(bench_model_memory deformable_gf_simulation)
target_compile_definitions(bench_model_memory PRIVATE DGF_DEFAULT_MODEL="${DGF_DEFAULT_MODEL}")
add_dependencies(bench_model_memory default_model)
# measured GF models from a synthetic probing session (thesis 6.2)
add_executable(bench_measured_estimation bench/bench_measured_estimation.cpp)
target_link_libraries(bench_measured_estimation deformable_gf_measured deformable_gf_precompute)
add_custom_target(benchmarks DEPENDS bench_model_memory bench_measured_estimation bench_element_order bench_interior_sizing ${DGF_SUITE_BENCHES} bench_fem_baseline bench_capacitance_updating
  bench_precompute_cma bench_precompute_methods bench_fem_columns)

if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE test/core/test_float32_drift.cpp)
  add_dependencies(test_core benchmarks)
  # The quick suite in its own binary (it links none of the libraries): scripts/run_tests.sh
  # runs it beside test_core.
  catkin_add_gtest(test_benchmarks test/core/test_bench_suite.cpp test/core/main.cpp)
  target_compile_definitions(test_benchmarks PRIVATE
    DGF_BENCH_DIR="$<TARGET_FILE_DIR:bench_stability>"
    DGF_RUN_BENCHMARKS="${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_benchmarks.sh")
  add_dependencies(test_benchmarks benchmarks)
endif()
