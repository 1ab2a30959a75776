#include "deformable_gf/multires/solver_factory.h"

#include <stdexcept>

#include "deformable_gf/multires/fast_summation_solver.h"

namespace deformable_gf {

std::unique_ptr<CapacitanceSolver> make_solver(std::shared_ptr<const GFModel> model, double shear_modulus_pa,
                                               bool prefer_wavelet) {
  if (!model) throw std::invalid_argument("make_solver: null model");
  if (model->wavelet && (prefer_wavelet || model->xi_pp.cols() == 0)) {
    const SubdivisionHierarchy h = model_hierarchy(*model);
    return std::make_unique<FastSummationSolver>(std::move(model), h, shear_modulus_pa);
  }
  return std::make_unique<CapacitanceSolver>(std::move(model), shear_modulus_pa);
}

}  // namespace deformable_gf
