// Contact stiffness K_S (thesis 4.1) against the CMA solver, fresh direct FEM solves
// and the closed form of eq. 4.13.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <Eigen/Eigenvalues>
#include <random>

#include "deformable_gf/capacitance/principal_inverse.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/haptics/contact_stiffness.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

std::vector<int> top_free(const GFModel& m, int count) {
  std::vector<int> ids(m.free.begin(), m.free.end());
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  ids.resize(count);
  return ids;
}

// Free vertices with the largest value of direction . x, skipping `taken`.
std::vector<int> extreme_free(const GFModel& m, const Eigen::Vector3d& dir, int count, const std::vector<int>& taken) {
  std::vector<int> ids;
  for (int v : m.free)
    if (std::find(taken.begin(), taken.end(), v) == taken.end()) ids.push_back(v);
  std::sort(ids.begin(), ids.end(),
            [&](int a, int b) { return dir.dot(m.mesh.vertices.col(a)) > dir.dot(m.mesh.vertices.col(b)); });
  ids.resize(count);
  return ids;
}

Eigen::Matrix3Xd random_displacements(size_t s, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01;
  Eigen::Matrix3Xd u(3, s);
  for (Eigen::Index i = 0; i < u.size(); ++i) u.data()[i] = 1e-3 * n01(rng);
  return u;
}


Eigen::VectorXd stacked(const Eigen::Matrix3Xd& u) { return Eigen::Map<const Eigen::VectorXd>(u.data(), u.size()); }

}  // namespace

TEST(HapticContactStiffness, TimesDisplacementIsTheCmaAndTheDirectFemForce) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const double G = 2.5e4;
  for (int s : {1, 10, 40}) {
    const std::vector<int> S = top_free(*f.model, s);
    const Eigen::Matrix3Xd uS = random_displacements(S.size(), 11 + s);
    const Eigen::MatrixXd K = contact_stiffness(*f.model, G, S);
    ASSERT_EQ(K.rows(), 3);
    ASSERT_EQ(K.cols(), 3 * s);
    const Eigen::Vector3d force = K * stacked(uS);
    CapacitanceSolver cma(f.model, G);
    cma.set_constraints(S);
    const Eigen::Vector3d f_cma = cma.solve(uS).force;
    const Eigen::Vector3d f_fem = test::direct_solve(f, G, S, uS).force;
    EXPECT_LT((force - f_cma).norm(), 1e-8 * f_cma.norm()) << "s = " << s;
    EXPECT_LT((force - f_fem).norm(), 1e-8 * f_fem.norm()) << "s = " << s;
  }
}

TEST(HapticContactStiffness, SingleVertexIsTheClosedForm) {
  // s = 1: C = -Xi_kk, f = a_k p_k = a_k Xi_kk^-1 u_k = -a_k C^-1 u_k (eq. 4.13), SI: x G L.
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 3e4;
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (int j : {0, 7, static_cast<int>(m.free.size()) - 1}) {
    const int v = m.free[j];
    const Eigen::Matrix3d closed = G * m.length_scale_m * m.areas(v) * xi.block<3, 3>(3 * j, 3 * j).inverse();
    const Eigen::MatrixXd K = contact_stiffness(m, G, {v});
    EXPECT_LT((K - closed).norm(), 1e-12 * closed.norm()) << "vertex " << v;
  }
}

TEST(HapticContactStiffness, GeneralPathEqualsReciprocalPath) {
  // The LU path (BEM or measured GFs) and the Cholesky path (FEM) must agree on FEM GFs.
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  GFModel general = *f.model;
  general.provenance.method = "bem";
  general.reciprocal_gf = false;
  ASSERT_FALSE(general.reciprocal());
  const std::vector<int> S = top_free(*f.model, 12);
  const Eigen::MatrixXd a = contact_stiffness(*f.model, 1e4, S), b = contact_stiffness(general, 1e4, S);
  EXPECT_LT((a - b).norm(), 1e-9 * a.norm());
}

TEST(HapticContactStiffness, PatchBlocksSumToTheCombinedStiffnessAndGiveEachPatchItsForce) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 1.5e4;
  std::vector<std::vector<int>> patches;
  std::vector<int> taken;
  for (const Eigen::Vector3d& dir : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0.2, 0)}) {
    patches.push_back(extreme_free(m, dir, 6, taken));
    taken.insert(taken.end(), patches.back().begin(), patches.back().end());
  }
  const std::vector<int>& S = taken;  // union, in patch order
  const Eigen::MatrixXd KS = contact_stiffness(m, G, S);
  const auto blocks = patch_stiffness_blocks(m, G, patches);
  ASSERT_EQ(blocks.size(), 3u);
  // Sum over i of the blocks (i, j) is the column block j of the combined K_S.
  Eigen::Index col = 0;
  for (size_t j = 0; j < 3; ++j) {
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(3, 3 * patches[j].size());
    for (size_t i = 0; i < 3; ++i) {
      ASSERT_EQ(blocks[i][j].cols(), sum.cols());
      sum += blocks[i][j];
    }
    const Eigen::MatrixXd expected = KS.middleCols(col, sum.cols());
    EXPECT_LT((sum - expected).norm(), 1e-10 * expected.norm()) << "patch " << j;
    col += sum.cols();
  }
  // Force on each patch = sum of its CMA nodal forces.
  const Eigen::Matrix3Xd uS = random_displacements(S.size(), 5);
  CapacitanceSolver cma(f.model, G);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(uS);
  for (size_t i = 0, k = 0; i < 3; ++i) {
    Eigen::Vector3d fi = Eigen::Vector3d::Zero(), expected = Eigen::Vector3d::Zero();
    for (size_t j = 0, c = 0; j < 3; ++j) {
      fi += blocks[i][j] * stacked(uS.middleCols(c, patches[j].size()));
      c += patches[j].size();
    }
    for (size_t q = 0; q < patches[i].size(); ++q) expected += sol.nodal_forces.col(k++);
    EXPECT_LT((fi - expected).norm(), 1e-8 * expected.norm()) << "patch " << i;
  }
  // Rigid patch translations: blocks of 3x3 that sum to K_S (1 (x) I_3); symmetric
  // (Maxwell-Betti, FEM) and positive definite (positive work, eq. 4.26).
  const Eigen::MatrixXd KT = patch_translation_stiffness(m, G, patches);
  ASSERT_EQ(KT.rows(), 9);
  Eigen::Matrix3d total = Eigen::Matrix3d::Zero(), expected = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) total += KT.block<3, 3>(3 * i, 3 * j);
  for (size_t k = 0; k < S.size(); ++k) expected += KS.middleCols<3>(3 * k);
  EXPECT_LT((total - expected).norm(), 1e-10 * expected.norm());
  EXPECT_LT((KT - KT.transpose()).norm(), 1e-8 * KT.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (KT + KT.transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

TEST(HapticContactStiffness, BadInputIsRefusedWithItsName) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const int a = m.free[0], b = m.free[1];
  expect_msg([&] { contact_stiffness(m, 1e4, {a, m.fixed[0]}); }, "fixed by the support");
  expect_msg([&] { contact_stiffness(m, 1e4, {a, 100000}); }, "out of range");
  expect_msg([&] { contact_stiffness(m, 1e4, {a, a}); }, "more than once");
  expect_msg([&] { contact_stiffness(m, 1e4, {}); }, "empty");
  expect_msg([&] { contact_stiffness(m, 0.0, {a}); }, "shear modulus");
  expect_msg([&] { contact_stiffness(m, std::nan(""), {a}); }, "shear modulus");
  expect_msg([&] { patch_stiffness_blocks(m, 1e4, {{a}, {b, a}}); }, "more than once");
  expect_msg([&] { patch_stiffness_blocks(m, 1e4, {{a}, {}}); }, "patch 1 is empty");
  expect_msg([&] { patch_translation_stiffness(m, 1e4, {}); }, "no contact patches");
  // A singular capacitance matrix is named as such.
  GFModel zero = m;
  zero.xi_pp = GFMatrix(Eigen::MatrixXd::Zero(m.xi_pp.rows(), m.xi_pp.cols()), GFPrecision::Float64);
  EXPECT_THROW(contact_stiffness(zero, 1e4, {a}), SingularCapacitanceError);
}
