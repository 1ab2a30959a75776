#include "deformable_gf/cma/constraint_ids.h"

#include <stdexcept>

namespace deformable_gf {

std::vector<int> free_positions(const GFModel& m, const std::vector<int>& ids, const char* what,
                                std::vector<char>& used) {
  std::vector<int> pos;
  pos.reserve(ids.size());
  for (int v : ids) {
    if (v < 0 || v >= m.num_vertices())
      throw std::invalid_argument(std::string(what) + " vertex id " + std::to_string(v) +
                                  " is out of range [0, " + std::to_string(m.num_vertices()) + ")");
    if (m.free_index[v] < 0)
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " is fixed by the support and cannot be constrained or loaded");
    if (!m.column_mask[v])
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  (m.column_level.empty()
                                       ? " has no GF column: the model was precomputed for a contactable "
                                         "subset that does not include it"
                                       : " has no hierarchical GF column: it is not a vertex of this "
                                         "constraint level"));
    if (used[v]++)
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " appears more than once");
    pos.push_back(m.free_index[v]);
  }
  return pos;
}

SingularCapacitanceError with_vertices(const SingularCapacitanceError& e, const std::vector<int>& ids) {
  std::string list;
  for (size_t i = 0; i < ids.size() && i < 20; ++i) list += (i ? ", " : "") + std::to_string(ids[i]);
  return SingularCapacitanceError(std::string(e.what()) + " for constrained vertices [" + list +
                                  (ids.size() > 20 ? ", ..." : "") + "]");
}

std::vector<Eigen::Index> positions_in(const std::vector<Eigen::Index>& indices,
                                       const std::vector<Eigen::Index>& cols, size_t domain) {
  std::vector<Eigen::Index> where(domain, -1);
  for (size_t i = 0; i < indices.size(); ++i) where[indices[i]] = static_cast<Eigen::Index>(i);
  std::vector<Eigen::Index> pos(cols.size());
  for (size_t k = 0; k < cols.size(); ++k) pos[k] = where[cols[k]];
  return pos;
}

}  // namespace deformable_gf
