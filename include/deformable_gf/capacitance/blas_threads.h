// The BLAS/LAPACK thread count for real-time callers.
//
// OpenBLAS keeps its own thread pool. For the small dense matrices of a capacitance
// update or inversion (a few hundred unknowns) waking that pool costs more than it
// saves, and on a loaded machine its threads compete with the haptic loop: measured
// 2x slower at s = 10 and up to 10x at s = 100. Real-time processes set one thread.
#pragma once

namespace deformable_gf {

/// Sets the BLAS/LAPACK thread count for the whole process (OpenBLAS's
/// openblas_set_num_threads; OpenBLAS 0.3.21 has no per-thread count). Returns the count
/// now in use, or -1 if the BLAS in use offers no such control (then it is single-threaded
/// or controlled by its own environment variables). Throws std::invalid_argument if n < 1.
int set_blas_threads(int n);

/// The BLAS/LAPACK thread count in use, or -1 if the BLAS does not say.
int blas_threads();

}  // namespace deformable_gf
