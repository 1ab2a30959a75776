// The dense GF summation kernel y += sum_k w_k * col_k (eq. 2.15 over whole columns).
//
// The full deformation of a model is this sum over the 3s loaded GF columns; at n = 10k
// and s = 100 it reads 36 MB of float32 entries per frame, so it is bound by memory
// bandwidth, not arithmetic. The kernel therefore
//  - sums several columns per pass over y (4 here), so y is read and written once per 4
//    columns instead of once per column, and each pass streams 4 columns sequentially
//    (few, long, ascending streams: what the hardware prefetchers follow); rows go in
//    tiles of 32k, so the part of y a pass updates stays in L2 on large models;
//  - on CPUs with AVX2 and FMA (detected at run time, __builtin_cpu_supports) uses a path
//    compiled for that target alone (dense_sum_avx2.cpp, function target attributes: the
//    package stays built for generic x86-64, no -march=native), else a portable loop;
//  - widens the stored floats to double and accumulates in double. Being memory-bound,
//    the widening costs no time, and the result stays within double rounding of the
//    exact sum of the stored values (as a plain double loop over the columns): the only
//    float rounding is the one of storage, and the error does not grow with s in float
//    epsilons. Summation order differs from column-by-column (groups of 4, FMA).
#pragma once

#include <cstddef>

namespace deformable_gf {

enum class DenseSumPath {
  Auto,      ///< AVX2/FMA if this CPU has it, else Portable
  Portable,  ///< plain C++ (SSE2 by the compiler on x86-64)
  Avx2Fma,   ///< throws std::invalid_argument on a CPU without AVX2 and FMA
};

/// y[0, rows) += sum over k < ncols of w[k] * cols[k][0, rows), in double.
void dense_column_sum(const float* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y,
                      DenseSumPath path = DenseSumPath::Auto);
void dense_column_sum(const double* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y,
                      DenseSumPath path = DenseSumPath::Auto);

/// Whether this CPU can run DenseSumPath::Avx2Fma.
bool dense_sum_avx2_supported();
/// The path Auto takes on this CPU (Avx2Fma or Portable).
DenseSumPath dense_sum_auto_path();
const char* to_string(DenseSumPath path);

}  // namespace deformable_gf
