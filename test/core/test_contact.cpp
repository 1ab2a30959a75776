// Bullet-backed tools and node-based unilateral contact, checked with analytic
// geometry that does not go through Bullet.
#include <gtest/gtest.h>

#include <random>

#include "deformable_gf/contact/unilateral_contact.h"
#include "fixtures.h"

using namespace deformable_gf;

TEST(RigidTool, SignedDistancesMatchAnalyticGeometry) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> U(-0.1, 0.1);
  RigidTool s = RigidTool::sphere(0.03), b = RigidTool::box(Eigen::Vector3d(0.01, 0.02, 0.03));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << 0.01, -0.02, 0.05;
  T.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.set_pose(T);
  b.set_pose(T);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(U(rng), U(rng), 0.05 + U(rng));
    const double ds = (p - T.translation()).norm() - 0.03;
    const ToolQuery qs = s.query(p);
    EXPECT_NEAR(qs.signed_distance, ds, 1e-9);
    EXPECT_NEAR((qs.surface_point - T.translation()).norm(), 0.03, 1e-9);
    // box, outside points only (exterior distance in the box frame)
    const Eigen::Vector3d l = T.inverse() * p;
    const Eigen::Vector3d h(0.01, 0.02, 0.03);
    const Eigen::Vector3d out = (l.cwiseAbs() - h).cwiseMax(0.0);
    if (out.norm() > 1e-3) {
      EXPECT_NEAR(b.query(p).signed_distance, out.norm(), 1e-8);
    }
  }
  EXPECT_THROW(RigidTool::sphere(-1), std::invalid_argument);
  EXPECT_THROW(RigidTool::convex_hull(Eigen::Matrix3Xd::Zero(3, 2)), std::invalid_argument);
}

namespace {
// Independent of Bullet: signed distance to a sphere.
double sphere_distance(const Eigen::Vector3d& x, const Eigen::Vector3d& c, double r) { return (x - c).norm() - r; }
}  // namespace

TEST(UnilateralContact, SpherePressedOnTheNoduleIsConsistentInBothModes) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.015, depth = 0.002;
  const double z_top = L * m.mesh.vertices.row(2).maxCoeff();
  const Eigen::Vector3d c(0.002, -0.001, z_top + r - depth);
  RigidTool ball = RigidTool::sphere(r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c;
  ball.set_pose(T);
  for (ContactMode mode : {ContactMode::Frictionless, ContactMode::Sticking}) {
    CapacitanceSolver cma(f.model, 1e4);
    ContactOptions opt;
    opt.mode = mode;
    opt.max_passes = 20;
    const ContactResult res = solve_unilateral_contact(cma, {ball}, opt);
    ASSERT_GT(res.vertices.size(), 2u);
    EXPECT_TRUE(res.converged) << "passes " << res.passes;
    const Eigen::Matrix3Xd u = cma.displacements(res.solution);
    for (int v : m.free) {
      const Eigen::Vector3d x = L * m.mesh.vertices.col(v) + u.col(v);
      const bool constrained = std::count(res.vertices.begin(), res.vertices.end(), v) > 0;
      if (constrained && mode == ContactMode::Sticking) {
        EXPECT_NEAR(sphere_distance(x, c, r), 0.0, 1e-9) << v;  // held at its projection
      } else if (constrained) {
        // on the tangent plane at its projection w: a slide t off w lifts it by
        // sqrt(r^2 + t^2) - r <= t^2 / (2 r) off the sphere, never into it
        const Eigen::Vector3d w = c + r * (L * m.mesh.vertices.col(v) - c).normalized();
        const Eigen::Vector3d n = (w - c) / r;
        const double t = ((x - w) - (x - w).dot(n) * n).norm();
        EXPECT_NEAR((x - w).dot(n), 0.0, 1e-10) << v;
        EXPECT_GE(sphere_distance(x, c, r), -1e-10) << v;
        EXPECT_LE(sphere_distance(x, c, r), t * t / (2 * r) + 1e-10) << v;
      } else {
        EXPECT_GT(sphere_distance(x, c, r), -1e-6) << "free vertex " << v << " penetrates";
      }
    }
    for (size_t i = 0; i < res.vertices.size(); ++i) {
      const Eigen::Vector3d n = (L * m.mesh.vertices.col(res.vertices[i]) - c).normalized();
      EXPECT_GE(res.solution.nodal_forces.col(i).dot(n), -1e-12) << "tensile contact kept";
      if (mode == ContactMode::Frictionless) {  // zero tangential traction
        const Eigen::Vector3d p = res.solution.tractions.col(i);
        const Eigen::Vector3d nq = ball.query(L * m.mesh.vertices.col(res.vertices[i])).normal;
        EXPECT_LT((p - p.dot(nq) * nq).norm(), 1e-9 * p.norm() + 1e-12);
      }
    }
    EXPECT_LT(res.solution.force.z(), 0) << "the ball pushes the nodule down";
    EXPECT_LT((res.tool_force[0] + res.solution.force).norm(), 1e-12 * res.solution.force.norm());
  }
  // far away: nothing
  T.translation() << 0, 0, 1.0;
  ball.set_pose(T);
  CapacitanceSolver cma(f.model, 1e4);
  const ContactResult none = solve_unilateral_contact(cma, {ball}, ContactOptions{});
  EXPECT_TRUE(none.vertices.empty());
  EXPECT_EQ(none.solution.force.norm(), 0.0);
}

TEST(UnilateralContact, ObjectNormalsKeepTheCapacitanceWhenTheActiveSetIsUnchanged) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.015;
  Eigen::Isometry3d T;
  RigidTool ball = test::ball_on_top(m, r, 0.002, 0.0005, 0.0, T);
  CapacitanceSolver cma(f.model, 1e4);
  ContactOptions opt;
  opt.object_normals = true;
  opt.max_passes = 20;
  const ContactResult a = solve_unilateral_contact(cma, {ball}, opt);
  ASSERT_GT(a.vertices.size(), 2u);
  const auto before = cma.inverse_counters();
  T.translation().z() -= 2e-5;  // deeper by 20 um: same vertices, new displacements
  ball.set_pose(T);
  const ContactResult b = solve_unilateral_contact(cma, {ball}, opt, a.vertices);
  ASSERT_EQ(a.vertices, b.vertices);
  const auto after = cma.inverse_counters();
  EXPECT_EQ(before.refactorizations, after.refactorizations);
  EXPECT_EQ(before.additions, after.additions);
  EXPECT_EQ(before.deletions, after.deletions);
  EXPECT_GT(b.solution.force.norm(), a.solution.force.norm());
  // the constrained normal displacement of each vertex is the object normal's component
  // of its gap to the tool: checked on the deformed positions
  const Eigen::Matrix3Xd n = vertex_normals(m.mesh), u = cma.displacements(b.solution);
  for (int v : b.vertices) {
    const Eigen::Vector3d x = L * m.mesh.vertices.col(v);
    const Eigen::Vector3d gap = ball.query(x).surface_point - x;
    EXPECT_NEAR(n.col(v).dot(u.col(v)), n.col(v).dot(gap), 1e-9);
  }
}

TEST(UnilateralContact, OnlyAllowedVerticesAreConstrained) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double r = 0.02;
  Eigen::Isometry3d T;
  RigidTool ball = test::ball_on_top(m, r, 0.004, 0.0, 0.0, T);
  CapacitanceSolver cma(f.model, 1e4);
  ContactOptions opt;
  opt.max_passes = 20;
  const ContactResult all = solve_unilateral_contact(cma, {ball}, opt);
  opt.allowed.assign(m.num_vertices(), 0);
  for (size_t i = 0; i < all.vertices.size(); i += 2) opt.allowed[all.vertices[i]] = 1;
  const ContactResult some = solve_unilateral_contact(cma, {ball}, opt);
  ASSERT_FALSE(some.vertices.empty());
  EXPECT_LT(some.vertices.size(), all.vertices.size());
  for (int v : some.vertices) EXPECT_TRUE(opt.allowed[v]) << v;
  opt.allowed.resize(3);
  test::expect_msg([&] { solve_unilateral_contact(cma, {ball}, opt); }, "'allowed' has 3 entries");
}

TEST(VertexBroadphase, FindsExactlyTheFreeVerticesInABox) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const VertexBroadphase bp(m);
  EXPECT_EQ(bp.num_vertices(), m.num_vertices());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.03, 0.03);
  for (int k = 0; k < 50; ++k) {
    Eigen::Vector3d a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng));
    const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    const double margin = k % 2 ? 0.002 : 0.0;
    std::vector<int> got;
    bp.query(lo, hi, margin, got);
    std::sort(got.begin(), got.end());
    std::vector<int> want;  // brute force
    for (int v : m.free) {
      const Eigen::Vector3d x = m.length_scale_m * m.mesh.vertices.col(v);
      if ((x.array() >= lo.array() - margin).all() && (x.array() <= hi.array() + margin).all()) want.push_back(v);
    }
    EXPECT_EQ(got, want) << k;
  }
}
