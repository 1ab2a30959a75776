// Checks shared by the CMA solvers (dense and fast-summation) on the vertex ids they are
// asked to constrain or load.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// Positions in `free` of `ids`. Throws std::invalid_argument naming the vertex (and
/// `what`, e.g. "constrained") if one is out of range, fixed, without a GF column, or
/// already marked in `used` (one entry per vertex, incremented here).
std::vector<int> free_positions(const GFModel& m, const std::vector<int>& ids, const char* what,
                                std::vector<char>& used);

/// `e` with the first 20 of the constrained vertex ids appended to its message.
SingularCapacitanceError with_vertices(const SingularCapacitanceError& e, const std::vector<int>& ids);

/// Position of each of `cols` in `indices` (both scalar ids below `domain`); -1 if absent.
std::vector<Eigen::Index> positions_in(const std::vector<Eigen::Index>& indices,
                                       const std::vector<Eigen::Index>& cols, size_t domain);

}  // namespace deformable_gf
