// The solver for any model kind behind the one CapacitanceSolver interface: the dense CMA
// over dense GFs, the fast-summation CMA (3.3.4) over wavelet GFs without a dense copy.
#pragma once

#include <memory>

#include "deformable_gf/cma/capacitance_solver.h"

namespace deformable_gf {

/// A solver state over `model`: FastSummationSolver when the model holds wavelet GFs and
/// no dense Xi (a compressed model loaded with LoadOptions::decompress off), or when
/// `prefer_wavelet` is set and it has wavelet GFs; otherwise the dense CapacitanceSolver.
/// Throws std::invalid_argument as their constructors do.
std::unique_ptr<CapacitanceSolver> make_solver(std::shared_ptr<const GFModel> model, double shear_modulus_pa,
                                               bool prefer_wavelet = false);

}  // namespace deformable_gf
