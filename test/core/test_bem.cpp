// BEM backend: kernel identities, rigid-body diagonal, GF columns against the factored
// system, and the model it writes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "../../src/precompute/bem_integrals.h"
#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "deformable_gf/mesh/off_file.h"
#include "fixtures.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

// int_Gamma p*(x, y) dGamma_y over a closed polyhedron: -I for x inside, 0 outside
// (the traction of a rigid translation, the identity behind eq. B.6).
Eigen::Matrix3d traction_integral(const TriangleMesh& m, const Eigen::Vector3d& x, double nu) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto I = bem::integrate_element(x, m.vertices.col(m.faces(0, f)), m.vertices.col(m.faces(1, f)),
                                          m.vertices.col(m.faces(2, f)), -1, nu);
    sum += I.h[0] + I.h[1] + I.h[2];
  }
  return sum;
}

}  // namespace

TEST(BemKernel, TractionOfRigidTranslationIsMinusIdentityInsideAndZeroOutside) {
  const TriangleMesh m = nodule(2, 1.0).mesh;
  for (double nu : {0.0, 0.3, 0.45}) {
    // and close to the surface (the limit surface meets the x axis at 0.45): the adaptive subdivision must cope
    for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.1, -0.05, 0.2), Eigen::Vector3d(0.38, 0, 0)}) {
      const Eigen::Matrix3d in = traction_integral(m, x, nu);
      EXPECT_LT((in + Eigen::Matrix3d::Identity()).norm(), 1e-5) << "nu " << nu << " x " << x.transpose();
    }
    EXPECT_LT(traction_integral(m, Eigen::Vector3d(2.0, 0.5, 0.1), nu).norm(), 1e-5);
  }
}

TEST(BemKernel, KelvinDisplacementMatchesClosedForm) {
  // u*_ij for r along e_z: diagonal ((3-4nu), (3-4nu), (4-4nu)) / (16 pi (1-nu) G r)  (A.8)
  const double nu = 0.3, r = 0.7;
  const Eigen::Matrix3d u = bem::kelvin_u(Eigen::Vector3d(0, 0, r), nu);
  const double c = 1.0 / (16 * M_PI * (1 - nu) * r);
  EXPECT_NEAR(u(0, 0), c * (3 - 4 * nu), 1e-15);
  EXPECT_NEAR(u(2, 2), c * (4 - 4 * nu), 1e-15);
  EXPECT_NEAR(u(0, 2), 0, 1e-15);
}

TEST(BemPrecompute, ModelColumnsEqualDirectSolvesAndBalanceTheLoad) {
  const TriangleMesh mesh = nodule(2).mesh;
  const std::vector<int> fixed = nodule_fixed_vertices(mesh);
  BemOptions opt;
  opt.precision = GFPrecision::Float64;
  opt.block_vertices = 7;  // several blocks, the last one partial
  const GFModel m = precompute_bem(mesh, fixed, 0.4, opt);
  EXPECT_EQ(m.provenance.method, "bem");
  EXPECT_FALSE(m.reciprocal());
  EXPECT_EQ(m.validate(), "");
  EXPECT_TRUE(m.has_gravity());
  // Column (j, k) against a fresh direct solve of the traction field phi_j e_k.
  const BemSolver solver(m.mesh, m.fixed, 0.4);
  const int j = 17, k = 1;
  Eigen::Matrix3Xd p = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  p(k, m.free[j]) = 1;
  const Eigen::Matrix3Xd x = solver.solve(p);
  const Eigen::MatrixXd xi = m.xi_pp.to_double(), up = m.xi_up.to_double();
  for (size_t i = 0; i < m.free.size(); ++i)
    EXPECT_LT((xi.col(3 * j + k).segment<3>(3 * i) - x.col(m.free[i])).norm(), 1e-10 * x.norm());
  // Equilibrium: the support tractions (hat-function fields) carry the applied force
  // a_j e_k; discretisation error of the linear traction field allows a few percent.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < m.fixed.size(); ++i) sum += m.areas(m.fixed[i]) * up.col(3 * j + k).segment<3>(3 * i);
  sum(k) += m.areas(m.free[j]);
  EXPECT_LT(sum.norm(), 0.05 * m.areas(m.free[j])) << sum.transpose();
}

TEST(BemPrecompute, BadInputIsRefusedWithAReason) {
  const TriangleMesh mesh = nodule(1).mesh;
  test::expect_msg([&] { precompute_bem(mesh, {}, 0.4); }, "fixed region is empty");
  test::expect_msg([&] { precompute_bem(mesh, {0}, 0.5); }, "Poisson");
  TriangleMesh open = mesh;
  open.faces.conservativeResize(3, open.faces.cols() - 1);
  test::expect_msg([&] { precompute_bem(open, {0}, 0.4); }, "open mesh");
  TriangleMesh inverted = mesh;
  inverted.faces.row(1).swap(inverted.faces.row(2));
  test::expect_msg([&] { precompute_bem(inverted, {0}, 0.4); }, "inverted");
  test::expect_msg([&] { precompute_fem(inverted, {0}, 0.4); }, "inverted");
}

// Two overlapping boxes in one mesh: closed, manifold and outward oriented, but
// self-intersecting. Both backends and the mesher refuse it with TetGen's -d report
// (the mesher must check first: libtet 1.5 crashes on its own error path).
TEST(BadInput, SelfIntersectingSurfaceIsRefusedWithTetGensReport) {
  const TriangleMesh a = box_surface({1, 1, 1}, {2, 2, 2});
  TriangleMesh two;
  two.vertices.resize(3, 2 * a.num_vertices());
  two.vertices << a.vertices, (a.vertices.array() + 0.3).matrix();
  two.faces.resize(3, 2 * a.num_faces());
  two.faces << a.faces, (a.faces.array() + a.num_vertices()).matrix();
  ASSERT_EQ(check_closed_manifold(two), "");
  test::expect_msg([&] { precompute_bem(two, {0}, 0.3); }, "surface mesh self-intersects");
  test::expect_msg([&] { precompute_fem(two, {0}, 0.3); }, "surface mesh self-intersects");
  try {
    tetrahedralize_surface(two);
    FAIL() << "TetGen meshed a self-intersecting surface";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the surface self-intersects (TetGen -d)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("faces intersect others"), std::string::npos) << e.what();
  }
  EXPECT_EQ(find_self_intersections(a), "");
}

// A support that leaves a body free to move is refused by both backends, before any
// meshing or integration (BEM's discretised system is not singular for it, so nothing
// else would stop a floating body from moving kilometres under a pressure).
TEST(BadInput, SupportsThatCannotHoldEveryBodyAreRefused) {
  const TriangleMesh a = box_surface({1, 1, 1}, {2, 2, 2});  // box [0,1]^3 (as its corners below show)
  TriangleMesh two;  // two separate boxes
  two.vertices.resize(3, 2 * a.num_vertices());
  two.vertices << a.vertices, (a.vertices.array() + 3.0).matrix();
  two.faces.resize(3, 2 * a.num_faces());
  two.faces << a.faces, (a.faces.array() + a.num_vertices()).matrix();
  std::vector<int> bottom;  // the first box's bottom face
  const double zmin = a.vertices.row(2).minCoeff();
  for (int v = 0; v < a.num_vertices(); ++v)
    if (a.vertices(2, v) < zmin + 1e-9) bottom.push_back(v);
  ASSERT_GE(bottom.size(), 4u);
  for (auto pre : {+[](const TriangleMesh& m, const std::vector<int>& f) { precompute_bem(m, f, 0.3); },
                   +[](const TriangleMesh& m, const std::vector<int>& f) { precompute_fem(m, f, 0.3); }}) {
    test::expect_msg([&] { pre(two, bottom); }, "it would float");
    test::expect_msg([&] { pre(a, {bottom[0]}); }, "only at one vertex");
    test::expect_msg([&] { pre(a, {bottom[0], bottom[1]}); }, "vertices on one line");
  }
  // three collinear vertices: an edge of the bottom face
  std::vector<int> edge;
  const double ymin = a.vertices.row(1).minCoeff();
  for (int v : bottom)
    if (a.vertices(1, v) < ymin + 1e-9) edge.push_back(v);
  ASSERT_EQ(edge.size(), 3u);
  test::expect_msg([&] { check_support_holds(a, edge); }, "vertices on one line");
  EXPECT_NO_THROW(check_support_holds(a, bottom));
  std::vector<int> both = bottom;  // holding both boxes is fine
  for (int v : bottom) both.push_back(v + a.num_vertices());
  EXPECT_NO_THROW(check_support_holds(two, both));
  // a cavity's wall (inward-facing inner box) needs no support of its own
  TriangleMesh cavity;
  cavity.vertices.resize(3, 2 * a.num_vertices());
  cavity.vertices << 4.0 * a.vertices, (a.vertices.array() + 1.5).matrix();
  cavity.faces.resize(3, 2 * a.num_faces());
  Eigen::Matrix3Xi inner = (a.faces.array() + a.num_vertices()).matrix();
  inner.row(1).swap(inner.row(2));
  cavity.faces << a.faces, inner;
  EXPECT_NO_THROW(check_support_holds(cavity, bottom));
}

namespace {

// Independent reference for the integrals of one flat triangle against a nearby point x:
// the triangle split at the foot F of x into three, each mapped from F (y = F + s (A - F)
// + s t (B - A), dGamma = 2 area s ds dt), composite Gauss-Legendre: geometrically graded
// in s, which resolves the 1/r peak of width |x - F| at s = 0, and 32 equal pieces in t,
// which resolve the peak along the edge AB when F is close to it (width dist(F, AB) / |AB|).
bem::ElementIntegrals reference_integrals(const Eigen::Vector3d& x, const Eigen::Vector3d q[3], double nu) {
  const Eigen::Vector3d cr = (q[1] - q[0]).cross(q[2] - q[0]);
  const Eigen::Vector3d n = cr.normalized();
  const Eigen::Vector3d F = x - n.dot(x - q[0]) * n;
  // Gauss-Legendre on [0, 1] by Eigen's eigenvalues of the Jacobi matrix (Golub-Welsch)
  const int order = 12;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(order, order);
  for (int i = 1; i < order; ++i) J(i, i - 1) = J(i - 1, i) = i / std::sqrt(4.0 * i * i - 1);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  const Eigen::VectorXd gx = 0.5 * (es.eigenvalues().array() + 1), gw = es.eigenvectors().row(0).array().square();
  bem::ElementIntegrals out;
  for (int a = 0; a < 3; ++a) out.g[a].setZero(), out.h[a].setZero();
  auto bary = [&](const Eigen::Vector3d& y) {  // barycentrics of y in the parent (in its plane)
    Eigen::Matrix<double, 3, 2> E;
    E << q[1] - q[0], q[2] - q[0];
    const Eigen::Vector2d l = (E.transpose() * E).ldlt().solve(E.transpose() * (y - q[0]));
    return Eigen::Vector3d(1 - l(0) - l(1), l(0), l(1));
  };
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector3d& A = q[e];
    const Eigen::Vector3d& B = q[(e + 1) % 3];
    const double sub = 0.5 * (A - F).cross(B - F).dot(n);  // signed: F may lie outside the triangle
    const int levels = 24, pieces = 32;
    for (int level = 0; level < levels; ++level) {  // s in [2^-(level+1), 2^-level], then [0, 2^-(levels-1)]
      const double s1 = std::ldexp(1.0, -level), s0 = level == levels - 1 ? 0.0 : 0.5 * s1;
      for (int i = 0; i < order; ++i)
        for (int j = 0; j < order * pieces; ++j) {
          const double s = s0 + (s1 - s0) * gx(i), t = (j / order + gx(j % order)) / pieces;
          const Eigen::Vector3d y = F + s * (A - F) + s * t * (B - A);
          const double w = (s1 - s0) * gw(i) * gw(j % order) / pieces * 2 * sub * s;
          const Eigen::Vector3d phi = bary(y);
          const Eigen::Matrix3d u = bem::kelvin_u(y - x, nu) * w, p = bem::kelvin_p(y - x, n, nu) * w;
          for (int a = 0; a < 3; ++a) out.g[a] += phi(a) * u, out.h[a] += phi(a) * p;
        }
    }
  }
  return out;
}

double relative_error(const bem::ElementIntegrals& a, const bem::ElementIntegrals& b, bool traction) {
  double num = 0, den = 0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix3d& x = traction ? a.h[k] : a.g[k];
    const Eigen::Matrix3d& y = traction ? b.h[k] : b.g[k];
    num += (x - y).squaredNorm();
    den += y.squaredNorm();
  }
  return std::sqrt(num / den);
}

}  // namespace

// Close, non-adjacent elements (the two faces of a thin part, a point near the middle or
// an edge of a triangle): the element integrals against the independent reference, at
// distances from 2 element sizes down to a millionth of one (a subdivision stopped at a
// fixed depth of 10 levels is off by up to tens of percent in h from 1e-4 down).
TEST(BemKernel, NearlySingularIntegralsOfCloseElementsAreAccurate) {
  const Eigen::Vector3d q[3] = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.9, 0}};
  const double nu = 0.3;
  double worst = 0;
  for (const Eigen::Vector3d& foot : {Eigen::Vector3d(0.43, 0.3, 0), Eigen::Vector3d(0.5, 0.02, 0),
                                     Eigen::Vector3d(0.2, 0.1, 0), Eigen::Vector3d(1.3, 0.4, 0)})
    for (double height : {2.0, 0.5, 0.1, 0.02, 0.004, 0.001, 1e-4, 1e-5, 1e-6}) {
      const Eigen::Vector3d x = foot + Eigen::Vector3d(0, 0, height);
      const bem::ElementIntegrals ref = reference_integrals(x, q, nu);
      const bem::ElementIntegrals got = bem::integrate_element(x, q[0], q[1], q[2], -1, nu);
      for (bool traction : {false, true}) {
        const double err = relative_error(got, ref, traction);
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-5) << (traction ? "h" : "g") << " foot " << foot.transpose() << " height " << height;
      }
    }
  RecordProperty("worst_relative_error", std::to_string(worst));
}

// trace p*(x, y) = -3 / (4 pi) dr/dn / r^2 for any nu (eq. A.8: the skew term is
// traceless), so trace of int_e p* dGamma = -3 / (4 pi) times the solid angle of the
// triangle seen from x: a closed form (Van Oosterom and Strackee) independent of any
// quadrature, checked from a tenth of an element size down to 1e-6 of one, above the
// middle, near an edge, near a corner, and outside the triangle.
TEST(BemKernel, TractionTraceOfCloseElementsIsTheSolidAngle) {
  const Eigen::Vector3d q[3] = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.9, 0}};
  for (const Eigen::Vector3d& foot : {Eigen::Vector3d(0.43, 0.3, 0), Eigen::Vector3d(0.5, 0.005, 0),
                                     Eigen::Vector3d(0.99, 0.004, 0), Eigen::Vector3d(0.5, -0.01, 0)})
    for (double height : {0.1, 1e-3, 1e-4, 1e-5, 1e-6})
      for (double nu : {0.0, 0.4}) {
        const Eigen::Vector3d x = foot + Eigen::Vector3d(0, 0, height);
        const Eigen::Vector3d A = q[0] - x, B = q[1] - x, C = q[2] - x;
        const double a = A.norm(), b = B.norm(), c = C.norm();
        const double omega = 2 * std::atan2(A.dot(B.cross(C)), a * b * c + A.dot(B) * c + A.dot(C) * b + B.dot(C) * a);
        const bem::ElementIntegrals got = bem::integrate_element(x, q[0], q[1], q[2], -1, nu);
        const double trace = (got.h[0] + got.h[1] + got.h[2]).trace();
        EXPECT_NEAR(trace, -3 / (4 * M_PI) * omega, 1e-7 * std::max(1.0, std::abs(omega)))
            << "foot " << foot.transpose() << " height " << height << " nu " << nu;
      }
}

// The thin-part check on a slab 1 x 0.25 x 0.05: with 10 x 3 x 1 cells every vertex has
// the opposite face 0.05 away (straight across the thickness) and edges longer than
// that, so all are reported; a top-face vertex inside has the ratio 0.05 / mean of its
// six edges (0.1, 0.1, 1/12, 1/12 and two diagonals). With 40 x 10 x 2 cells (edges no
// longer than half the thickness, diagonals 0.035) and on the nodule none is.
TEST(BemThinParts, SlabThinnerThanItsElementsIsReportedFinerSlabAndNoduleAreNot) {
  const TriangleMesh coarse = box_surface({1, 0.25, 0.05}, {10, 3, 1});
  const ThinPartCheck c = under_resolved_thin_parts(coarse);
  EXPECT_EQ(c.vertices, coarse.num_vertices());
  const double diagonal = std::hypot(0.1, 0.25 / 3);
  EXPECT_NEAR(c.worst_ratio, 0.05 / ((2 * 0.1 + 2 * 0.25 / 3 + 2 * diagonal) / 6), 1e-9);
  ASSERT_GE(c.worst_vertex, 0);
  EXPECT_NEAR(coarse.vertices(2, c.worst_vertex), 0.05 * (coarse.vertices(2, c.worst_vertex) > 0.025), 1e-12);
  // precompute_bem reports the same
  std::vector<int> end;
  for (int v = 0; v < coarse.num_vertices(); ++v)
    if (coarse.vertices(0, v) < 1e-9) end.push_back(v);
  BemReport rep;
  precompute_bem(coarse, end, 0.3, {}, &rep);
  EXPECT_EQ(rep.thin_parts.vertices, c.vertices);
  EXPECT_EQ(under_resolved_thin_parts(box_surface({1, 0.25, 0.05}, {40, 10, 2})).vertices, 0);
  const ThinPartCheck round = under_resolved_thin_parts(nodule(3).mesh);
  EXPECT_EQ(round.vertices, 0);
  EXPECT_EQ(round.worst_vertex, -1);
}

// gf_precompute names them: the coarse slab's 88 vertices, the nodule's none.
TEST(BemThinParts, GfPrecomputeWarnsAboutThemForBemOnly) {
  const std::string off = "/tmp/dgf_bem_thin_slab.off", out = "/tmp/dgf_bem_thin_slab.h5";
  write_off(off, box_surface({1, 0.25, 0.05}, {10, 3, 1}));
  const std::string slab = std::string(DGF_GF_PRECOMPUTE) + " --mesh " + off +
                           " --axis x --fix-bottom 0.01 --quiet --output " + out + " --method ";
  const test::ToolRun bem = test::run(slab + "bem");
  EXPECT_EQ(bem.status, 0) << bem.output;
  EXPECT_NE(bem.output.find("warning: 88 vertices are closer to the opposite side of a thin part"), std::string::npos)
      << bem.output;
  const test::ToolRun fem = test::run(slab + "fem");
  EXPECT_EQ(fem.status, 0) << fem.output;
  EXPECT_EQ(fem.output.find("thin part"), std::string::npos) << fem.output;
  const test::ToolRun round = test::run(std::string(DGF_GF_PRECOMPUTE) +
                                        " --builtin nodule --levels 1 --method bem --quiet --output " + out);
  EXPECT_EQ(round.status, 0) << round.output;
  EXPECT_EQ(round.output.find("thin part"), std::string::npos) << round.output;
  std::remove(off.c_str());
  std::remove(out.c_str());
}
