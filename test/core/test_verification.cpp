// Verification of both precompute backends against analytic elasticity (uniaxial bar,
// Boussinesq) and against each other (Xi_pp RMS, eq. 7.1; reciprocity; convergence).
// All problems are built with unit largest extent, so the nondimensional surface the
// backends use is the given one, and G = 1.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include <Eigen/Geometry>
#include <Eigen/QR>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

// Surface displacements (3 x n, G = 1) of the RBVP "fixed held, nodal forces f".
Eigen::Matrix3Xd fem_solve_forces(const TriangleMesh& s, const std::vector<int>& fixed, double nu,
                                  const Eigen::Matrix3Xd& f) {
  const FemSetup setup = prepare_fem(s, nu, {});
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols());
  forces.leftCols(s.num_vertices()) = f;
  const Eigen::Matrix3Xd u =
      solve_dirichlet(setup.K, fixed, Eigen::Matrix3Xd::Zero(3, fixed.size()), forces);
  return u.leftCols(s.num_vertices());
}

// ... for nodal tractions p, as nodal forces a_j p_j (eq. 2.5).
Eigen::Matrix3Xd fem_solve(const TriangleMesh& s, const std::vector<int>& fixed, double nu,
                           const Eigen::Matrix3Xd& p) {
  return fem_solve_forces(s, fixed, nu, p * vertex_areas(s).asDiagonal());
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

namespace {

// Least-squares fit u_z = c0 + c1 / r over the top-face vertices with r in [r0, r1] from
// the load point: returns c1 (the Boussinesq coefficient; c0 absorbs the finite depth).
double one_over_r_coefficient(const TriangleMesh& s, const Eigen::Matrix3Xd& u, const Eigen::Vector3d& c,
                              double r0, double r1) {
  std::vector<double> inv_r, uz;
  for (int v = 0; v < s.num_vertices(); ++v) {
    const Eigen::Vector3d d = s.vertices.col(v) - c;
    if (std::abs(d.z()) > 1e-9 || d.norm() < r0 || d.norm() > r1) continue;
    inv_r.push_back(1.0 / d.norm());
    uz.push_back(u(2, v));
  }
  Eigen::MatrixXd A(inv_r.size(), 2);
  Eigen::VectorXd b(inv_r.size());
  for (size_t i = 0; i < inv_r.size(); ++i) A(i, 0) = 1, A(i, 1) = inv_r[i], b(i) = uz[i];
  return A.colPivHouseholderQr().solve(b)(1);
}

}  // namespace

// Point load P on a block [0,1]^2 x [0, 1/2] held at its bottom: away from the load and
// from the sides the surface deflection follows Boussinesq, u_z = -(1 - nu) P / (2 pi G r).
// The 1/r coefficient is fitted over r in [0.12, 0.32] (2 to 5 cells from the load, 0.18
// from the sides) with a free constant for the finite depth.
TEST(Verification, BoussinesqFarField) {
  const double nu = 0.3, P = 1e-3;
  const TriangleMesh s = box_surface({1, 1, 0.5}, {16, 16, 8});
  const auto fixed = where(s, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; });
  const Eigen::Vector3d c(0.5, 0.5, 0.5);
  const auto load = where(s, [&](const Eigen::Vector3d& x) { return (x - c).norm() < 1e-9; });
  ASSERT_EQ(load.size(), 1u);
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, s.num_vertices());
  p(2, load[0]) = -P / vertex_areas(s)(load[0]);  // resultant -P e_z
  const double exact = -(1 - nu) * P / (2 * M_PI);
  for (int method = 0; method < 2; ++method) {
    const Eigen::Matrix3Xd u = method == 0 ? fem_solve(s, fixed, nu, p) : bem_solve(s, fixed, nu, p);
    const double c1 = one_over_r_coefficient(s, u, c, 0.12, 0.32);
    std::printf("[ Boussinesq %s ] fitted 1/r coefficient / exact %.4f\n", method ? "BEM" : "FEM", c1 / exact);
    EXPECT_NEAR(c1 / exact, 1.0, 0.15) << (method ? "BEM" : "FEM");
  }
}

// Uniform pressure q on the centre patch [1/4, 3/4]^2 of the same block's top face, as
// consistent nodal forces (q A_t / 3 to each corner of every patch triangle: exact for
// linear elements). The compliance u . f / |F|^2 converges as the nested surface grids
// 4, 8, 16 cells refine (slowly, O(h^1.3): the load edge is a stress singularity).
TEST(Verification, FemConvergesAtALoadedPatch) {
  const double nu = 0.3, q = 1e-3;
  std::vector<double> c;
  for (int n : {4, 8, 16}) {
    const TriangleMesh s = box_surface({1, 1, 0.5}, {n, n, n / 2});
    const auto fixed = where(s, [](const Eigen::Vector3d& x) { return x.z() < 1e-9; });
    Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, s.num_vertices());
    double force = 0;
    for (int t = 0; t < s.num_faces(); ++t) {
      Eigen::Matrix3d X;
      for (int k = 0; k < 3; ++k) X.col(k) = s.vertices.col(s.faces(k, t));
      const Eigen::Vector3d mid = X.rowwise().mean();
      if (mid.z() < 0.5 - 1e-9 || std::abs(mid.x() - 0.5) > 0.25 || std::abs(mid.y() - 0.5) > 0.25) continue;
      const double area = 0.5 * (X.col(1) - X.col(0)).cross(X.col(2) - X.col(0)).norm();
      for (int k = 0; k < 3; ++k) f(2, s.faces(k, t)) -= q * area / 3;
      force += q * area;
    }
    ASSERT_NEAR(force, q * 0.25, 1e-12);
    const Eigen::Matrix3Xd u = fem_solve_forces(s, fixed, nu, f);
    c.push_back((u.array() * f.array()).sum() / (force * force));
  }
  std::printf("[ FEM patch ] compliance %.5f %.5f %.5f\n", c[0], c[1], c[2]);
  // Displacement FEM is too stiff: the compliance grows towards its limit, and the
  // increments shrink at least by half per halving of h (measured ratio 0.40).
  EXPECT_LT(c[0], c[1]);
  EXPECT_LT(c[1], c[2]);
  EXPECT_LT(c[2] - c[1], 0.5 * (c[1] - c[0]));
}

namespace {

// Relative RMS ||Xi_hat - Xi||_F / ||Xi||_F (eq. 7.1) and the asymmetry of Xi D_a^-1.
double rms(const Eigen::MatrixXd& approx, const Eigen::MatrixXd& ref) { return (approx - ref).norm() / ref.norm(); }
double asymmetry(const GFModel& m) {
  Eigen::MatrixXd f = m.xi_pp.to_double();
  for (size_t j = 0; j < m.free.size(); ++j) f.middleCols<3>(3 * j) /= m.areas(m.free[j]);
  return (f - f.transpose()).norm() / f.norm();
}

}  // namespace

// FEM and BEM GFs of the same nodule RBVP agree better on the finer surface; FEM is
// exactly reciprocal, BEM (collocation) only approximately.
TEST(Verification, FemAndBemXiPpAgreeBetterUnderRefinement) {
  std::vector<double> err, asym;
  for (int levels : {2, 3}) {
    const auto& f = test::nodule_fixture(levels, GFPrecision::Float64);
    BemOptions opt;
    opt.precision = GFPrecision::Float64;
    const TriangleMesh mesh = nodule(levels).mesh;
    const GFModel bem = precompute_bem(mesh, nodule_fixed_vertices(mesh), 0.4, opt);
    ASSERT_EQ(bem.provenance.mesh_hash, f.model->provenance.mesh_hash);
    err.push_back(rms(bem.xi_pp.to_double(), f.model->xi_pp.to_double()));
    asym.push_back(asymmetry(bem));
    EXPECT_LT(asymmetry(*f.model), 1e-10);
    std::printf("[ FEM vs BEM ] nodule level %d (%d vertices): RMS %.4f, BEM asymmetry %.4f\n", levels,
                mesh.num_vertices(), err.back(), asym.back());
  }
  EXPECT_LT(err[1], err[0]);
  EXPECT_LT(err[1], 0.25);
  EXPECT_LT(asym[1], 0.1);
}

// Body force (eq. 2.19): BEM's response through the particular solution against FEM's
// consistent body loads on the same nodule, and the support carrying the weight.
TEST(Verification, BemBodyForceResponseMatchesFemAndCarriesTheWeight) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const TriangleMesh mesh = nodule(3).mesh;
  const GFModel bem = precompute_bem(mesh, nodule_fixed_vertices(mesh), 0.4, {});
  ASSERT_TRUE(bem.has_gravity());
  const double err = rms(bem.gravity_pp, f.model->gravity_pp);
  const double V = enclosed_volume(bem.mesh);
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d sum = V * Eigen::Vector3d::Unit(k);  // the unit body force's resultant
    for (size_t i = 0; i < bem.fixed.size(); ++i) sum += bem.areas(bem.fixed[i]) * bem.gravity_up.col(k).segment<3>(3 * i);
    worst = std::max(worst, sum.norm() / V);
  }
  std::printf("[ body force ] BEM vs FEM RMS %.4f, BEM support imbalance %.4f of the weight\n", err, worst);
  EXPECT_LT(err, 0.15);
  EXPECT_LT(worst, 0.05);
}
