// Verification of both precompute backends against analytic elasticity (uniaxial bar,
// Boussinesq) and against each other (Xi_pp RMS, eq. 7.1; reciprocity; convergence).
// All problems are built with unit largest extent, so the nondimensional surface the
// backends use is the given one, and G = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

// Surface displacements (3 x n, G = 1) of the RBVP "fixed held, nodal tractions p".
Eigen::Matrix3Xd fem_solve(const TriangleMesh& s, const std::vector<int>& fixed, double nu,
                           const Eigen::Matrix3Xd& p) {
  const FemSetup setup = prepare_fem(s, nu, {});
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols());
  for (int j = 0; j < s.num_vertices(); ++j) forces.col(j) = setup.areas(j) * p.col(j);  // eq. 2.5
  const Eigen::Matrix3Xd u =
      solve_dirichlet(setup.K, fixed, Eigen::Matrix3Xd::Zero(3, fixed.size()), forces);
  return u.leftCols(s.num_vertices());
}

Eigen::Matrix3Xd bem_solve(const TriangleMesh& s, const std::vector<int>& fixed, double nu,
                           const Eigen::Matrix3Xd& p) {
  Eigen::Matrix3Xd u = BemSolver(unit_surface(s, nullptr), fixed, nu).solve(p);
  for (int v : fixed) u.col(v).setZero();  // solve() returns the support tractions there
  return u;
}

std::vector<int> where(const TriangleMesh& s, const std::function<bool(const Eigen::Vector3d&)>& pred) {
  std::vector<int> ids;
  for (int v = 0; v < s.num_vertices(); ++v)
    if (pred(s.vertices.col(v))) ids.push_back(v);
  return ids;
}

double mean_of(const Eigen::Matrix3Xd& u, const std::vector<int>& ids, int axis) {
  double sum = 0;
  for (int v : ids) sum += u(axis, v);
  return sum / ids.size();
}

struct Uniaxial {
  double axial_strain, lateral_strain, sigma;  // measured strains, effective compressive stress
};

// Bar [0, w] x [0, w] x [0, 1] (w = 1/4), bottom face held, uniform pressure sigma on top.
// Fully held ends are not rollers, so the strain is measured in the middle (z in
// [1/3, 2/3], 1.33 widths from either end: Saint-Venant decay). The effective stress is
// the resultant over the cross-section: sum_top a_j sigma / w^2 (the top rim vertices
// carry area from the side faces too).
template <class Solve>
Uniaxial uniaxial(Solve&& solve, double nu) {
  const double w = 0.25;
  const TriangleMesh s = box_surface({w, w, 1.0}, {3, 3, 12});
  const auto fixed = where(s, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; });
  const auto top = where(s, [](const Eigen::Vector3d& x) { return x.z() > 1 - 1e-9; });
  const double sigma = 1e-3;
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, s.num_vertices());
  const Eigen::VectorXd a = vertex_areas(s);
  double force = 0;
  for (int v : top) p(2, v) = -sigma, force += a(v) * sigma;
  const Eigen::Matrix3Xd u = solve(s, fixed, nu, p);
  auto level = [&](double z) { return where(s, [&](const Eigen::Vector3d& x) { return std::abs(x.z() - z) < 1e-9; }); };
  const double z0 = 4.0 / 12, z1 = 8.0 / 12;
  Uniaxial r;
  r.sigma = force / (w * w);
  r.axial_strain = (mean_of(u, level(z1), 2) - mean_of(u, level(z0), 2)) / (z1 - z0);
  const auto mid = level(0.5);
  std::vector<int> xlo, xhi;
  for (int v : mid) {
    if (s.vertices(0, v) < 1e-9) xlo.push_back(v);
    if (s.vertices(0, v) > w - 1e-9) xhi.push_back(v);
  }
  r.lateral_strain = (mean_of(u, xhi, 0) - mean_of(u, xlo, 0)) / w;
  return r;
}

}  // namespace

TEST(Verification, UniaxialCompressionOfABar) {
  const double nu = 0.3, E = 2 * (1 + nu);  // G = 1
  for (int method = 0; method < 2; ++method) {
    const Uniaxial r = method == 0 ? uniaxial(fem_solve, nu) : uniaxial(bem_solve, nu);
    const double tol = method == 0 ? 0.02 : 0.05;  // FEM represents uniform strain exactly
    EXPECT_NEAR(r.axial_strain / (-r.sigma / E), 1.0, tol) << (method ? "BEM" : "FEM");
    EXPECT_NEAR(r.lateral_strain / (nu * r.sigma / E), 1.0, 2 * tol) << (method ? "BEM" : "FEM");
    std::printf("[ uniaxial %s ] axial strain / exact %.4f, lateral / exact %.4f\n", method ? "BEM" : "FEM",
                r.axial_strain / (-r.sigma / E), r.lateral_strain / (nu * r.sigma / E));
  }
}
