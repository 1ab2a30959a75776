// Private to the dense-sum kernel (dense_sum_kernel.h): the column grouping every path
// shares. A path is a class template Pass<K> with a static run(cols, w, r0, rows, y) that
// adds K columns to y over rows [r0, r0 + rows) in one pass.
#pragma once

#include <cstddef>

namespace deformable_gf::dense_sum_detail {

constexpr int kColumnsPerPass = 4;
// Rows per tile: every pass over a tile re-reads and re-writes its part of y, so the tile
// (8 bytes a row, 256 KiB) stays in L2 beside the streamed columns; at n = 10k one tile
// covers all rows, and a 40k model's columns are read in 128 KiB runs, long enough for
// the prefetchers.
constexpr std::size_t kRowsPerTile = 32768;

template <template <int> class Pass, class T>
void in_groups(const T* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y) {
  for (std::size_t r0 = 0; r0 < rows; r0 += kRowsPerTile) {
    const std::size_t len = rows - r0 < kRowsPerTile ? rows - r0 : kRowsPerTile;
    std::size_t k = 0;
    for (; k + kColumnsPerPass <= ncols; k += kColumnsPerPass) Pass<kColumnsPerPass>::run(cols + k, w + k, r0, len, y);
    switch (ncols - k) {  // the last 1-3 columns in one narrower pass
      case 3: Pass<3>::run(cols + k, w + k, r0, len, y); break;
      case 2: Pass<2>::run(cols + k, w + k, r0, len, y); break;
      case 1: Pass<1>::run(cols + k, w + k, r0, len, y); break;
      default: break;
    }
  }
}

void avx2_sum(const float* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y);
void avx2_sum(const double* const* cols, const double* w, std::size_t ncols, std::size_t rows, double* y);

}  // namespace deformable_gf::dense_sum_detail
