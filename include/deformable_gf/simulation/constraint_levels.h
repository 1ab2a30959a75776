// The constraint levels of a model (thesis 3.4-3.6): a model of hierarchical columns has
// its one level; a point-GF model with nested subdivision ids (GFModel::vertex_level)
// has levels 0..L, built from it by the refinement relation (3.79); any other model has
// one level of point constraints.
#pragma once

#include <memory>
#include <string>

#include "deformable_gf/multires/hierarchical_solver.h"

namespace deformable_gf {

/// The constraint-level basis of the model's nested subdivision ids (GFModel::vertex_level),
/// also for a model of hierarchical columns (its coarse point masks need it); one level
/// of point constraints when there are none or the hierarchy cannot be recovered, and
/// then `warning` says why.
std::shared_ptr<const HierarchicalBasis> model_basis(const GFModel& model, std::string& warning);

/// The per-level CMA of `model` at shear modulus G [Pa] over `basis` (model_basis; not
/// used by a model of hierarchical columns, which has its one level). Throws like
/// HierarchicalSolver's constructors.
std::unique_ptr<HierarchicalSolver> make_level_solver(std::shared_ptr<const GFModel> model,
                                                      std::shared_ptr<const HierarchicalBasis> basis, double shear_modulus_pa);

}  // namespace deformable_gf
