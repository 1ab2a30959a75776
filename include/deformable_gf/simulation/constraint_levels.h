// The constraint levels of a model (thesis 3.4-3.6): a model of hierarchical columns has
// its one level; a point-GF model with nested subdivision ids (GFModel::vertex_level)
// has levels 0..L, built from it by the refinement relation (3.79); any other model has
// one level of point constraints.
#pragma once

#include <memory>
#include <string>

#include "deformable_gf/multires/hierarchical_solver.h"

namespace deformable_gf {

/// The per-level CMA of `model` at shear modulus G [Pa]. A subdivision hierarchy that
/// cannot be recovered from the mesh gives one level, and `warning` says why. Throws
/// like HierarchicalSolver's constructors.
std::unique_ptr<HierarchicalSolver> make_level_solver(std::shared_ptr<const GFModel> model, double shear_modulus_pa,
                                                      std::string& warning);

}  // namespace deformable_gf
