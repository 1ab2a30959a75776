# Wavelet GFs (thesis 3.1-3.3): domains and lifted/unlifted linear and butterfly
# vertex wavelets, wavelet GF compression, the fast-summation CMA; gf_compress and the
# compression benchmark.

add_executable(gf_compress src/tools/gf_compress.cpp)
target_link_libraries(gf_compress deformable_gf_core)
set_target_properties(gf_compress PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_BIN_DESTINATION})

add_executable(bench_wavelet_compression bench/bench_wavelet_compression.cpp)
target_link_libraries(bench_wavelet_compression deformable_gf_precompute)
add_dependencies(benchmarks bench_wavelet_compression)  # scripts/run_benchmarks.sh builds the benchmarks target

if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE
    test/core/test_wavelet_transform.cpp
    test/core/test_wavelet_gf.cpp
    test/core/test_fast_summation.cpp
    test/core/test_wavelet_file.cpp
    test/core/test_definite_compression.cpp
    test/core/test_symmetric_rendering.cpp)
  target_compile_definitions(test_core PRIVATE DGF_GF_COMPRESS="$<TARGET_FILE:gf_compress>"
    DGF_BENCH_WAVELET="$<TARGET_FILE:bench_wavelet_compression>")
  add_dependencies(test_core gf_compress bench_wavelet_compression)
endif()
