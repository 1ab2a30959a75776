// Private to the dense-sum kernel (dense_sum_kernel.h): the column grouping every path
// shares. A path is a class template Pass<K> with a static run(cols, w, rows, y) that adds
// K columns in one pass over y.
#pragma once

#include <cstddef>

namespace deformable_gf::dense_sum_detail {

constexpr int kColumnsPerPass = 4;

template <template <int> class Pass, class T>
void in_groups(const T* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y) {
  std::size_t k = 0;
  for (; k + kColumnsPerPass <= ncols; k += kColumnsPerPass) Pass<kColumnsPerPass>::run(cols + k, w + k, rows, y);
  switch (ncols - k) {  // the last 1-3 columns in one narrower pass
    case 3: Pass<3>::run(cols + k, w + k, rows, y); break;
    case 2: Pass<2>::run(cols + k, w + k, rows, y); break;
    case 1: Pass<1>::run(cols + k, w + k, rows, y); break;
    default: break;
  }
}

void avx2_sum(const float* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y);
void avx2_sum(const double* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y);

}  // namespace deformable_gf::dense_sum_detail
