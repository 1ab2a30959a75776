// Mixed conditions (thesis 2.1.3): displacement prescribed along a vertex's normal
// only, zero tangential traction (frictionless contact), against a direct FEM solve
// in rotated nodal frames, and through updating and caching.
#include <gtest/gtest.h>

#include <Eigen/CholmodSupport>
#include <random>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/haptics/contact_stiffness.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {

// Orthonormal frame whose first column is n.
Eigen::Matrix3d frame(const Eigen::Vector3d& n) {
  Eigen::Matrix3d R;
  R.col(0) = n.normalized();
  R.col(1) = R.col(0).unitOrthogonal();
  R.col(2) = R.col(0).cross(R.col(1));
  return R;
}

struct Problem {
  std::vector<int> S, Sn;
  Eigen::Matrix3Xd uS, normals;
  Eigen::VectorXd un;
};

Problem make_problem(const GFModel& m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Problem p;
  const std::vector<int> top = test::top_vertices(m, 16);
  p.S.assign(top.begin(), top.begin() + 3);
  p.Sn.assign(top.begin() + 3, top.end());
  p.uS.resize(3, p.S.size());
  for (Eigen::Index i = 0; i < p.uS.size(); ++i) p.uS.data()[i] = 1e-3 * g(rng);
  const Eigen::Matrix3Xd nrm = vertex_normals(m.mesh);
  p.normals.resize(3, p.Sn.size());
  p.un.resize(p.Sn.size());
  for (size_t i = 0; i < p.Sn.size(); ++i) {
    const double v = p.Sn[i];  // tilted by a fixed amount per vertex: any direction works
    p.normals.col(i) = nrm.col(p.Sn[i]) + 0.3 * Eigen::Vector3d(std::sin(v), std::cos(v), std::sin(2 * v));
    p.un(i) = -1e-3 * (1 + 0.2 * g(rng));
  }
  return p;
}

}  // namespace

TEST(MixedConditions, NormalOnlyConstraintsEqualADirectSolveInRotatedFrames) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 2e4, L = m.length_scale_m;
  const Problem p = make_problem(m, 11);
  CapacitanceSolver cma(f.model, G);
  cma.set_constraints(p.S, p.Sn, p.normals);
  const ContactSolution sol = cma.solve(p.uS, p.un, {}, Eigen::Matrix3Xd(3, 0));

  // Direct: u = T u', K' = T^T K T, with T rotating each normal vertex's DOFs so that
  // local DOF 0 is along n; prescribe fixed (0), S (u_S), and local DOF 0 of S_n (u_n).
  const int N = static_cast<int>(f.setup.tets.nodes.cols());
  std::vector<Eigen::Triplet<double>> tt;
  std::vector<Eigen::Matrix3d> R(N, Eigen::Matrix3d::Identity());
  for (size_t i = 0; i < p.Sn.size(); ++i) R[p.Sn[i]] = frame(p.normals.col(i));
  for (int v = 0; v < N; ++v)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (R[v](a, b) != 0) tt.emplace_back(3 * v + a, 3 * v + b, R[v](a, b));
  Eigen::SparseMatrix<double> T(3 * N, 3 * N);
  T.setFromTriplets(tt.begin(), tt.end());
  const Eigen::SparseMatrix<double> Kp = Eigen::SparseMatrix<double>(T.transpose() * f.setup.K * T);
  Eigen::VectorXd up = Eigen::VectorXd::Zero(3 * N);
  std::vector<char> known(3 * N, 0);
  for (int v : m.fixed) for (int a = 0; a < 3; ++a) known[3 * v + a] = 1;
  for (size_t i = 0; i < p.S.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      known[3 * p.S[i] + a] = 1;
      up(3 * p.S[i] + a) = p.uS(a, i) / L;
    }
  for (size_t i = 0; i < p.Sn.size(); ++i) {
    known[3 * p.Sn[i]] = 1;
    up(3 * p.Sn[i]) = p.un(i) / L;
  }
  std::vector<int> fi(3 * N, -1), free_dofs;
  for (int d = 0; d < 3 * N; ++d)
    if (!known[d]) {
      fi[d] = static_cast<int>(free_dofs.size());
      free_dofs.push_back(d);
    }
  std::vector<Eigen::Triplet<double>> tf;
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(free_dofs.size());
  for (int c = 0; c < Kp.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(Kp, c); it; ++it) {
      if (fi[it.row()] < 0) continue;
      if (fi[it.col()] >= 0) tf.emplace_back(fi[it.row()], fi[it.col()], it.value());
      else rhs(fi[it.row()]) -= it.value() * up(it.col());
    }
  Eigen::SparseMatrix<double> Kff(free_dofs.size(), free_dofs.size());
  Kff.setFromTriplets(tf.begin(), tf.end());
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>> chol(Kff);
  ASSERT_EQ(chol.info(), Eigen::Success);
  const Eigen::VectorXd uf = chol.solve(rhs);
  for (size_t i = 0; i < free_dofs.size(); ++i) up(free_dofs[i]) = uf(i);
  const Eigen::VectorXd u = T * up, reaction = Kp * up;
  Eigen::Matrix3Xd u_direct(3, m.num_vertices());
  for (int v = 0; v < m.num_vertices(); ++v) u_direct.col(v) = u.segment<3>(3 * v) * L;

  const Eigen::Matrix3Xd u_cma = cma.displacements(sol);
  EXPECT_LT((u_cma - u_direct).norm(), 1e-8 * u_direct.norm());
  for (size_t i = 0; i < p.Sn.size(); ++i) {
    const Eigen::Vector3d n = p.normals.col(i).normalized();
    EXPECT_NEAR(n.dot(u_cma.col(p.Sn[i])), p.un(i), 1e-10) << "normal constraint";
    // normal traction from the rotated reaction; tangential traction zero
    const Eigen::Vector3d expect = reaction(3 * p.Sn[i]) / m.areas(p.Sn[i]) * G * n;
    EXPECT_LT((sol.tractions.col(p.S.size() + i) - expect).norm(), 1e-8 * expect.norm() + 1e-12);
  }
  for (size_t i = 0; i < p.S.size(); ++i) {
    const Eigen::Vector3d expect = reaction.segment<3>(3 * p.S[i]) / m.areas(p.S[i]) * G;
    EXPECT_LT((sol.tractions.col(i) - expect).norm(), 1e-8 * expect.norm());
  }
  EXPECT_EQ(sol.constrained.size(), p.S.size() + p.Sn.size());
}

TEST(MixedConditions, UpdatingAndCachingWithChangingNormalsEqualFreshSolves) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  CapacitanceSolver cma(f.model, 1e4);
  for (int step = 0; step < 80; ++step) {  // (s, s_n) repeat with period 36: cache hits
    Problem p = make_problem(*f.model, 100 + step % 36);
    p.S.resize(step % 4);
    p.uS.conservativeResize(3, p.S.size());
    const size_t keep = 4 + step % 9;
    p.Sn.resize(keep);
    p.normals.conservativeResize(3, keep);
    p.un.conservativeResize(keep);
    if (step >= 40 && step < 45) p.normals.col(0) += Eigen::Vector3d(0.2, -0.1, 0.05);  // a normal turns: a new constraint
    cma.set_constraints(p.S, p.Sn, p.normals);
    CapacitanceSolver fresh(f.model, 1e4);
    fresh.set_constraints(p.S, p.Sn, p.normals);
    const ContactSolution a = cma.solve(p.uS, p.un, {}, Eigen::Matrix3Xd(3, 0));
    const ContactSolution b = fresh.solve(p.uS, p.un, {}, Eigen::Matrix3Xd(3, 0));
    ASSERT_LT((a.tractions - b.tractions).norm(), 1e-9 * b.tractions.norm()) << "step " << step;
  }
  EXPECT_GT(cma.inverse_cache()->counters().hits + cma.inverse_cache()->counters().near_hits, 0);
  EXPECT_GT(cma.inverse_counters().additions + cma.inverse_counters().deletions, 5);
  // bad input
  test::expect_msg([&] { cma.set_constraints({}, {f.model->free[0]}, Eigen::Matrix3Xd::Zero(3, 1)); }, "is zero");
  test::expect_msg([&] { cma.set_constraints({f.model->free[0]}, {f.model->free[0]}, Eigen::Matrix3Xd::Ones(3, 1)); },
                   "more than once");
  test::expect_msg([&] { cma.set_constraints({}, {f.model->fixed[0]}, Eigen::Matrix3Xd::Ones(3, 1)); }, "fixed");
}

TEST(MixedConditions, ContactStiffnessFromTheExplicitInverse) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const Problem p = make_problem(*f.model, 5);
  CapacitanceSolver cma(f.model, 3e4);
  cma.set_constraints(p.S, p.Sn, p.normals);
  const Eigen::MatrixXd K = cma.contact_stiffness();
  ASSERT_EQ(K.cols(), static_cast<Eigen::Index>(3 * p.S.size() + p.Sn.size()));
  Eigen::VectorXd values(K.cols());
  values << Eigen::Map<const Eigen::VectorXd>(p.uS.data(), p.uS.size()), p.un;
  const Eigen::Vector3d force = cma.solve(p.uS, p.un, {}, Eigen::Matrix3Xd(3, 0)).force;
  EXPECT_LT((K * values - force).norm(), 1e-10 * force.norm());
  // whole-vertex constraints only: the haptics module's fresh K_S (eq. 4.11)
  cma.set_constraints(p.S);
  const Eigen::MatrixXd Ks = contact_stiffness(*f.model, 3e4, p.S);
  EXPECT_LT((cma.contact_stiffness() - Ks).norm(), 1e-9 * Ks.norm());
}
