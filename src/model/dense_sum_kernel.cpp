// Dense GF summation kernel: run-time dispatch and the portable path (dense_sum_kernel.h).
#include "deformable_gf/model/dense_sum_kernel.h"

#include <stdexcept>

#include "dense_sum_passes.h"

namespace deformable_gf {

namespace {

using dense_sum_detail::in_groups;

// Plain loop the compiler vectorises for the package's generic target (SSE2).
template <class T>
struct PortablePass {
  template <int K>
  struct Pass {
    static void run(const T* const* c, const double* w, std::size_t r0, std::size_t rows, double* __restrict y) {
      const T* p[K];
      double wk[K];
      for (int k = 0; k < K; ++k) p[k] = c[k] + r0, wk[k] = w[k];
      y += r0;
      for (std::size_t i = 0; i < rows; ++i) {
        double acc = y[i];
        for (int k = 0; k < K; ++k) acc += wk[k] * static_cast<double>(p[k][i]);
        y[i] = acc;
      }
    }
  };
};

template <class T>
void dispatch(const T* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y,
              DenseSumPath path) {
  if (path == DenseSumPath::Auto) path = dense_sum_auto_path();
  if (path == DenseSumPath::Avx2Fma) {
    if (!dense_sum_avx2_supported())
      throw std::invalid_argument("dense_column_sum: the AVX2/FMA path was asked for on a CPU without AVX2 and FMA");
    dense_sum_detail::avx2_sum(cols, w, ncols, rows, y);
  } else {
    in_groups<PortablePass<T>::template Pass>(cols, w, ncols, rows, y);
  }
}

}  // namespace

bool dense_sum_avx2_supported() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}

DenseSumPath dense_sum_auto_path() {
  return dense_sum_avx2_supported() ? DenseSumPath::Avx2Fma : DenseSumPath::Portable;
}

const char* to_string(DenseSumPath path) {
  switch (path) {
    case DenseSumPath::Auto: return "auto";
    case DenseSumPath::Portable: return "portable";
    case DenseSumPath::Avx2Fma: return "avx2+fma";
  }
  return "?";
}

void dense_column_sum(const float* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y,
                      DenseSumPath path) {
  dispatch(cols, w, ncols, rows, y, path);
}

void dense_column_sum(const double* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y,
                      DenseSumPath path) {
  dispatch(cols, w, ncols, rows, y, path);
}

}  // namespace deformable_gf
