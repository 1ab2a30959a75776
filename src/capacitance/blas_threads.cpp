#include "deformable_gf/capacitance/blas_threads.h"

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace deformable_gf {
namespace {

// Looked up at run time: the LAPACK the package links may be OpenBLAS or the reference
// implementation (Debian alternatives), and only OpenBLAS has these entry points.
template <class Fn>
Fn lookup(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

int set_blas_threads(int n) {
  if (n < 1) throw std::invalid_argument("BLAS thread count must be at least 1, got " + std::to_string(n));
  auto set = lookup<void (*)(int)>("openblas_set_num_threads");
  if (!set) return -1;
  set(n);
  return blas_threads();
}

int blas_threads() {
  auto get = lookup<int (*)()>("openblas_get_num_threads");
  return get ? get() : -1;
}

}  // namespace deformable_gf
