// Direct solves on the union of the zones' tetrahedra (cubes.h): the references the
// multizone solutions are compared with.
#pragma once

#include "cubes.h"
#include "deformable_gf/multizone/multizone_solver.h"

namespace deformable_gf::test {

inline ZoneLoad uniform_traction(const std::vector<int>& ids, const Eigen::Vector3d& p) {
  ZoneLoad l;
  l.traction_ids = ids;
  l.tractions = p.replicate(1, ids.size());
  return l;
}

struct UnionSolution {
  Eigen::Matrix3Xd u;          // [m] every union node
  Eigen::Matrix3Xd reactions;  // [N] at union_fixed, then at each zone's constrained vertices
};

// Direct sparse solve on the union's stiffness `K` (default: t.K): the same nodal forces
// a_j L^2 p_j, the support held (or moved by `support`, 3 x |union_fixed|), the
// constrained vertices displaced, and extra nodal forces `extra` (3 x nodes) if given.
inline UnionSolution union_solve(const CubeRow& t, const std::vector<ZoneLoad>& loads,
                                 const std::vector<std::vector<int>>& S, const Eigen::Matrix3Xd* support = nullptr,
                                 const Eigen::SparseMatrix<double>* K = nullptr, const Eigen::Matrix3Xd* extra = nullptr) {
  const int N = static_cast<int>(t.union_tets.nodes.cols());
  Eigen::Matrix3Xd f = extra ? *extra : Eigen::Matrix3Xd::Zero(3, N);
  std::vector<int> dir = t.union_fixed;
  std::vector<Eigen::Vector3d> vals(dir.size(), Eigen::Vector3d::Zero());
  if (support)
    for (size_t i = 0; i < dir.size(); ++i) vals[i] = support->col(i);
  for (int k = 0; k < static_cast<int>(t.zones.size()); ++k) {
    const GFModel& m = *t.zones[k].model;
    const double L = m.length_scale_m;
    for (size_t i = 0; i < loads[k].traction_ids.size(); ++i) {
      const int v = loads[k].traction_ids[i];
      f.col(t.node_map[k][v]) += m.areas(v) * L * L * loads[k].tractions.col(i);
    }
    for (size_t i = 0; i < S[k].size(); ++i) {
      dir.push_back(t.node_map[k][S[k][i]]);
      vals.push_back(loads[k].prescribed.col(i));
    }
  }
  Eigen::Matrix3Xd values(3, dir.size());
  for (size_t i = 0; i < vals.size(); ++i) values.col(i) = vals[i];
  UnionSolution r;
  r.u = solve_dirichlet(K ? *K : t.K, dir, values, f, &r.reactions);
  return r;
}

inline double max_norm(const Eigen::Matrix3Xd& x) { return x.colwise().norm().maxCoeff(); }

// Largest |u_zone - u_union| over every zone's surface vertices, relative to max |u_union|.
inline double union_error(const CubeRow& t, const MultizoneSolution& sol, const UnionSolution& ref) {
  double err = 0;
  for (int k = 0; k < static_cast<int>(t.zones.size()); ++k)
    for (int v = 0; v < t.zones[k].model->num_vertices(); ++v)
      err = std::max(err, (sol.zones[k].displacements.col(v) - ref.u.col(t.node_map[k][v])).norm());
  return err / max_norm(ref.u);
}

}  // namespace deformable_gf::test
