// Masked vertex stiffness (thesis 4.2.2) against closed forms and direct FEM solves,
// and its mesh independence (Table 4.1).
#include <gtest/gtest.h>

#include <Eigen/LU>

#include "deformable_gf/haptics/contact_stiffness.h"
#include "deformable_gf/haptics/vertex_stiffness.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

// Displacements [m] from a direct FEM solve (support fixed) with the traction rho_j f
// on the mask vertices, i.e. nondimensional nodal forces a_j rho_j f / G.
Eigen::Matrix3Xd direct_mask_displacements(const test::FemFixture& f, double G, const PressureMask& mask,
                                           const Eigen::Vector3d& force) {
  const GFModel& m = *f.model;
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  for (size_t j = 0; j < mask.vertices.size(); ++j)
    forces.col(mask.vertices[j]) = m.areas(mask.vertices[j]) * mask.density(j) * force / G;
  const Eigen::Matrix3Xd u =
      solve_dirichlet(f.setup.K, m.fixed, Eigen::Matrix3Xd::Zero(3, m.fixed.size()), forces);
  return u.leftCols(m.num_vertices()) * m.length_scale_m;
}

int top_vertex(const GFModel& m) {
  int best = 0;
  for (int v = 1; v < m.num_vertices(); ++v)
    if (m.mesh.vertices(2, v) > m.mesh.vertices(2, best)) best = v;
  return best;
}

}  // namespace

TEST(HapticVertexStiffness, SingleVertexMaskIsTheOneVertexContactStiffness) {
  // M_i = {i}, rho = 1 / a_i: K^E_i = a_i Xi_ii^-1 (4.29 reduces to 4.13).
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 2e4;
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (int j : {2, 20}) {
    const int v = m.free[j];
    const Eigen::Matrix3d closed = G * m.length_scale_m * m.areas(v) * xi.block<3, 3>(3 * j, 3 * j).inverse();
    const Eigen::Matrix3d K = elastic_vertex_stiffness(m, G, v, single_vertex_mask(m, v));
    EXPECT_LT((K - closed).norm(), 1e-10 * closed.norm());
    EXPECT_LT((K - contact_stiffness(m, G, {v})).norm(), 1e-10 * closed.norm());
  }
}

TEST(HapticVertexStiffness, MaskedStiffnessAndDisplacementsEqualTheDirectFemSolve) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 1.2e4;
  const int v = top_vertex(m);
  const PressureMask mask = vertex_pressure_mask(m, v, 0.02);
  ASSERT_GT(mask.vertices.size(), 5u);
  const Eigen::Vector3d force(0.3, -0.2, -1.0);
  const Eigen::Matrix3Xd direct = direct_mask_displacements(f, G, mask, force);
  const Eigen::Matrix3Xd u = mask_load_displacements(m, G, mask, force);  // eq. 4.30
  EXPECT_LT((u - direct).norm(), 1e-8 * direct.norm());
  // f = K^E_i u_i (eq. 4.25, 4.29), u_i from the direct solve.
  const Eigen::Matrix3d K = elastic_vertex_stiffness(m, G, v, mask);
  EXPECT_LT((K * direct.col(v) - force).norm(), 1e-8 * force.norm());
  // Positive work on the object (eq. 4.26).
  EXPECT_GT(direct.col(v).dot(force), 0.0);
}

TEST(HapticVertexStiffness, MaskedStiffnessIsMeshIndependentWhereSingleVertexStiffnessIsNot) {
  // Thesis Table 4.1: at the top vertex, single-vertex |K|_F falls with refinement while
  // the masked one (linear sphere, radius = mean edge length of the coarsest mesh of the
  // series, level 1 as in the table) settles. Measured (G = 1e4 Pa, float32 GFs):
  // single 203.0 -> 107.8 N/m (ratio 0.531; mean edge ratio 0.484), masked with
  // r = 0.0233 m 660.2 -> 612.3 N/m (ratio 0.928). Part of the remaining change is the
  // FEM discretisation itself (tetrahedra as large as the surface triangles).
  const auto& f2 = test::nodule_fixture(2, GFPrecision::Float32);
  const auto& f3 = test::nodule_fixture(3, GFPrecision::Float32);
  const double G = 1e4;
  const double radius = mean_edge_length(nodule(1).mesh);  // nodule() is in metres
  auto norms = [&](const GFModel& m) {
    const int v = top_vertex(m);
    return std::make_pair(elastic_vertex_stiffness(m, G, v, single_vertex_mask(m, v)).norm(),
                          elastic_vertex_stiffness(m, G, v, vertex_pressure_mask(m, v, radius)).norm());
  };
  const auto [single2, masked2] = norms(*f2.model);
  const auto [single3, masked3] = norms(*f3.model);
  const double edge_ratio = (mean_edge_length(f3.model->mesh) * f3.model->length_scale_m) /
                            (mean_edge_length(f2.model->mesh) * f2.model->length_scale_m);
  std::printf("[ info ] top vertex |K|_F [N/m]: single %.3f -> %.3f (ratio %.3f, edge ratio %.3f), "
              "masked (r = %.4f m) %.3f -> %.3f (ratio %.3f)\n",
              single2, single3, single3 / single2, edge_ratio, radius, masked2, masked3, masked3 / masked2);
  EXPECT_LT(single3 / single2, 0.75);
  EXPECT_LT(std::abs(masked3 / masked2 - 1.0), 0.15);
}

TEST(HapticVertexStiffness, SupportVerticesAreRigid) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const std::vector<PressureMask> masks = vertex_pressure_masks(m, 0.02);
  const std::vector<Eigen::Matrix3d> K = vertex_stiffnesses(m, 1e4, masks, 5e3);
  ASSERT_EQ(K.size(), static_cast<size_t>(m.num_vertices()));
  for (int v : m.fixed) {
    EXPECT_TRUE(masks[v].vertices.empty());
    EXPECT_EQ(K[v], 5e3 * Eigen::Matrix3d::Identity()) << "vertex " << v;  // eq. 4.31-4.32
  }
  for (int v : m.free) EXPECT_EQ(K[v], elastic_vertex_stiffness(m, 1e4, v, masks[v])) << "vertex " << v;
}

TEST(HapticVertexStiffness, BadInputIsRefusedWithItsName) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const int v = m.free[0];
  const PressureMask good = vertex_pressure_mask(m, v, 0.02);
  PressureMask with_fixed = good;
  with_fixed.vertices.back() = m.fixed[0];
  PressureMask short_density = good;
  short_density.density.conservativeResize(1);
  PressureMask nan_density = good;
  nan_density.density(0) = std::nan("");
  expect_msg([&] { mask_compliance(m, 1e4, m.fixed[0], good); }, "fixed by the support");
  expect_msg([&] { mask_compliance(m, 1e4, v, with_fixed); }, "fixed by the support");
  expect_msg([&] { mask_compliance(m, 1e4, v, short_density); }, "densities");
  expect_msg([&] { mask_compliance(m, 1e4, v, nan_density); }, "not finite");
  expect_msg([&] { mask_compliance(m, 1e4, v, PressureMask{}); }, "empty pressure mask");
  expect_msg([&] { mask_compliance(m, -5, v, good); }, "shear modulus");
  expect_msg([&] { rigid_vertex_stiffness(0.0); }, "rigid stiffness");
  expect_msg([&] { vertex_stiffnesses(m, 1e4, {}, 1e3); }, "masks for");
  expect_msg([&] { vertex_pressure_masks(m, -1.0); }, "radius");
  expect_msg([&] { mask_load_displacements(m, 1e4, good, Eigen::Vector3d(0, std::nan(""), 0)); }, "force");
}
