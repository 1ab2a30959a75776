#include "deformable_gf/cma/constraint_ids.h"

#include <algorithm>
#include <cmath>

#include <stdexcept>

namespace deformable_gf {

std::vector<int> free_positions(const GFModel& m, const std::vector<int>& ids, const char* what, Marks& used) {
  std::vector<int> pos;
  free_positions(m, ids, what, used, pos);
  return pos;
}

void free_positions(const GFModel& m, const std::vector<int>& ids, const char* what, Marks& used,
                    std::vector<int>& pos) {
  pos.clear();
  for (int v : ids) {
    if (v < 0 || v >= m.num_vertices())
      throw std::invalid_argument(std::string(what) + " vertex id " + std::to_string(v) +
                                  " is out of range [0, " + std::to_string(m.num_vertices()) + ")");
    if (m.free_index()[v] < 0)
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " is fixed by the support and cannot be constrained or loaded");
    if (!m.column_mask()[v])
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  (m.column_level.empty()
                                       ? " has no GF column: the model was precomputed for a contactable "
                                         "subset that does not include it"
                                       : " has no hierarchical GF column: it is not a vertex of this "
                                         "constraint level"));
    if (used.test_and_set(static_cast<size_t>(v)))
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " appears more than once");
    pos.push_back(m.free_index()[v]);
  }
}

namespace {
std::string first_ids(const std::vector<int>& ids) {
  std::string list;
  for (size_t i = 0; i < ids.size() && i < 20; ++i) list += (i ? ", " : "") + std::to_string(ids[i]);
  return list + (ids.size() > 20 ? ", ..." : "");
}
}  // namespace

SingularCapacitanceError with_vertices(const SingularCapacitanceError& e, const std::vector<int>& ids,
                                       const std::vector<int>& added) {
  std::string what = std::string(e.what()) + " for constrained vertices [" + first_ids(ids) + "]";
  if (!added.empty()) what += "; refused on adding vertices [" + first_ids(added) + "]";
  return SingularCapacitanceError(what);
}

std::vector<int> vertices_of(const GFModel& m, const std::vector<Eigen::Index>& constraint_ids) {
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  std::vector<int> v;
  for (Eigen::Index id : constraint_ids) {
    const Eigen::Index f = id < np3 ? id / 3 : id - np3;
    if (f < 0 || f >= static_cast<Eigen::Index>(m.free.size())) continue;
    const int vertex = m.free[static_cast<size_t>(f)];
    if (std::find(v.begin(), v.end(), vertex) == v.end()) v.push_back(vertex);
  }
  return v;
}

std::vector<Eigen::Index> traction_columns(const GFModel& m, const std::vector<int>& ids,
                                           const Eigen::Matrix3Xd& tractions, Marks& used) {
  if (tractions.cols() != static_cast<Eigen::Index>(ids.size()))
    throw std::invalid_argument("got " + std::to_string(tractions.cols()) + " tractions for " +
                                std::to_string(ids.size()) + " traction vertices");
  if (!tractions.allFinite()) throw std::invalid_argument("applied traction is not finite");
  for (int v : ids)
    if (v >= 0 && v < m.num_vertices() && used.test(static_cast<size_t>(v)))
      throw std::invalid_argument("traction vertex " + std::to_string(v) +
                                  " is also displacement-constrained; a vertex takes one or the other");
  return scalar_indices(free_positions(m, ids, "traction", used));
}

Eigen::Vector3d body_force_parameter(const GFModel& m, double G, const Eigen::Vector3d& g, double rho) {
  if (!(std::isfinite(rho) && rho >= 0) || !g.allFinite())
    throw std::invalid_argument("gravity needs a finite density >= 0 kg/m^3 and a finite acceleration");
  if (rho > 0 && !m.has_gravity())
    throw std::invalid_argument("the model has no body-force response; recompute it with this gf_precompute");
  return rho * m.length_scale_m / G * g;
}

void add_contact_forces(const GFModel& m, ContactSolution& sol) {
  const double L = m.length_scale_m;
  const Eigen::Index s = static_cast<Eigen::Index>(sol.constrained.size());
  sol.nodal_forces.resize(3, s);
  for (Eigen::Index i = 0; i < s; ++i) {
    const int v = sol.constrained[i];
    sol.nodal_forces.col(i) = m.areas(v) * L * L * sol.tractions.col(i);  // eq. 2.5
    sol.force += sol.nodal_forces.col(i);                                 // eq. 4.11
    sol.torque += (L * m.mesh.vertices.col(v)).cross(sol.nodal_forces.col(i));
  }
}

}  // namespace deformable_gf
