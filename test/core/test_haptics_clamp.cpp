// Haptic clamp (eq. 4.35): never stiffer than k_max in any direction, softer
// stiffnesses untouched.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <random>

#include "deformable_gf/haptics/haptic_clamp.h"
#include "deformable_gf/haptics/surface_stiffness.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

// Extreme eigenvalues of the symmetric part: the stiffness felt along a direction u is
// u^T K u / |u|^2, which lies between them.
Eigen::Vector2d symmetric_range(const Eigen::Matrix3d& K) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (K + K.transpose()));
  return {eig.eigenvalues().minCoeff(), eig.eigenvalues().maxCoeff()};
}

}  // namespace

TEST(HapticClamp, NeverExceedsTheMaximumAndLeavesSofterStiffnessUnchanged) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01;
  const double k_max = 400.0;
  int clamped = 0, kept = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Random stiffness: SPD part plus a skew part, magnitudes from 10 to 10^4 N/m.
    Eigen::Matrix3d A, B;
    for (int i = 0; i < 9; ++i) A.data()[i] = n01(rng), B.data()[i] = n01(rng);
    const double scale = std::pow(10.0, 1.0 + 3.0 * (trial % 20) / 19.0);
    const Eigen::Matrix3d K = scale * (A * A.transpose() + 0.1 * Eigen::Matrix3d::Identity() + 0.2 * (B - B.transpose())) / 3.0;
    const Eigen::Matrix3d KH = clamp_stiffness(K, k_max);
    const double sigma_max = Eigen::JacobiSVD<Eigen::Matrix3d>(K).singularValues()(0);
    const Eigen::Vector2d range = symmetric_range(KH);
    EXPECT_LE(range(1), k_max * (1 + 1e-12));
    EXPECT_GE(range(0), -k_max * (1 + 1e-12));
    if (sigma_max <= k_max) {
      EXPECT_EQ(KH, K);
      ++kept;
    } else {
      // Scaled, not reshaped, and exactly at the bound.
      EXPECT_LT((KH - (k_max / sigma_max) * K).norm(), 1e-12 * KH.norm());
      EXPECT_NEAR(Eigen::JacobiSVD<Eigen::Matrix3d>(KH).singularValues()(0), k_max, 1e-9 * k_max);
      ++clamped;
    }
  }
  EXPECT_GT(clamped, 20);
  EXPECT_GT(kept, 20);
}

TEST(HapticClamp, InterpolatedHapticSurfaceStiffnessStaysBelowTheRigidStiffness) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float32);
  const GFModel& m = *f.model;
  // k_rigid between the softest and stiffest vertex: some vertices clamped, some not.
  const SurfaceStiffnessModel probe(f.model, 1e4, 0.02, 1e9);
  std::vector<double> norms;
  for (int v : m.free) norms.push_back(stiffness_norm(probe.vertex_stiffness()[v]));
  std::sort(norms.begin(), norms.end());
  const double k_rigid = norms[norms.size() / 2];
  const SurfaceStiffnessModel sm(f.model, 1e4, 0.02, k_rigid);
  int changed = 0;
  for (int v : m.free) {
    const bool soft = stiffness_norm(sm.vertex_stiffness()[v]) <= k_rigid;
    if (soft) {
      EXPECT_EQ(sm.haptic_vertex_stiffness()[v], sm.vertex_stiffness()[v]);
    }
    changed += !soft;
  }
  EXPECT_GT(changed, 0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u01;
  for (int trial = 0; trial < 300; ++trial) {
    Eigen::Vector3d b(u01(rng), u01(rng), u01(rng));
    b /= b.sum();
    const SurfacePoint x{static_cast<int>(trial % m.mesh.num_faces()), b};
    const Eigen::Vector2d range = symmetric_range(sm.haptic_stiffness(x));
    EXPECT_LE(range(1), k_rigid * (1 + 1e-9));
    EXPECT_GE(range(0), -k_rigid * (1 + 1e-9));
  }
}

TEST(HapticClamp, BadInputIsRefusedWithItsName) {
  const Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  expect_msg([&] { clamp_stiffness(K, 0.0); }, "k_max");
  expect_msg([&] { clamp_stiffness(K, std::nan("")); }, "k_max");
  Eigen::Matrix3d bad = K;
  bad(1, 2) = std::nan("");
  expect_msg([&] { clamp_stiffness(bad, 1.0); }, "not finite");
  expect_msg([&] { clamp_stiffnesses({K, bad}, 1.0); }, "entry 1");
}
