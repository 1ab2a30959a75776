#include "deformable_gf/simulation/constraint_levels.h"

#include <algorithm>
#include <stdexcept>

#include "deformable_gf/mesh/subdivision_connectivity.h"

namespace deformable_gf {

std::shared_ptr<const HierarchicalBasis> model_basis(const GFModel& model, std::string& warning) {
  const int levels = model.vertex_level.empty() ? 0 : *std::max_element(model.vertex_level.begin(), model.vertex_level.end());
  const int n = model.num_vertices();
  if (levels > 0) {
    try {
      const SubdivisionHierarchy h = recover_subdivision_hierarchy(model.mesh, levels);
      const int skip = h.levels() - levels;  // the file's level 0 may itself be subdivided
      std::vector<int> counts(h.level_vertex_count.begin() + skip, h.level_vertex_count.end());
      std::vector<std::array<int, 2>> parents = h.parent_edge;
      for (int v = 0; v < counts[0]; ++v) parents[v] = {-1, -1};
      auto basis = std::make_shared<const HierarchicalBasis>(counts, parents);
      for (int v = 0; v < n; ++v)
        if (basis->vertex_level(v) != model.vertex_level[v])
          throw std::invalid_argument("the recovered level of vertex " + std::to_string(v) + " differs from the file's");
      return basis;
    } catch (const std::exception& e) {
      warning = std::string("the model's subdivision hierarchy cannot be recovered (") + e.what() + "); one constraint level";
    }
  }
  return std::make_shared<const HierarchicalBasis>(std::vector<int>{n}, std::vector<std::array<int, 2>>(n, {-1, -1}));
}

std::unique_ptr<HierarchicalSolver> make_level_solver(std::shared_ptr<const GFModel> model,
                                                      std::shared_ptr<const HierarchicalBasis> basis, double G) {
  if (!model) throw std::invalid_argument("make_level_solver: null model");
  if (!model->column_level.empty()) return std::make_unique<HierarchicalSolver>(model, G);
  return std::make_unique<HierarchicalSolver>(model, std::move(basis), G);
}

}  // namespace deformable_gf
