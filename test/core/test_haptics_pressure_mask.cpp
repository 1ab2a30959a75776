// Vertex pressure masks (thesis 4.2.1): normalisation, support and shape.
#include <gtest/gtest.h>

#include "deformable_gf/haptics/pressure_mask.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

TEST(HapticPressureMask, LinearSphericalMaskIsNormalisedNonNegativeAndZeroOutsideTheRadius) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m;
  // Centres: a free vertex, the midpoint of an edge, and the highest support vertex
  // (whose neighbourhood mixes fixed and free vertices).
  const int t = 5, a = m.mesh.faces(0, t), b = m.mesh.faces(1, t);
  int top_fixed = m.fixed[0];
  for (int v : m.fixed)
    if (m.mesh.vertices(2, v) > m.mesh.vertices(2, top_fixed)) top_fixed = v;
  const Eigen::Vector3d lo_centre = m.mesh.vertices.col(top_fixed) * L;
  for (const auto& [centre, r] :
       {std::make_pair(Eigen::Vector3d(m.mesh.vertices.col(m.free[10]) * L), 0.012),
        std::make_pair(Eigen::Vector3d(0.5 * (m.mesh.vertices.col(a) + m.mesh.vertices.col(b)) * L), 0.02),
        std::make_pair(lo_centre, 0.015)}) {
    const PressureMask mask = spherical_pressure_mask(m, centre, r);
    ASSERT_EQ(mask.density.size(), static_cast<Eigen::Index>(mask.vertices.size()));
    ASSERT_GE(mask.vertices.size(), 2u);
    double a_rho = 0;
    for (size_t j = 0; j < mask.vertices.size(); ++j) a_rho += m.areas(mask.vertices[j]) * L * L * mask.density(j);
    EXPECT_NEAR(a_rho, 1.0, 1e-12);  // eq. 4.21
    EXPECT_GT(mask.density.minCoeff(), 0.0);
    // Exactly the free vertices within r, with density proportional to 1 - d / r (eq. 4.24).
    std::vector<int> inside;
    for (int v = 0; v < m.num_vertices(); ++v)
      if ((m.mesh.vertices.col(v) * L - centre).norm() < r && m.is_free(v)) inside.push_back(v);
    EXPECT_EQ(mask.vertices, inside);
    const double d0 = (m.mesh.vertices.col(mask.vertices[0]) * L - centre).norm();
    for (size_t j = 1; j < mask.vertices.size(); ++j) {
      const double dj = (m.mesh.vertices.col(mask.vertices[j]) * L - centre).norm();
      EXPECT_NEAR(mask.density(j) / mask.density(0), (1 - dj / r) / (1 - d0 / r), 1e-12);
    }
  }
  // Near the support some vertices within r are fixed and must carry no pressure (eq. 4.22).
  int fixed_inside = 0;
  for (int v : m.fixed) fixed_inside += (m.mesh.vertices.col(v) * L - lo_centre).norm() < 0.015;
  EXPECT_GT(fixed_inside, 0);
}

TEST(HapticPressureMask, VertexMaskContainsItsVertexAndSingleVertexMaskIsOneOverArea) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const double L = m.length_scale_m;
  const int v = m.free[3];
  const PressureMask mask = vertex_pressure_mask(m, v, 0.03);
  EXPECT_NE(std::find(mask.vertices.begin(), mask.vertices.end(), v), mask.vertices.end());
  EXPECT_GT(mask.vertices.size(), 3u);
  // Largest density at the centre vertex (the functional peaks there).
  const size_t at = std::find(mask.vertices.begin(), mask.vertices.end(), v) - mask.vertices.begin();
  EXPECT_EQ(mask.density.maxCoeff(), mask.density(at));
  const PressureMask one = single_vertex_mask(m, v);
  ASSERT_EQ(one.vertices, std::vector<int>{v});
  EXPECT_NEAR(one.density(0) * m.areas(v) * L * L, 1.0, 1e-14);
  // A radius below the distance to any neighbour leaves the single-vertex limit.
  const PressureMask tiny = vertex_pressure_mask(m, v, 1e-5);
  EXPECT_EQ(tiny.vertices, one.vertices);
  EXPECT_NEAR(tiny.density(0), one.density(0), 1e-9 * one.density(0));
}

TEST(HapticPressureMask, BadInputIsRefusedWithItsName) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  const Eigen::Vector3d c(0, 0, 0.05);
  expect_msg([&] { spherical_pressure_mask(m, c, 0.0); }, "radius");
  expect_msg([&] { spherical_pressure_mask(m, c, -0.01); }, "radius");
  expect_msg([&] { spherical_pressure_mask(m, c, std::nan("")); }, "radius");
  expect_msg([&] { spherical_pressure_mask(m, Eigen::Vector3d(0, std::nan(""), 0), 0.01); }, "center");
  expect_msg([&] { spherical_pressure_mask(m, Eigen::Vector3d(1, 1, 1), 0.01); }, "no free vertex");
  expect_msg([&] { vertex_pressure_mask(m, m.fixed[0], 0.01); }, "fixed by the support");
  expect_msg([&] { vertex_pressure_mask(m, -1, 0.01); }, "out of range");
  expect_msg([&] { single_vertex_mask(m, m.fixed[1]); }, "fixed by the support");
}
