// Dense GF summation kernel, AVX2/FMA path (dense_sum_kernel.h). Only the functions here
// carry target("avx2,fma"): the file is compiled with the package's generic flags, so no
// AVX2 code leaks into shared inline functions, and dense_sum_kernel.cpp calls it only
// after __builtin_cpu_supports said yes.
#include <immintrin.h>

#include "dense_sum_passes.h"

#define DGF_AVX2 __attribute__((target("avx2,fma")))

namespace deformable_gf::dense_sum_detail {

namespace {

// 4 stored entries widened to double.
DGF_AVX2 inline __m256d load4(const float* p) { return _mm256_cvtps_pd(_mm_loadu_ps(p)); }
DGF_AVX2 inline __m256d load4(const double* p) { return _mm256_loadu_pd(p); }

template <class T>
struct Avx2Pass {
  template <int K>
  struct Pass {
    // 16 rows per iteration: one 64-byte line of each float column (two of a double one).
    DGF_AVX2 static void run(const T* const* c, const double* w, std::size_t r0, std::size_t rows,
                             double* __restrict y) {
      const T* p[K];
      __m256d wk[K];
      for (int k = 0; k < K; ++k) p[k] = c[k] + r0, wk[k] = _mm256_set1_pd(w[k]);
      y += r0;
      std::size_t i = 0;
      for (; i + 16 <= rows; i += 16) {
        __m256d a[4];
        for (int j = 0; j < 4; ++j) a[j] = _mm256_loadu_pd(y + i + 4 * j);
        for (int k = 0; k < K; ++k)
          for (int j = 0; j < 4; ++j) a[j] = _mm256_fmadd_pd(wk[k], load4(p[k] + i + 4 * j), a[j]);
        for (int j = 0; j < 4; ++j) _mm256_storeu_pd(y + i + 4 * j, a[j]);
      }
      for (; i < rows; ++i) {
        double acc = y[i];
        for (int k = 0; k < K; ++k) acc += w[k] * static_cast<double>(p[k][i]);
        y[i] = acc;
      }
    }
  };
};

}  // namespace

void avx2_sum(const float* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y) {
  in_groups<Avx2Pass<float>::Pass>(cols, w, ncols, rows, y);
}

void avx2_sum(const double* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y) {
  in_groups<Avx2Pass<double>::Pass>(cols, w, ncols, rows, y);
}

}  // namespace deformable_gf::dense_sum_detail
