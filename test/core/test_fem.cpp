#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using namespace deformable_gf;


TEST(FemPatchTest, UniformStretchIsReproducedExactly) {
  const TriangleMesh surface = nodule(3, 0.5).mesh;
  TetOptions opt;
  opt.max_volume = 2e-4;  // forces interior nodes
  const TetMesh tm = tetrahedralize_surface(surface, opt);
  ASSERT_GT(tm.nodes.cols(), tm.num_surface_nodes + 20) << "TetGen added too few interior nodes";
  const double G = 1.0, nu = 0.3;
  const Eigen::SparseMatrix<double> K = assemble_stiffness(tm, G, nu);
  // Linear field u = H x (stretch plus shear), prescribed on all boundary nodes.
  Eigen::Matrix3d H;
  H << 1e-3, 2e-4, 0, 0, -3e-4, 1e-4, 5e-5, 0, 2e-3;
  std::vector<int> boundary;  // all surface nodes; the interior nodes are solved for
  for (int i = 0; i < tm.num_surface_nodes; ++i) boundary.push_back(i);
  Eigen::Matrix3Xd values(3, boundary.size());
  for (size_t i = 0; i < boundary.size(); ++i) values.col(i) = H * tm.nodes.col(boundary[i]);
  const Eigen::Matrix3Xd u =
      solve_dirichlet(K, boundary, values, Eigen::Matrix3Xd::Zero(3, tm.nodes.cols()));
  const Eigen::Matrix3Xd exact = H * tm.nodes;
  EXPECT_LT((u - exact).cwiseAbs().maxCoeff(), 1e-12);
  // Uniform stress sigma = D eps with eps from the symmetric part of H.
  Eigen::Matrix<double, 6, 1> eps;
  eps << H(0, 0), H(1, 1), H(2, 2), H(0, 1) + H(1, 0), H(1, 2) + H(2, 1), H(2, 0) + H(0, 2);
  const Eigen::Matrix<double, 6, 1> sigma = isotropic_elasticity(G, nu) * eps;
  const auto s = tet_stresses(tm, G, nu, u);
  for (int t = 0; t < s.cols(); ++t) EXPECT_LT((s.col(t) - sigma).norm(), 1e-10 * sigma.norm()) << "tet " << t;
  // Analytic check of the elasticity matrix itself: sigma_xx for uniaxial strain.
  EXPECT_NEAR(sigma(0), 2 * G * (eps(0) + nu / (1 - 2 * nu) * (eps(0) + eps(1) + eps(2))), 1e-15);
}

TEST(FemPrecompute, TheDefaultVolumeBoundIsARegularTetrahedronOnTheMeanEdge) {
  // a regular tetrahedron's own surface: every edge is the mean edge, so the bound is its volume
  TriangleMesh tet;
  tet.vertices.resize(3, 4);
  tet.vertices << 1, 1, -1, -1, 1, -1, 1, -1, 1, -1, -1, 1;  // edge 2 sqrt(2)
  tet.faces.resize(3, 4);
  tet.faces << 0, 0, 0, 1, 1, 2, 3, 2, 2, 3, 1, 3;
  const Eigen::Matrix3d edges = tet.vertices.rightCols<3>().colwise() - tet.vertices.col(0);
  EXPECT_NEAR(default_max_volume(tet), std::abs(edges.determinant()) / 6, 1e-12);
  EXPECT_NEAR(default_max_volume(tet), 8.0 / 3, 1e-12);
  EXPECT_NEAR(default_max_volume(tet, ElementOrder::Linear), 8.0 / 3, 1e-12);
  EXPECT_NEAR(default_max_volume(tet, ElementOrder::Quadratic), kQuadraticInteriorCoarsening * 8.0 / 3, 1e-12);
  // and precompute_fem's max_volume = 0 meshes with that bound, for either element
  const TriangleMesh s = nodule(2).mesh;
  const std::vector<int> fixed = select_bottom_fraction(s, 2, 0.15);
  for (ElementOrder order : {ElementOrder::Linear, ElementOrder::Quadratic}) {
    FemOptions by_default_opt, given;
    by_default_opt.element = given.element = order;
    given.tet.max_volume = default_max_volume(s, order);
    FemReport by_default, explicitly;
    precompute_fem(s, fixed, 0.4, by_default_opt, &by_default);
    precompute_fem(s, fixed, 0.4, given, &explicitly);
    EXPECT_EQ(by_default.tets, explicitly.tets) << element_order_name(order);
    EXPECT_EQ(by_default.tet_nodes, explicitly.tet_nodes) << element_order_name(order);
  }
  // quadratic is the default: the loop's quadratic options are {} and meshed as given
  EXPECT_EQ(FemOptions{}.element, ElementOrder::Quadratic);
}

TEST(FemPrecompute, GreensFunctionsAreReciprocalBeforeFloatStorage) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  Eigen::MatrixXd flex = xi;  // Xi_ij / a_j = (K^-1)_ij: symmetric (Maxwell-Betti)
  for (size_t j = 0; j < m.free.size(); ++j) flex.middleCols<3>(3 * j) /= m.areas(m.free[j]);
  EXPECT_LT((flex - flex.transpose()).norm(), 1e-10 * flex.norm());
  // and positive definite (the free surface flexibility of a supported body)
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (flex + flex.transpose()));
  EXPECT_GT(es.eigenvalues().minCoeff(), 0);
}

TEST(FemPrecompute, SupportReactionsBalanceTheUnitLoad) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  EXPECT_LT(test::worst_support_imbalance(m), 1e-9);
}

TEST(FemPrecompute, ColumnsEqualFreshDirectSolves) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const int j = 17, k = 2;  // free vertex index, direction
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  forces(k, m.free[j]) = m.areas(m.free[j]);
  const Eigen::Matrix3Xd u =
      solve_dirichlet(f.setup.K, m.fixed, Eigen::Matrix3Xd::Zero(3, m.fixed.size()), forces);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (size_t i = 0; i < m.free.size(); ++i)
    EXPECT_LT((xi.col(3 * j + k).segment<3>(3 * i) - u.col(m.free[i])).norm(), 1e-10 * u.norm());
}

TEST(FemPrecompute, BadInputIsRefusedWithAReason) {
  const TriangleMesh mesh = nodule(1).mesh;
  try {
    precompute_fem(mesh, {}, 0.4);
    FAIL() << "empty fixed region accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fixed region is empty"), std::string::npos);
  }
  EXPECT_THROW(precompute_fem(mesh, {0, 1000}, 0.4), std::invalid_argument);
  EXPECT_THROW(precompute_fem(mesh, {0}, 0.5), std::invalid_argument);
  TriangleMesh open = mesh;
  open.faces.conservativeResize(3, open.faces.cols() - 1);
  try {
    precompute_fem(open, {0}, 0.4);
    FAIL() << "open mesh accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("open mesh"), std::string::npos);
  }
}
