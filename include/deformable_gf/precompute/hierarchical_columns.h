// Hierarchical GF columns computed directly by a precompute (thesis 3.83-3.84, 6.1.3):
// one solve per level-l free vertex and direction, for the traction shaped like its
// level-l hat. Both backends (FEM, BEM) plan their columns with this.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "deformable_gf/model/gf_model.h"
#include "deformable_gf/multires/hierarchical_gf.h"
#include "deformable_gf/precompute/column_plan.h"

namespace deformable_gf {

struct HierarchicalColumns {
  FreeLevelBasis basis;           ///< phi_l restricted to the RBVP
  std::vector<int> column_of;     ///< vertex id -> column of basis.phi, or -1 (point GF)
  Eigen::VectorXd point_areas;    ///< the nodal areas a_j (the model's become hierarchical)

  /// The load of the column of free vertex k: (free vertex j, weight) pairs, the nodal
  /// traction values of phi[l,k] (3.84), or {(k, 1)} for a point GF.
  std::vector<std::pair<int, double>> load(const GFModel& model, int k) const;
};

/// With `level` >= 0: restricts `plan` to the free vertices of level <= `level` (within
/// its contactable subset, if any), sets their model.column_level and hierarchical areas
/// (f = a~ lambda). With `level` < 0 nothing changes and every column is a point GF.
/// Throws std::invalid_argument without a hierarchy, for a level above the finest, or if
/// no such vertex is in the contactable region.
HierarchicalColumns plan_hierarchical_columns(GFModel& model, ColumnPlan& plan,
                                              const std::shared_ptr<const HierarchicalBasis>& hierarchy, int level);

}  // namespace deformable_gf
