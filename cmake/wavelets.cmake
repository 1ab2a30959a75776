# Wavelet GFs (thesis 3.1-3.3): domains and lifted/unlifted linear and butterfly
# vertex wavelets, wavelet GF compression, the fast-summation CMA; gf_compress and the
# compression benchmark.
target_sources(deformable_gf_core PRIVATE
  src/multires/domain_transform.cpp
  src/multires/wavelet_gf.cpp
  src/cma/fast_summation_solver.cpp)

if(CATKIN_ENABLE_TESTING)
  target_sources(test_core PRIVATE
    test/core/test_wavelet_transform.cpp
    test/core/test_wavelet_gf.cpp
    test/core/test_fast_summation.cpp)
endif()
