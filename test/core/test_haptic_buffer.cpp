// Rigid-translation stiffness of tool patches and the haptic buffer model, checked
// against fresh CMA solves with the translated displacements (linear elastostatics:
// the linearisation must be exact while the active set stays the same).
#include <gtest/gtest.h>

#include "deformable_gf/contact/haptic_buffer.h"
#include "fixtures.h"

using namespace deformable_gf;

namespace {
// Two patches of top vertices, split by the sign of x.
void two_patches(const GFModel& m, std::vector<int>& S, std::vector<int>& group) {
  for (int v : test::top_vertices(m, 10)) {
    S.push_back(v);
    group.push_back(m.mesh.vertices(0, v) < 0 ? 0 : 1);
  }
}
Eigen::Vector3d group_force(const ContactSolution& s, const std::vector<int>& group, int g) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < group.size(); ++i)
    if (group[i] == g) f += s.nodal_forces.col(i);
  return f;
}
}  // namespace

TEST(TranslationStiffness, EqualsForceDifferencesOfFreshSolvesSticking) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  CapacitanceSolver cma(f.model, 2e4);
  std::vector<int> S, group;
  two_patches(*f.model, S, group);
  ASSERT_TRUE(std::count(group.begin(), group.end(), 0) > 0 && std::count(group.begin(), group.end(), 1) > 0);
  cma.set_constraints(S);
  const Eigen::MatrixXd K = cma.translation_stiffness(group, 2);
  Eigen::Matrix3Xd u0 = Eigen::Matrix3Xd::Zero(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) u0(2, i) = -1e-4 * (1 + 0.1 * i);
  const ContactSolution s0 = cma.solve(u0);
  for (int g = 0; g < 2; ++g)
    for (int c = 0; c < 3; ++c) {
      Eigen::Matrix3Xd u = u0;
      for (size_t i = 0; i < S.size(); ++i) if (group[i] == g) u(c, i) += 1e-5;
      const ContactSolution s1 = cma.solve(u);
      for (int t = 0; t < 2; ++t) {
        const Eigen::Vector3d df = (group_force(s1, group, t) - group_force(s0, group, t)) / 1e-5;
        EXPECT_LT((K.block<3, 1>(3 * t, 3 * g + c) - df).norm(), 1e-6 * K.norm()) << t << g << c;
      }
    }
  EXPECT_THROW(cma.translation_stiffness({0}, 2), std::invalid_argument);
  std::vector<int> bad = group;
  bad[0] = 5;
  EXPECT_THROW(cma.translation_stiffness(bad, 2), std::invalid_argument);
}

TEST(TranslationStiffness, NormalOnlyConstraintsMoveAlongTheirNormals) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  CapacitanceSolver cma(f.model, 2e4);
  std::vector<int> S, group;
  two_patches(m, S, group);
  Eigen::Matrix3Xd n(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) n.col(i) = Eigen::Vector3d(0.1 * i, -0.2, 1).normalized();
  cma.set_constraints({}, S, n);
  const Eigen::MatrixXd K = cma.translation_stiffness(group, 2);
  Eigen::VectorXd d0 = Eigen::VectorXd::Constant(S.size(), -1e-4);
  const ContactSolution s0 = cma.solve(Eigen::Matrix3Xd(3, 0), d0, {}, Eigen::Matrix3Xd(3, 0));
  const Eigen::Vector3d delta(2e-6, -1e-6, 3e-6);
  Eigen::VectorXd d1 = d0;
  for (size_t i = 0; i < S.size(); ++i) if (group[i] == 1) d1(i) += n.col(i).dot(delta);
  const ContactSolution s1 = cma.solve(Eigen::Matrix3Xd(3, 0), d1, {}, Eigen::Matrix3Xd(3, 0));
  for (int t = 0; t < 2; ++t) {
    const Eigen::Vector3d df = group_force(s1, group, t) - group_force(s0, group, t);
    EXPECT_LT((K.block<3, 3>(3 * t, 3) * delta - df).norm(), 1e-8 * df.norm() + 1e-15) << t;
  }
}

TEST(HapticBuffer, RendersTheExactForceOfATranslatedStickingTool) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.015;
  Eigen::Isometry3d T;
  RigidTool ball = test::ball_on_top(m, r, 0.002, 0.001, 0.0, T);
  CapacitanceSolver cma(f.model, 1e4);
  ContactOptions opt;
  opt.mode = ContactMode::Sticking;
  opt.max_passes = 20;
  const ContactResult res = solve_unilateral_contact(cma, {ball}, opt);
  ASSERT_GT(res.vertices.size(), 2u);
  const HapticBuffer b = make_haptic_buffer(cma, res, {ball});
  ASSERT_EQ(b.num_tools, 1);
  // at the solve pose: the contact result's force, in the object frame
  Eigen::Vector3d p = T.translation(), F, tau;
  render_haptic_buffer(b, &p, &F, &tau);
  const Eigen::Vector3d F_exact = -res.solution.force;
  EXPECT_LT((F - F_exact).norm(), 1e-9 * F_exact.norm());
  EXPECT_LT((tau - T.linear() * res.tool_torque[0]).norm(), 1e-9 * (F_exact.norm() * r + 1e-12));
  // translated by delta: equals a fresh solve with every stuck vertex moved by delta
  const Eigen::Vector3d delta(3e-4, -2e-4, -5e-4);
  p = T.translation() + delta;
  render_haptic_buffer(b, &p, &F, &tau);
  Eigen::Matrix3Xd u(3, res.vertices.size());
  const Eigen::Matrix3Xd normals = vertex_normals(m.mesh);
  for (size_t i = 0; i < res.vertices.size(); ++i) {
    const int v = res.vertices[i];
    // held at its gap along the rest normal, where it touched tangentially
    u.col(i) = res.gaps[i] * normals.col(v) + res.stuck_tangential[i] + delta;
  }
  CapacitanceSolver fresh(f.model, 1e4);
  fresh.set_constraints(res.vertices);
  const ContactSolution moved = fresh.solve(u);
  EXPECT_LT((F + moved.force).norm(), 1e-8 * moved.force.norm());
  // torque about the moved origin, from the fresh solve
  Eigen::Vector3d tau_exact = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < res.vertices.size(); ++i)
    tau_exact += (L * m.mesh.vertices.col(res.vertices[i]) - p).cross(-moved.nodal_forces.col(i));
  EXPECT_LT((tau - tau_exact).norm(), 1e-8 * tau_exact.norm() + 1e-12);
  // pulled away: unilateral, no adhesive force
  p = T.translation() + Eigen::Vector3d(0, 0, 0.01);
  render_haptic_buffer(b, &p, &F, &tau);
  EXPECT_EQ(F.norm(), 0.0);
  // clamp: every block's spectral norm bounded by k_max
  const HapticBuffer c = make_haptic_buffer(cma, res, {ball}, 10.0);
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(c.K[0]);
  EXPECT_LE(svd.singularValues()(0), 10.0 * (1 + 1e-12));
  EXPECT_THROW(make_haptic_buffer(cma, res, {ball}, -1.0), std::invalid_argument);
}
