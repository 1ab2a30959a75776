#include "deformable_gf/precompute/hierarchical_columns.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace deformable_gf {

std::vector<std::pair<int, double>> HierarchicalColumns::load(const GFModel& model, int k) const {
  if (column_of.empty() || column_of[k] < 0) return {{k, 1.0}};
  std::vector<std::pair<int, double>> out;
  for (Eigen::SparseMatrix<double>::InnerIterator it(basis.phi, column_of[k]); it; ++it)
    out.emplace_back(model.free[it.row()], it.value());
  return out;
}

HierarchicalColumns plan_hierarchical_columns(GFModel& model, ColumnPlan& plan,
                                              const std::shared_ptr<const HierarchicalBasis>& hierarchy, int level) {
  HierarchicalColumns hc;
  hc.point_areas = model.areas;
  if (level < 0) return hc;
  if (!hierarchy) throw std::invalid_argument("hierarchical GFs need the surface's subdivision hierarchy");
  hc.basis = free_level_basis(model, *hierarchy, level);
  std::vector<int> keep;
  for (int v : hc.basis.vertices)
    if (plan.vertices.empty() || std::count(plan.vertices.begin(), plan.vertices.end(), v)) keep.push_back(v);
  if (keep.empty())
    throw std::invalid_argument("no free vertex of level " + std::to_string(level) + " is in the contactable region");
  plan.vertices = keep;
  hc.column_of.assign(model.num_vertices(), -1);
  for (size_t c = 0; c < hc.basis.vertices.size(); ++c) hc.column_of[hc.basis.vertices[c]] = static_cast<int>(c);
  model.column_level.assign(model.num_vertices(), -1);
  for (int v : keep) {
    model.column_level[v] = level;
    model.areas(v) = hc.basis.areas(hc.column_of[v]);  // hierarchical area: f = a~ lambda
  }
  return hc;
}

}  // namespace deformable_gf
