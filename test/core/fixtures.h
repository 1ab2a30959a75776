// Models shared by the core tests, computed once per test binary.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <memory>

#include "deformable_gf/haptics/surface_stiffness.h"
#include "deformable_gf/contact/rigid_tool.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/linear_elasticity.h"

namespace deformable_gf::test {

struct FemFixture {
  std::shared_ptr<GFModel> model;
  FemSetup setup;
};

/// Nodule with `levels` Loop steps, bottom 15% fixed, nu = 0.4, given GF precision.
inline const FemFixture& nodule_fixture(int levels, GFPrecision precision) {
  static std::map<std::pair<int, int>, FemFixture> cache;
  auto key = std::make_pair(levels, static_cast<int>(precision));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const TriangleMesh mesh = nodule(levels).mesh;
  FemOptions opt;
  // direct_solve below holds vertices as nodal Dirichlet conditions and loads them with
  // lumped nodal forces: exactly the hat loads of linear tets (hat_traction_loads)
  opt.element = ElementOrder::Linear;
  opt.precision = precision;
  FemFixture f;
  f.model = std::make_shared<GFModel>(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, nullptr, &f.setup));
  return cache.emplace(key, std::move(f)).first->second;
}

/// The largest |sum of the support reactions + the applied hat resultant a_j e_k| / a_j
/// over the GF columns (force balance of each column's RBVP).
inline double worst_support_imbalance(const GFModel& m) {
  const Eigen::MatrixXd up = m.xi_up.to_double();
  double worst = 0;
  for (Eigen::Index c = 0; c < up.cols(); ++c) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < m.fixed.size(); ++i) sum += m.areas(m.fixed[i]) * up.col(c).segment<3>(3 * i);
    sum(c % 3) += m.areas(m.free[c / 3]);  // the applied nodal force a_j e_k
    worst = std::max(worst, sum.norm() / m.areas(m.free[c / 3]));
  }
  return worst;
}

struct DirectResult {
  Eigen::Matrix3Xd u;   // surface displacements [m]
  Eigen::Matrix3Xd pS;  // tractions at S [Pa]
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // contact force on the object [N]
};

// Direct sparse FEM solve of the BVP "fixed u = 0, S u = u_S, tractions elsewhere",
// in SI units for shear modulus G, from a fresh Cholesky factorisation.
inline DirectResult direct_solve(const test::FemFixture& f, double G, const std::vector<int>& S,
                          const Eigen::Matrix3Xd& uS, const std::vector<int>& T = {},
                          const Eigen::Matrix3Xd& pT = Eigen::Matrix3Xd()) {
  const GFModel& m = *f.model;
  const double L = m.length_scale_m;
  std::vector<int> dir = m.fixed;
  dir.insert(dir.end(), S.begin(), S.end());
  Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
  vals.rightCols(S.size()) = uS / L;
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  for (size_t i = 0; i < T.size(); ++i) forces.col(T[i]) = m.areas(T[i]) * pT.col(i) / G;
  Eigen::Matrix3Xd reactions;
  const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, dir, vals, forces, &reactions);
  DirectResult r;
  r.u = u.leftCols(m.num_vertices()) * L;
  r.pS.resize(3, S.size());
  for (size_t i = 0; i < S.size(); ++i)
    r.pS.col(i) = reactions.col(m.fixed.size() + i) / m.areas(S[i]) * G;
  r.force = reactions.rightCols(S.size()).rowwise().sum() * G * L * L;  // f = G L^2 f^
  return r;
}

/// The `count` free vertices with the largest z.
inline std::vector<int> top_vertices(const GFModel& m, int count) {
  std::vector<int> ids(m.free.begin(), m.free.end());
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  ids.resize(count);
  return ids;
}

/// A point-contact scene on the 2-level nodule (G = 10 kPa, mask radius 2 cm, k_rigid
/// 1e5 N/m): its top triangle and an edge neighbour.
struct TopTriangleScene {
  std::shared_ptr<const SurfaceStiffnessModel> sm;
  double L;
  int t0, t1;                   // top triangle and an edge neighbour, all corners free
  Eigen::Vector3d x0, n0;       // centroid of t0 [m], its outward normal
  Eigen::Vector3d tangent;      // unit, in the plane of t0
};

inline const TopTriangleScene& top_triangle_scene() {
  static TopTriangleScene s = [] {
    const auto& f = nodule_fixture(2, GFPrecision::Float64);
    const GFModel& m = *f.model;
    TopTriangleScene s;
    s.sm = std::make_shared<SurfaceStiffnessModel>(f.model, 1e4, 0.02, 1e5);
    s.L = m.length_scale_m;
    auto centroid = [&](int t) {
      return Eigen::Vector3d((m.mesh.vertices.col(m.mesh.faces(0, t)) + m.mesh.vertices.col(m.mesh.faces(1, t)) +
                              m.mesh.vertices.col(m.mesh.faces(2, t))) / 3.0);
    };
    s.t0 = 0;
    for (int t = 1; t < m.mesh.num_faces(); ++t)
      if (centroid(t).z() > centroid(s.t0).z()) s.t0 = t;
    s.t1 = -1;
    for (int t = 0; t < m.mesh.num_faces() && s.t1 < 0; ++t) {
      int shared = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) shared += m.mesh.faces(a, t) == m.mesh.faces(b, s.t0);
      if (t != s.t0 && shared == 2) s.t1 = t;
    }
    s.x0 = centroid(s.t0) * s.L;
    s.n0 = face_normal(m.mesh, s.t0);
    s.tangent = (m.mesh.vertices.col(m.mesh.faces(1, s.t0)) - m.mesh.vertices.col(m.mesh.faces(0, s.t0))).normalized();
    return s;
  }();
  return s;
}

/// A ball of radius r whose lowest point is `depth` below the top of the model, its centre
/// offset (dx, dy) from the vertical axis [m]; `T` receives its pose.
inline RigidTool ball_on_top(const GFModel& m, double r, double depth, double dx, double dy, Eigen::Isometry3d& T) {
  const double z_top = m.length_scale_m * m.mesh.vertices.row(2).maxCoeff();
  RigidTool ball = RigidTool::sphere(r);
  T = Eigen::Isometry3d::Identity();
  T.translation() << dx, dy, z_top + r - depth;
  ball.set_pose(T);
  return ball;
}

/// Expects `call()` to throw std::invalid_argument whose message contains `what`.
template <class Call>
void expect_msg(Call&& call, const std::string& what) {
  try {
    call();
    FAIL() << "accepted " << what;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

}  // namespace deformable_gf::test
