// Bullet-backed tools and node-based unilateral contact, checked with analytic
// geometry that does not go through Bullet.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "fixtures.h"
#include "sphere_geometry.h"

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
using test::sphere_distance;
using test::sphere_gap;

// The normal compliance of frictionless contact without the CMA: straight from the GF
// matrix (eq. 2.16, u_i = L sum_j Xi_ij f_j / (G L^2 a_j)) along the vertices' normals.
// M[a][b] = normal displacement of cand[a] per unit normal push at cand[b] [m/N].
Eigen::MatrixXd normal_compliance(const GFModel& m, double G, const std::vector<int>& cand, const Eigen::Matrix3Xd& n) {
  const Eigen::MatrixXd Xi = m.xi_pp.to_double();
  const double L = m.length_scale_m;
  const int k = static_cast<int>(cand.size());
  Eigen::MatrixXd M(k, k);
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) {
      const int i = m.free_index()[cand[a]], j = m.free_index()[cand[b]];
      M(a, b) = n.col(a).dot(Xi.block<3, 3>(3 * i, 3 * j) * n.col(b)) / (G * L * m.areas(cand[b]));
    }
  return M;
}
}  // namespace

TEST(UnilateralContact, SpherePressedOnTheNoduleMeetsTheComplementarityConditionsInBothModes) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.015, depth = 0.002;
  const double z_top = L * m.mesh.vertices.row(2).maxCoeff();
  const Eigen::Vector3d c(0.002, -0.001, z_top + r - depth);
  RigidTool ball = RigidTool::sphere(r);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c;
  ball.set_pose(T);
  const Eigen::Matrix3Xd normals = vertex_normals(m.mesh);
  for (ContactMode mode : {ContactMode::Frictionless, ContactMode::Sticking}) {
    CapacitanceSolver cma(f.model, 1e4);
    ContactOptions opt;
    opt.mode = mode;
    const ContactResult res = solve_unilateral_contact(cma, {ball}, opt);
    ASSERT_GT(res.vertices.size(), 2u);
    EXPECT_TRUE(res.converged) << "passes " << res.passes;
    EXPECT_EQ(res.infeasible, 0);
    const Eigen::Matrix3Xd u = cma.displacements(res.solution);
    for (int v : m.free) {
      const Eigen::Vector3d x = L * m.mesh.vertices.col(v), n = normals.col(v);
      const double g = sphere_gap(x, n, c, r);
      const auto it = std::find(res.vertices.begin(), res.vertices.end(), v);
      if (it != res.vertices.end()) {
        const size_t i = it - res.vertices.begin();
        EXPECT_NEAR(res.gaps[i], g, 1e-9) << v;  // Bullet's gap equals the analytic one
        if (!res.sliding[i]) {  // stuck: at its gap along n, plus where it touched tangentially
          EXPECT_NEAR(n.dot(res.stuck_tangential[i]), 0, 1e-15) << v;
          EXPECT_LT((u.col(v) - g * n - res.stuck_tangential[i]).norm(), 1e-9) << v;
        } else if (mode == ContactMode::Sticking) {  // sliding: sticks next frame where it slid to
          EXPECT_LT((u.col(v) - n.dot(u.col(v)) * n - res.stuck_tangential[i]).norm(), 1e-12) << v;
        }
        else EXPECT_NEAR(n.dot(u.col(v)), g, 1e-9) << v;
        EXPECT_GE(-res.solution.nodal_forces.col(i).dot(n), -1e-9 * res.solution.force.norm()) << "pulling vertex " << v;
        if (res.sliding[i]) {  // zero tangential traction
          const Eigen::Vector3d p = res.solution.tractions.col(i);
          EXPECT_LT((p - p.dot(n) * n).norm(), 1e-9 * p.norm() + 1e-12);
        }
      } else if (!std::isnan(g)) {
        EXPECT_GE(g - n.dot(u.col(v)), -2e-7) << "free vertex " << v << " moved into the ball along its normal";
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
  EXPECT_TRUE(none.converged);
  EXPECT_EQ(none.solution.force.norm(), 0.0);
}

TEST(UnilateralContact, FrictionlessForcesSolveTheLcpOfTheGfCompliance) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, G = 1e4;
  const Eigen::Matrix3Xd normals = vertex_normals(m.mesh);
  for (double r : {0.006, 0.015}) {
    for (double depth : {0.001, 0.004, 0.009}) {
      Eigen::Isometry3d T;
      RigidTool ball = test::ball_on_top(m, r, depth, 0.0013, -0.0007, T);
      const Eigen::Vector3d c = T.translation();
      CapacitanceSolver cma(f.model, G);
      const ContactResult res = solve_unilateral_contact(cma, {ball}, ContactOptions{});
      ASSERT_TRUE(res.converged) << r << " " << depth;
      // every free vertex whose normal line meets the ball within 3 depths is a candidate
      std::vector<int> cand;
      std::vector<double> g;
      for (int v : m.free) {
        const double gv = sphere_gap(L * m.mesh.vertices.col(v), normals.col(v), c, r);
        if (!std::isnan(gv) && gv < 3 * depth) {
          cand.push_back(v);
          g.push_back(gv);
        }
      }
      Eigen::Matrix3Xd n(3, cand.size());
      for (size_t a = 0; a < cand.size(); ++a) n.col(a) = normals.col(cand[a]);
      // The LCP  w = gap + M lambda >= 0, lambda >= 0, w.lambda = 0  has one solution (M is
      // symmetric positive definite for FEM GFs); the contact's forces must be it.
      const Eigen::MatrixXd M = normal_compliance(m, G, cand, n);
      EXPECT_LT((M - M.transpose()).norm(), 1e-9 * M.norm());
      Eigen::VectorXd lam = Eigen::VectorXd::Zero(cand.size());
      for (size_t a = 0; a < cand.size(); ++a) {
        const auto it = std::find(res.vertices.begin(), res.vertices.end(), cand[a]);
        if (it != res.vertices.end()) lam(a) = -res.solution.nodal_forces.col(it - res.vertices.begin()).dot(n.col(a));
      }
      const Eigen::VectorXd w = Eigen::Map<const Eigen::VectorXd>(g.data(), g.size()) + M * lam;
      const double ftol = 1e-9 * lam.maxCoeff(), wtol = 1e-9 * depth;
      double total = 0;
      for (size_t a = 0; a < cand.size(); ++a) {
        EXPECT_GE(lam(a), -ftol) << "pulling vertex " << cand[a] << " r " << r << " depth " << depth;
        EXPECT_GE(w(a), -wtol) << "penetrating vertex " << cand[a] << " r " << r << " depth " << depth;
        EXPECT_LE(std::min(std::abs(lam(a)), std::abs(w(a)) / std::abs(M(a, a))), 1e-6 * lam.maxCoeff())
            << "vertex " << cand[a] << " both pushes and has a gap";
        total += lam(a);
      }
      EXPECT_GT(total, 0);
    }
  }
}

TEST(UnilateralContact, ADeepPressNeverPullsAndNeverPassesThrough) {
  // The shipped probe (r = 8 mm, 1.6 mesh spacings) on the default nodule, down to a
  // quarter of the object's size (the node's default ~max_penetration).
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m, r = 0.008;
  const double size = L * (m.mesh.vertices.rowwise().maxCoeff() - m.mesh.vertices.rowwise().minCoeff()).maxCoeff();
  for (ContactMode mode : {ContactMode::Frictionless, ContactMode::Sticking}) {
    CapacitanceSolver cma(f.model, 1e4);
    ContactOptions opt;
    opt.mode = mode;
    std::vector<int> warm;
    double running_max = 0;
    int in_contact = 0;
    for (double depth = 0.0002; depth <= 0.25 * size; depth += 0.0002) {
      Eigen::Isometry3d T;
      RigidTool ball = test::ball_on_top(m, r, depth, 0.0004, 0.0003, T);
      const ContactResult res = solve_unilateral_contact(cma, {ball}, opt, warm);
      warm = res.vertices;
      EXPECT_TRUE(res.converged) << "depth " << depth << " passes " << res.passes << " infeasible " << res.infeasible << " active " << res.vertices.size() << " mode " << int(mode);
      const double fz = res.tool_force[0].z();  // on the tool, tool frame = object frame
      ASSERT_GT(fz, 0) << "no push at depth " << depth << (mode == ContactMode::Sticking ? " (sticking)" : "");
      EXPECT_GE(fz, running_max * (1 - 1e-9)) << "the force fell at depth " << depth;
      running_max = std::max(running_max, fz);
      ++in_contact;
      // the ball stays above the deformed surface: no free vertex is inside it by more
      // than the tangential slip of node-based contact allows (a small fraction of r)
      const Eigen::Matrix3Xd u = cma.displacements(res.solution);
      for (int v : m.free)
        ASSERT_GT(sphere_distance(L * m.mesh.vertices.col(v) + u.col(v), T.translation(), r), -0.1 * r)
            << "vertex " << v << " inside the ball at depth " << depth;
    }
    EXPECT_GT(in_contact, 20);
  }
}

TEST(UnilateralContact, ASlideConvergesAndItsForceChangesNoFasterThanTheContactStiffness) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double r = 0.008, depth = 0.002, step = 2e-5;
  CapacitanceSolver cma(f.model, 1e4);
  std::vector<int> warm;
  Eigen::Vector3d last_f = Eigen::Vector3d::Zero();
  double last_k = 0;
  int steps = 0, changes = 0;
  std::vector<int> last_set;
  for (double x = -0.006; x <= 0.006; x += step) {
    Eigen::Isometry3d T;
    RigidTool ball = test::ball_on_top(m, r, depth, x, 0.3 * x, T);
    const ContactResult res = solve_unilateral_contact(cma, {ball}, ContactOptions{}, warm);
    ASSERT_TRUE(res.converged) << "x " << x;
    const HapticBuffer b = make_haptic_buffer(cma, res, {ball});
    const double k = b.K[0].norm();  // Frobenius >= spectral: a safe bound
    const Eigen::Vector3d fz = res.tool_force[0];
    if (steps > 0) {
      // Lipschitz in the pose: no step larger than the stiffness (before or after) times
      // the motion, with a margin for the kink where the active set changes
      const double bound = 1.5 * std::max(k, last_k) * step * std::sqrt(1.09);
      EXPECT_LE((fz - last_f).norm(), bound) << "x " << x;
    }
    std::vector<int> set = res.vertices;
    std::sort(set.begin(), set.end());
    changes += set != last_set;
    last_set = set;
    last_f = fz;
    last_k = k;
    warm = res.vertices;
    ++steps;
  }
  EXPECT_GT(changes, 4) << "the slide must cross active-set changes to test them";
}

TEST(UnilateralContact, OnlyAllowedVerticesAreConstrained) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double r = 0.02;
  Eigen::Isometry3d T;
  RigidTool ball = test::ball_on_top(m, r, 0.004, 0.0, 0.0, T);
  CapacitanceSolver cma(f.model, 1e4);
  ContactOptions opt;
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
