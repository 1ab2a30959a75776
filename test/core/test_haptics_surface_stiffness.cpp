// Surface stiffness by barycentric interpolation (eq. 4.33) and the point-load
// deformation (eq. 4.34) against direct FEM solves.
#include <gtest/gtest.h>

#include "deformable_gf/haptics/surface_stiffness.h"
#include "deformable_gf/haptics/vertex_stiffness.h"
#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

int triangle_with(const GFModel& m, int fixed_corners) {
  for (int t = 0; t < m.mesh.num_faces(); ++t) {
    int n = 0;
    for (int k = 0; k < 3; ++k) n += !m.is_free(m.mesh.faces(k, t));
    if (n == fixed_corners) return t;
  }
  return -1;
}

}  // namespace

TEST(HapticSurfaceStiffness, InterpolationReproducesCornersAndIsLinearInBetween) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const SurfaceStiffnessModel sm(f.model, 1e4, 0.02, 1e4);
  const GFModel& m = *f.model;
  for (int t : {0, triangle_with(m, 0), triangle_with(m, 1)}) {
    ASSERT_GE(t, 0);
    for (int k = 0; k < 3; ++k) {
      SurfacePoint corner{t, Eigen::Vector3d::Zero()};
      corner.bary(k) = 1;
      EXPECT_EQ(sm.stiffness(corner), sm.vertex_stiffness()[m.mesh.faces(k, t)]) << "triangle " << t;
    }
    // Along a segment between two interior points the stiffness is affine in the parameter.
    const Eigen::Vector3d b0(0.7, 0.2, 0.1), b1(0.1, 0.3, 0.6);
    const Eigen::Matrix3d K0 = sm.stiffness({t, b0}), K1 = sm.stiffness({t, b1});
    for (double s : {0.25, 0.5, 0.9}) {
      const Eigen::Matrix3d Ks = sm.stiffness({t, (1 - s) * b0 + s * b1});
      EXPECT_LT((Ks - ((1 - s) * K0 + s * K1)).norm(), 1e-12 * K0.norm());
    }
    // And equal to the hand-weighted sum of the three vertex stiffnesses.
    const auto c = m.mesh.faces.col(t);
    const Eigen::Matrix3d expected = 0.7 * sm.vertex_stiffness()[c(0)] + 0.2 * sm.vertex_stiffness()[c(1)] +
                                     0.1 * sm.vertex_stiffness()[c(2)];
    EXPECT_LT((K0 - expected).norm(), 1e-12 * expected.norm());
  }
}

TEST(HapticSurfaceStiffness, PointLoadDeformationEqualsTheDirectFemSolve) {
  // Eq. 4.34: barycentric shares b_k f spread by the corner masks. Direct FEM: the same
  // nodal forces sum_k b_k a_j rho^k_j f / G (a share on the support goes into it).
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const double G = 2e4;
  const SurfaceStiffnessModel sm(f.model, G, 0.015, 1e5);
  const Eigen::Vector3d force(0.2, 0.4, -0.8);
  for (int t : {triangle_with(m, 0), triangle_with(m, 1)}) {
    ASSERT_GE(t, 0);
    const SurfacePoint x{t, Eigen::Vector3d(0.5, 0.3, 0.2)};
    Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
    for (int k = 0; k < 3; ++k) {
      const int v = m.mesh.faces(k, t);
      if (!m.is_free(v)) continue;
      const PressureMask& mask = sm.masks()[v];
      for (size_t j = 0; j < mask.vertices.size(); ++j)
        forces.col(mask.vertices[j]) += x.bary(k) * m.areas(mask.vertices[j]) * mask.density(j) * force / G;
    }
    const Eigen::Matrix3Xd direct =
        solve_dirichlet(f.setup.K, m.fixed, Eigen::Matrix3Xd::Zero(3, m.fixed.size()), forces).leftCols(m.num_vertices()) *
        m.length_scale_m;
    const Eigen::Matrix3Xd u = sm.displacements(x, force);
    EXPECT_LT((u - direct).norm(), 1e-8 * direct.norm()) << "triangle " << t;
  }
  // At a free corner the local model is exact: u_i = K_i^-1 f (eq. 4.25).
  const int t = triangle_with(m, 0);
  const SurfacePoint corner{t, Eigen::Vector3d(0, 1, 0)};
  const int v = m.mesh.faces(1, t);
  const Eigen::Vector3d ui = sm.displacements(corner, force).col(v);
  EXPECT_LT((sm.vertex_stiffness()[v] * ui - force).norm(), 1e-9 * force.norm());
}

TEST(HapticSurfaceStiffness, BadInputIsRefusedWithItsName) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const SurfaceStiffnessModel sm(f.model, 1e4, 0.02, 1e4);
  const Eigen::Vector3d third = Eigen::Vector3d::Constant(1.0 / 3);
  expect_msg([&] { sm.stiffness({-1, third}); }, "triangle id -1 is out of range");
  expect_msg([&] { sm.stiffness({m.mesh.num_faces(), third}); }, "out of range");
  expect_msg([&] { sm.stiffness({0, Eigen::Vector3d(0.5, std::nan(""), 0.5)}); }, "not finite");
  expect_msg([&] { sm.stiffness({0, Eigen::Vector3d(0.5, 0.6, 0.1)}); }, "sum 1");
  expect_msg([&] { sm.stiffness({0, Eigen::Vector3d(1.2, -0.1, -0.1)}); }, ">= 0");
  expect_msg([&] { sm.displacements({0, third}, Eigen::Vector3d(std::nan(""), 0, 0)); }, "force");
  expect_msg([&] { interpolate_stiffness(m.mesh, {}, {0, third}); }, "vertex stiffnesses");
  expect_msg([&] { SurfaceStiffnessModel(f.model, 1e4, 0.0, 1e4); }, "mask radius");
  expect_msg([&] { SurfaceStiffnessModel(f.model, 1e4, 0.02, -1.0); }, "rigid stiffness");
  expect_msg([&] { SurfaceStiffnessModel(f.model, std::nan(""), 0.02, 1e3); }, "shear modulus");
  expect_msg([&] { SurfaceStiffnessModel(nullptr, 1e4, 0.02, 1e3); }, "null model");
}
