// Quadratic (10-node) tetrahedra against independent computations: the patch test of a
// uniformly loaded cube for both element orders, a slender cantilever against the
// Timoshenko beam deflection (linear tets lock, quadratic ones do not), consistent
// surface loads against numerical quadrature, and the quadratic GFs' reciprocity, force
// balance and agreement with fresh direct solves.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/precompute/fem_loads.h"
#include "deformable_gf/precompute/quadratic_tet.h"
#include "cantilever_beam.h"
#include "fixtures.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

std::vector<int> faces_where(const TriangleMesh& s, const std::function<bool(const Eigen::Vector3d&)>& pred) {
  std::vector<int> ids;
  for (int f = 0; f < s.num_faces(); ++f) {
    bool all = true;
    for (int k = 0; k < 3; ++k) all = all && pred(s.vertices.col(s.faces(k, f)));
    if (all) ids.push_back(f);
  }
  return ids;
}

TetMesh mesh_of(const TriangleMesh& s, bool quadratic, double max_volume) {
  TetOptions opt;
  opt.max_volume = max_volume;
  opt.second_order = quadratic;
  return tetrahedralize_surface(s, opt);
}

Eigen::SparseMatrix<double> stiffness(const TetMesh& tm, double nu) {
  return tm.quadratic() ? assemble_quadratic_stiffness(tm, 1.0, nu) : assemble_stiffness(tm, 1.0, nu);
}

}  // namespace

TEST(QuadraticTetMesh, MidsideNodesSitAtTheEdgeMidpointsAfterTheCorners) {
  const TriangleMesh s = box_surface({1, 1, 1}, {2, 2, 2});
  const TetMesh lin = mesh_of(s, false, 0.01), quad = mesh_of(s, true, 0.01);
  ASSERT_TRUE(quad.quadratic());
  EXPECT_FALSE(lin.quadratic());
  ASSERT_EQ(quad.tets, lin.tets) << "-o2 changed the corner mesh";
  const int corners = static_cast<int>(lin.nodes.cols());
  for (Eigen::Index t = 0; t < quad.tets.cols(); ++t)
    for (int e = 0; e < 6; ++e) {
      const int m = quad.midsides(e, t);
      ASSERT_GE(m, corners);
      const Eigen::Vector3d mid = 0.5 * (quad.nodes.col(quad.tets(kTetEdges[e][0], t)) + quad.nodes.col(quad.tets(kTetEdges[e][1], t)));
      ASSERT_LT((quad.nodes.col(m) - mid).norm(), 1e-12);
    }
  // one midside node per mesh edge
  std::map<std::pair<int, int>, int> edges;
  for (Eigen::Index t = 0; t < quad.tets.cols(); ++t)
    for (int e = 0; e < 6; ++e) {
      int a = quad.tets(kTetEdges[e][0], t), b = quad.tets(kTetEdges[e][1], t);
      if (a > b) std::swap(a, b);
      edges[{a, b}] = quad.midsides(e, t);
    }
  EXPECT_EQ(quad.nodes.cols(), corners + static_cast<Eigen::Index>(edges.size()));
}

// The quadratic stiffness integrates exactly: rigid motions carry no energy, and the
// element energy of a quadratic displacement field equals the analytic strain energy.
TEST(QuadraticTetMesh, StiffnessHasTheRigidNullSpaceAndExactQuadraticEnergy) {
  const TriangleMesh s = box_surface({1, 1, 1}, {2, 2, 2});
  const TetMesh tm = mesh_of(s, true, 0.02);
  const double nu = 0.3, lambda = 2 * nu / (1 - 2 * nu);  // G = 1
  const Eigen::SparseMatrix<double> K = stiffness(tm, nu);
  const Eigen::Index N = tm.nodes.cols();
  Eigen::VectorXd u(3 * N);
  for (Eigen::Index i = 0; i < N; ++i) {
    const Eigen::Vector3d x = tm.nodes.col(i);
    u.segment<3>(3 * i) = Eigen::Vector3d(0.1, -0.2, 0.3) + Eigen::Vector3d(0.3, 0.5, -0.4).cross(x);
  }
  EXPECT_LT((K * u).norm(), 1e-12 * K.norm() * u.norm());
  // u = (x^2, 0, 0): eps_xx = 2x, energy = 1/2 int (lambda + 2G) (2x)^2 dV = (lambda + 2) * 2/3
  for (Eigen::Index i = 0; i < N; ++i) u.segment<3>(3 * i) = Eigen::Vector3d(tm.nodes(0, i) * tm.nodes(0, i), 0, 0);
  EXPECT_NEAR(0.5 * u.dot(K * u), (lambda + 2) * 2.0 / 3, 1e-12);
}

// Consistent loads of the traction hat against a 7-point (degree-5) triangle quadrature
// of the 6-node shape functions times phi_j, written out here independently.
TEST(QuadraticTetMesh, HatLoadsEqualQuadratureOfTheSixNodeTriangle) {
  const TriangleMesh s = box_surface({1, 0.5, 0.5}, {2, 1, 1});
  const TetMesh tm = mesh_of(s, true, -1);
  const std::vector<NodalWeights> loads = hat_traction_loads(tm, s);
  std::map<std::pair<int, int>, int> mid;
  for (Eigen::Index t = 0; t < tm.tets.cols(); ++t)
    for (int e = 0; e < 6; ++e) {
      const int a = tm.tets(kTetEdges[e][0], t), b = tm.tets(kTetEdges[e][1], t);
      mid[{std::min(a, b), std::max(a, b)}] = tm.midsides(e, t);
    }
  // Dunavant degree 5: centroid and two orbits of three points
  const double a1 = 0.059715871789770, b1 = 0.470142064105115, a2 = 0.797426985353087, b2 = 0.101286507323456;
  const double w0 = 0.225, w1 = 0.132394152788506, w2 = 0.125939180544827;
  std::vector<std::array<double, 4>> rule = {{1.0 / 3, 1.0 / 3, 1.0 / 3, w0}};
  for (int r = 0; r < 3; ++r) {
    std::array<double, 4> p1 = {b1, b1, b1, w1}, p2 = {b2, b2, b2, w2};
    p1[r] = a1;
    p2[r] = a2;
    rule.push_back(p1);
    rule.push_back(p2);
  }
  std::vector<std::map<int, double>> expect(s.num_vertices());
  for (int f = 0; f < s.num_faces(); ++f) {
    int node[6];
    for (int k = 0; k < 3; ++k) node[k] = s.faces(k, f);
    for (int k = 0; k < 3; ++k) node[3 + k] = mid.at({std::min(node[k], node[(k + 1) % 3]), std::max(node[k], node[(k + 1) % 3])});
    const Eigen::Vector3d p0 = s.vertices.col(node[0]);
    const double A = 0.5 * (s.vertices.col(node[1]) - p0).cross(s.vertices.col(node[2]) - p0).norm();
    for (const auto& q : rule) {
      const double L[3] = {q[0], q[1], q[2]};
      const double N[6] = {L[0] * (2 * L[0] - 1), L[1] * (2 * L[1] - 1), L[2] * (2 * L[2] - 1),
                           4 * L[0] * L[1], 4 * L[1] * L[2], 4 * L[2] * L[0]};
      for (int p = 0; p < 3; ++p)
        for (int a = 0; a < 6; ++a) expect[node[p]][node[a]] += A * q[3] * N[a] * L[p];
    }
  }
  const Eigen::VectorXd areas = vertex_areas(s);
  for (int j = 0; j < s.num_vertices(); ++j) {
    double sum = 0;
    for (const auto& [a, f] : loads[j]) {
      EXPECT_NEAR(f, expect[j][a], 1e-12) << "vertex " << j << ", node " << a;
      sum += f;
    }
    EXPECT_EQ(loads[j].size(), expect[j].size());
    EXPECT_NEAR(sum, areas(j), 1e-14);  // int phi_j dA
  }
}

// Patch test: the cube [0,1]^3, uniform traction p e_x on the face x = 1, the exact
// uniaxial field prescribed on the face x = 0 (vertices and, quadratic, the midside nodes
// there): the solution is u = (p x / E, -nu p y / E, -nu p z / E) at every node, for
// both element orders. The test discriminates: the same traction lumped to the face's
// vertices (a_j p) is not exact for quadratic tets.
TEST(QuadraticTetPatch, UniformTractionOnACubeFaceGivesTheExactLinearField) {
  const double nu = 0.3, E = 2 * (1 + nu), p = 1e-3;
  const TriangleMesh s = box_surface({1, 1, 1}, {3, 3, 3});
  auto exact = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(p * x.x() / E, -nu * p * x.y() / E, -nu * p * x.z() / E); };
  Eigen::Matrix3Xd traction = Eigen::Matrix3Xd::Zero(3, s.num_vertices());
  traction.row(0).setConstant(p);
  const auto loaded = faces_where(s, [](const Eigen::Vector3d& x) { return x.x() > 1 - 1e-9; });
  ASSERT_EQ(loaded.size(), 18u);
  std::vector<int> held;
  for (int v = 0; v < s.num_vertices(); ++v)
    if (s.vertices(0, v) < 1e-9) held.push_back(v);
  for (bool quadratic : {false, true}) {
    const TetMesh tm = mesh_of(s, quadratic, 2e-3);
    ASSERT_GT(tm.tets.cols(), 100);
    const Eigen::SparseMatrix<double> K = stiffness(tm, nu);
    const SupportNodes sup = support_nodes(tm, held);
    ASSERT_EQ(sup.nodes.size(), quadratic ? 16u + 33u : 16u);  // a 3x3 grid: 33 edges
    Eigen::Matrix3Xd values(3, sup.nodes.size());
    for (size_t k = 0; k < sup.nodes.size(); ++k) values.col(k) = exact(tm.nodes.col(sup.nodes[k]));
    const Eigen::Matrix3Xd f = face_traction_loads(tm, s, loaded, traction);
    EXPECT_NEAR(f.row(0).sum(), p, 1e-15);
    const Eigen::Matrix3Xd u = solve_dirichlet(K, sup.nodes, values, f);
    double err = 0, scale = 0;
    for (Eigen::Index i = 0; i < tm.nodes.cols(); ++i) {
      err = std::max(err, (u.col(i) - exact(tm.nodes.col(i))).norm());
      scale = std::max(scale, exact(tm.nodes.col(i)).norm());
    }
    std::printf("[ patch %s ] %ld nodes, max error / max displacement %.2e\n", quadratic ? "quadratic" : "linear",
                static_cast<long>(tm.nodes.cols()), err / scale);
    EXPECT_LT(err, 1e-10 * scale) << (quadratic ? "quadratic" : "linear");
    if (!quadratic) continue;
    Eigen::Matrix3Xd lumped = Eigen::Matrix3Xd::Zero(3, tm.nodes.cols());
    const Eigen::VectorXd a = vertex_areas(s);
    for (int v = 0; v < s.num_vertices(); ++v)
      if (s.vertices(0, v) > 1 - 1e-9) lumped(0, v) = a(v);
    lumped *= p / lumped.row(0).sum();  // resultant p (the rim vertices' areas include side faces)
    const Eigen::Matrix3Xd ul = solve_dirichlet(K, sup.nodes, values, lumped);
    double lerr = 0;
    for (Eigen::Index i = 0; i < tm.nodes.cols(); ++i) lerr = std::max(lerr, (ul.col(i) - exact(tm.nodes.col(i))).norm());
    std::printf("[ patch quadratic, lumped loads ] max error / max displacement %.2e\n", lerr / scale);
    EXPECT_GT(lerr, 1e-3 * scale);
  }
}

// Higher-order patch test: pure bending of the cube, sigma_xx = k (y - 1/2), whose exact
// displacement is quadratic, u = k/E (x y', -(x^2 + nu (y'^2 - z'^2)) / 2, -nu y' z')
// with y' = y - 1/2, z' = z - 1/2: quadratic tets reproduce it at every node with the
// consistent loads of the linearly varying end traction; linear tets cannot.
TEST(QuadraticTetPatch, PureBendingIsExactForQuadraticTetsOnly) {
  const double nu = 0.3, E = 2 * (1 + nu), k = 1e-3;
  const TriangleMesh s = box_surface({1, 1, 1}, {3, 3, 3});
  auto exact = [&](const Eigen::Vector3d& x) {
    const double y = x.y() - 0.5, z = x.z() - 0.5;
    return Eigen::Vector3d(k * x.x() * y / E, -k * (x.x() * x.x() + nu * (y * y - z * z)) / (2 * E), -nu * k * y * z / E);
  };
  Eigen::Matrix3Xd traction = Eigen::Matrix3Xd::Zero(3, s.num_vertices());
  for (int v = 0; v < s.num_vertices(); ++v) traction(0, v) = k * (s.vertices(1, v) - 0.5);  // sigma n on x = 1
  const auto loaded = faces_where(s, [](const Eigen::Vector3d& x) { return x.x() > 1 - 1e-9; });
  std::vector<int> held;
  for (int v = 0; v < s.num_vertices(); ++v)
    if (s.vertices(0, v) < 1e-9) held.push_back(v);
  for (bool quadratic : {false, true}) {
    const TetMesh tm = mesh_of(s, quadratic, 2e-3);
    const SupportNodes sup = support_nodes(tm, held);
    Eigen::Matrix3Xd values(3, sup.nodes.size());
    for (size_t i = 0; i < sup.nodes.size(); ++i) values.col(i) = exact(tm.nodes.col(sup.nodes[i]));
    const Eigen::Matrix3Xd u = solve_dirichlet(stiffness(tm, nu), sup.nodes, values, face_traction_loads(tm, s, loaded, traction));
    double err = 0, scale = 0;
    for (Eigen::Index i = 0; i < tm.nodes.cols(); ++i) {
      err = std::max(err, (u.col(i) - exact(tm.nodes.col(i))).norm());
      scale = std::max(scale, exact(tm.nodes.col(i)).norm());
    }
    std::printf("[ pure bending %s ] max error / max displacement %.2e\n", quadratic ? "quadratic" : "linear", err / scale);
    if (quadratic) EXPECT_LT(err, 1e-10 * scale);
    else EXPECT_GT(err, 1e-3 * scale);
  }
}

namespace {

struct Cantilever {
  double fem, beam;  // tip deflections: GF model, Timoshenko beam
};

// The 10:1 beam of cantilever_beam.h, 20 x 2 x 2 surface cells, default interior.
Cantilever cantilever(ElementOrder order, double nu) {
  const test::CantileverBeam beam = test::cantilever_beam({20, 2, 2});
  FemOptions opt;
  opt.element = order;
  opt.precision = GFPrecision::Float64;
  opt.columns.vertices = beam.tip;
  const GFModel m = precompute_fem(beam.surface, beam.fixed, nu, opt);
  EXPECT_NE(m.provenance.details.find(order == ElementOrder::Quadratic ? "quadratic tetrahedra" : "linear tetrahedra"),
            std::string::npos)
      << m.provenance.details;
  return {beam.tip_deflection(m), beam.beam_deflection(nu)};
}

}  // namespace

TEST(QuadraticTetCantilever, QuadraticTetsMatchTheBeamWhereLinearTetsLock) {
  const double nu = 0.3;
  const Cantilever lin = cantilever(ElementOrder::Linear, nu), quad = cantilever(ElementOrder::Quadratic, nu);
  std::printf("[ cantilever 10:1 ] tip deflection / Timoshenko: linear tets %.4f, quadratic tets %.4f\n",
              lin.fem / lin.beam, quad.fem / quad.beam);
  EXPECT_NEAR(quad.fem / quad.beam, 1.0, 0.03);
  // linear tets fail the bound quadratic ones meet: locked, far too stiff
  EXPECT_LT(lin.fem / lin.beam, 0.9);
}

namespace {

const test::FemFixture& quadratic_nodule() {
  static const test::FemFixture f = [] {
    const TriangleMesh mesh = nodule(2).mesh;
    FemOptions opt;
    opt.precision = GFPrecision::Float64;
    opt.element = ElementOrder::Quadratic;
    test::FemFixture f;
    f.model = std::make_shared<GFModel>(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, nullptr, &f.setup));
    return f;
  }();
  return f;
}

}  // namespace

// Maxwell-Betti for the quadratic GFs: Xi D_a^-1 symmetric to round-off and positive
// definite. The discriminating comparison: reading the rows as corner-node values instead
// of hat-weighted averages (consistent loads, point read) is not reciprocal.
TEST(QuadraticTetGF, GreensFunctionsAreReciprocal) {
  const auto& f = quadratic_nodule();
  const GFModel& m = *f.model;
  ASSERT_TRUE(f.setup.tets.quadratic());
  ASSERT_TRUE(m.reciprocal());
  Eigen::MatrixXd flex = m.xi_pp.to_double();
  for (size_t j = 0; j < m.free.size(); ++j) flex.middleCols<3>(3 * j) /= m.areas(m.free[j]);
  const double asym = (flex - flex.transpose()).norm() / flex.norm();
  EXPECT_LT(asym, 1e-12);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (flex + flex.transpose()));
  EXPECT_GT(es.eigenvalues().minCoeff(), 0);
  // corner read of the same loads, from fresh direct solves, on every 4th free vertex
  const SupportNodes sup = support_nodes(f.setup.tets, m.fixed);
  const Eigen::Index N = f.setup.tets.nodes.cols();
  std::vector<int> J;
  for (size_t j = 0; j < m.free.size(); j += 4) J.push_back(static_cast<int>(j));
  const Eigen::Index nJ = 3 * static_cast<Eigen::Index>(J.size());
  Eigen::MatrixXd corner(nJ, nJ), gf(nJ, nJ);
  for (size_t c = 0; c < J.size(); ++c)
    for (int k = 0; k < 3; ++k) {
      Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, N);
      for (const auto& [a, w] : f.setup.hat_loads[m.free[J[c]]]) forces(k, a) += w;
      const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, sup.nodes, Eigen::Matrix3Xd::Zero(3, sup.nodes.size()), forces);
      for (size_t r = 0; r < J.size(); ++r) {
        corner.col(3 * c + k).segment<3>(3 * r) = u.col(m.free[J[r]]) / m.areas(m.free[J[c]]);
        gf.col(3 * c + k).segment<3>(3 * r) = flex.col(3 * J[c] + k).segment<3>(3 * J[r]);
      }
    }
  const double corner_asym = (corner - corner.transpose()).norm() / corner.norm();
  const double read_gap = (corner - gf).norm() / gf.norm();
  std::printf("[ quadratic GF ] asymmetry %.2e; corner-node read: asymmetry %.2e, differs from the GF by %.2e\n", asym,
              corner_asym, read_gap);
  EXPECT_GT(corner_asym, 1e-4);
}

TEST(QuadraticTetGF, SupportReactionsBalanceTheLoadAndHoldTheMidsideNodes) {
  const auto& f = quadratic_nodule();
  const GFModel& m = *f.model;
  EXPECT_LT(test::worst_support_imbalance(m), 1e-10);
  // the body-force reactions carry the weight: int 1 dV = enclosed volume, per direction
  const double V = enclosed_volume(m.mesh);
  EXPECT_NEAR(nodal_volume_loads(f.setup.tets).sum(), V, 1e-12);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d sum = V * Eigen::Vector3d::Unit(k);
    for (size_t i = 0; i < m.fixed.size(); ++i) sum += m.areas(m.fixed[i]) * m.gravity_up.col(k).segment<3>(3 * i);
    EXPECT_LT(sum.norm(), 1e-10 * V) << "direction " << k;
  }
  // every edge between two held vertices has its midside node held
  const SupportNodes sup = support_nodes(f.setup.tets, m.fixed);
  std::set<int> held(sup.nodes.begin(), sup.nodes.end()), fixed(m.fixed.begin(), m.fixed.end());
  int midsides = 0;
  for (Eigen::Index t = 0; t < f.setup.tets.tets.cols(); ++t)
    for (int e = 0; e < 6; ++e)
      if (fixed.count(f.setup.tets.tets(kTetEdges[e][0], t)) && fixed.count(f.setup.tets.tets(kTetEdges[e][1], t))) {
        EXPECT_TRUE(held.count(f.setup.tets.midsides(e, t)));
        ++midsides;
      }
  EXPECT_GT(midsides, 0);
}

// A quadratic GF column equals a fresh direct solve of the hat's consistent loads with
// the support held, read as int phi_i u dA / a_i.
TEST(QuadraticTetGF, ColumnsEqualFreshDirectSolves) {
  const auto& f = quadratic_nodule();
  const GFModel& m = *f.model;
  const int j = 11, k = 1;
  const SupportNodes sup = support_nodes(f.setup.tets, m.fixed);
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  for (const auto& [a, w] : f.setup.hat_loads[m.free[j]]) forces(k, a) += w;
  const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, sup.nodes, Eigen::Matrix3Xd::Zero(3, sup.nodes.size()), forces);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (size_t i = 0; i < m.free.size(); ++i) {
    Eigen::Vector3d read = Eigen::Vector3d::Zero();
    for (const auto& [a, w] : f.setup.hat_loads[m.free[i]]) read += w * u.col(a);
    read /= m.areas(m.free[i]);
    EXPECT_LT((xi.col(3 * j + k).segment<3>(3 * i) - read).norm(), 1e-10 * u.norm());
  }
}

namespace {

// test/data/ccx_plate_reference.txt (make_ccx_reference.py): a tetgen -o2 mesh of a thin
// plate, its held vertices, and CalculiX C3D10 displacements of the surface nodes for
// the hat loads of a few vertices.
struct CcxReference {
  TetMesh mesh;
  TriangleMesh surface;
  std::vector<int> held;
  struct Case {
    int vertex, direction;
    std::map<int, Eigen::Vector3d> u;
  };
  std::vector<Case> cases;
};

CcxReference read_ccx_reference(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  CcxReference r;
  std::string word;
  int n = 0, count = 0;
  auto expect = [&](const char* w) {
    if (!(in >> word) || word != w) throw std::runtime_error(path + ": expected '" + w + "', got '" + word + "'");
  };
  while (in.peek() == '#') std::getline(in, word);
  expect("surface_vertices");
  in >> n;
  expect("nodes");
  in >> count;
  r.mesh.nodes.resize(3, count);
  for (int i = 0; i < count; ++i) in >> r.mesh.nodes(0, i) >> r.mesh.nodes(1, i) >> r.mesh.nodes(2, i);
  r.mesh.num_surface_nodes = n;
  expect("faces");
  in >> count;
  r.surface.vertices = r.mesh.nodes.leftCols(n);
  r.surface.faces.resize(3, count);
  for (int f = 0; f < count; ++f) in >> r.surface.faces(0, f) >> r.surface.faces(1, f) >> r.surface.faces(2, f);
  expect("tets");
  in >> count;
  r.mesh.tets.resize(4, count);
  r.mesh.midsides.resize(6, count);
  for (int t = 0; t < count; ++t) {
    for (int k = 0; k < 4; ++k) in >> r.mesh.tets(k, t);
    for (int e = 0; e < 6; ++e) in >> r.mesh.midsides(e, t);
  }
  expect("held_vertices");
  in >> count;
  r.held.resize(count);
  for (int& v : r.held) in >> v;
  while (in >> word) {
    if (word != "load_case") throw std::runtime_error(path + ": expected 'load_case', got '" + word + "'");
    CcxReference::Case c;
    expect("vertex");
    in >> c.vertex;
    expect("direction");
    in >> c.direction;
    expect("nodes");
    in >> count;
    for (int i = 0; i < count; ++i) {
      int k;
      Eigen::Vector3d u;
      in >> k >> u.x() >> u.y() >> u.z();
      c.u[k] = u;
    }
    r.cases.push_back(std::move(c));
  }
  if (!in.eof() || r.cases.empty()) throw std::runtime_error(path + ": malformed load cases");
  return r;
}

// The hat-weighted read int phi_i u dA / a_i of the surface vertices (3 x n).
Eigen::Matrix3Xd hat_read(const std::vector<NodalWeights>& hats, const Eigen::VectorXd& areas,
                          const std::function<Eigen::Vector3d(int)>& u) {
  Eigen::Matrix3Xd r = Eigen::Matrix3Xd::Zero(3, hats.size());
  for (size_t i = 0; i < hats.size(); ++i) {
    for (const auto& [a, w] : hats[i]) r.col(i) += w * u(a);
    r.col(i) /= areas(i);
  }
  return r;
}

}  // namespace

// The quadratic stiffness, hat loads and support against CalculiX C3D10 on the same
// mesh of a plate one element thick: the same nodal displacements to the reference's
// 7 printed digits. Linear tets on the corner mesh (lumped hat loads, as the precompute
// applies them) are compared too: locked, they are far off.
TEST(QuadraticTetCalculix, DisplacementsMatchCalculixC3D10OnTheSameMesh) {
  const CcxReference ref = read_ccx_reference(std::string(DGF_TEST_DATA) + "/ccx_plate_reference.txt");
  const double nu = 0.3;
  const TetMesh& tm = ref.mesh;
  const Eigen::SparseMatrix<double> K = assemble_quadratic_stiffness(tm, 1.0, nu);
  const SupportNodes sup = support_nodes(tm, ref.held);
  const std::vector<NodalWeights> hats = hat_traction_loads(tm, ref.surface);
  // linear tets on the corners: TetGen numbers the midside nodes after every corner
  TetMesh lin;
  lin.num_surface_nodes = tm.num_surface_nodes;
  lin.tets = tm.tets;
  lin.nodes = tm.nodes.leftCols(tm.tets.maxCoeff() + 1);
  ASSERT_LT(tm.tets.maxCoeff(), tm.midsides.minCoeff());
  const Eigen::SparseMatrix<double> Kl = assemble_stiffness(lin, 1.0, nu);
  const std::vector<NodalWeights> lin_hats = hat_traction_loads(lin, ref.surface);
  const Eigen::VectorXd areas = vertex_areas(ref.surface);
  for (const auto& c : ref.cases) {
    Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, tm.nodes.cols());
    for (const auto& [a, w] : hats[c.vertex]) f(c.direction, a) += w;
    const Eigen::Matrix3Xd u = solve_dirichlet(K, sup.nodes, Eigen::Matrix3Xd::Zero(3, sup.nodes.size()), f);
    double err = 0, scale = 0;
    for (const auto& [k, uk] : c.u) {
      err = std::max(err, (u.col(k) - uk).norm());
      scale = std::max(scale, uk.norm());
    }
    ASSERT_GT(scale, 0);
    // the GF rows (hat-weighted reads) of both
    const Eigen::Matrix3Xd gf = hat_read(hats, areas, [&](int a) { return Eigen::Vector3d(u.col(a)); });
    const Eigen::Matrix3Xd gf_ref = hat_read(hats, areas, [&](int a) { return c.u.at(a); });
    Eigen::Matrix3Xd fl = Eigen::Matrix3Xd::Zero(3, lin.nodes.cols());
    for (const auto& [a, w] : lin_hats[c.vertex]) fl(c.direction, a) += w;
    const Eigen::Matrix3Xd ul = solve_dirichlet(Kl, ref.held, Eigen::Matrix3Xd::Zero(3, ref.held.size()), fl);
    const double quad_rms = (gf - gf_ref).norm() / gf_ref.norm();
    const double lin_rms = (ul.leftCols(tm.num_surface_nodes) - gf_ref).norm() / gf_ref.norm();
    std::printf("[ CalculiX C3D10 ] hat of vertex %d, direction %d: quadratic max nodal error %.1e of the largest; "
                "GF rows RMS: quadratic %.1e, linear tets %.3f\n",
                c.vertex, c.direction, err / scale, quad_rms, lin_rms);
    EXPECT_LT(err, 2e-6 * scale);
    EXPECT_LT(quad_rms, 2e-6);
    EXPECT_GT(lin_rms, 0.1);
  }
}

// gf_precompute --element: the order reaches the model's provenance (gf_info prints it);
// a bad value, or --element with BEM, is refused naming the option; partial files of the
// other order are not resumed or merged.
TEST(QuadraticTetTools, ElementOptionReachesTheModelAndBadValuesAreRefused) {
  const std::string out = "/tmp/dgf_quadratic_tool.h5";
  const test::ToolRun pre =
      test::run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --element quadratic --quiet --output " + out);
  ASSERT_EQ(pre.status, 0) << pre.output;
  const test::ToolRun info = test::run(std::string(DGF_GF_INFO) + " " + out);
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("quadratic tetrahedra (10-node)"), std::string::npos) << info.output;
  const test::ToolRun bad = test::run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --element cubic --output " + out);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("element order must be linear or quadratic, got 'cubic'"), std::string::npos) << bad.output;
  const test::ToolRun bem =
      test::run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --method bem --element linear --output " + out);
  EXPECT_NE(bem.status, 0);
  EXPECT_NE(bem.output.find("--element"), std::string::npos) << bem.output;
  std::remove(out.c_str());
  // a partial file (shard) of the other element order is neither resumed nor merged
  const std::string a = "/tmp/dgf_quadratic_shard_a.h5", b = "/tmp/dgf_quadratic_shard_b.h5", merged = "/tmp/dgf_quadratic_merged.h5";
  const std::string pre_cmd = std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet ";
  ASSERT_EQ(test::run(pre_cmd + "--element linear --shard 0/2 --output " + a).status, 0);
  // the default is quadratic
  const test::ToolRun resume = test::run(pre_cmd + "--shard 0/2 --output " + a);
  EXPECT_NE(resume.status, 0);
  EXPECT_NE(resume.output.find("different discretisation (linear tetrahedra vs quadratic tetrahedra (10-node))"),
            std::string::npos)
      << resume.output;
  ASSERT_EQ(test::run(pre_cmd + "--shard 1/2 --output " + b).status, 0);
  const test::ToolRun merge = test::run(std::string(DGF_GF_MERGE) + " " + merged + " " + a + " " + b);
  EXPECT_NE(merge.status, 0);
  EXPECT_NE(merge.output.find("different discretisation"), std::string::npos) << merge.output;
  for (const auto& p : {a, b, merged}) std::remove(p.c_str());
}

// Moving-support columns with quadratic tets: a unit displacement of a fixed vertex moves
// the midside nodes of its held edges by 1/2 (the hat); Xi_pu against a direct solve with
// those values prescribed, and the reactions of a rigid translation of the whole support
// (every column of a direction summed) are zero, since the body moves with it.
TEST(QuadraticTetGF, FixedVertexColumnsMatchDirectSolvesAndRigidSupportMotionIsFree) {
  const TriangleMesh mesh = nodule(1).mesh;
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  opt.element = ElementOrder::Quadratic;
  opt.fixed_columns = true;
  FemSetup setup;
  const GFModel m = precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt, nullptr, &setup);
  ASSERT_TRUE(m.has_fixed_columns());
  const SupportNodes sup = support_nodes(setup.tets, m.fixed);
  const int r = 1, k = 2;  // fixed vertex index, direction
  Eigen::Matrix3Xd values = Eigen::Matrix3Xd::Zero(3, sup.nodes.size());
  for (size_t h = 0; h < sup.nodes.size(); ++h)
    for (const auto& [i, w] : sup.spread[h])
      if (i == r) values(k, h) = w;
  const Eigen::Matrix3Xd u = solve_dirichlet(setup.K, sup.nodes, values, Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols()));
  const Eigen::MatrixXd pu = m.xi_pu.to_double(), uu = m.xi_uu.to_double();
  for (size_t i = 0; i < m.free.size(); ++i) {
    Eigen::Vector3d read = Eigen::Vector3d::Zero();
    for (const auto& [a, w] : setup.hat_loads[m.free[i]]) read += w * u.col(a);
    read /= m.areas(m.free[i]);
    EXPECT_LT((pu.col(3 * r + k).segment<3>(3 * i) - read).norm(), 1e-10 * u.norm());
  }
  Eigen::VectorXd translate = Eigen::VectorXd::Zero(uu.cols());
  for (size_t i = 0; i < m.fixed.size(); ++i) translate(3 * i) = 1;
  EXPECT_LT((uu * translate).norm(), 1e-9 * uu.norm());
  Eigen::VectorXd moved = pu * translate;  // every free vertex moves by e_x
  for (size_t i = 0; i < m.free.size(); ++i) EXPECT_NEAR(moved(3 * i), 1.0, 1e-9);
}
