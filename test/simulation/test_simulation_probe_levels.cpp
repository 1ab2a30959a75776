// Point probes on coarse constraint levels (thesis 5.3): on level 2 of the dense nodule
// (hierarchical GFs summed from its point GFs by the refinement relation, 3.79) and on
// the nodule's file of level-2 hierarchical GFs computed directly by FEM (3.83), the same
// probe pose must give the same force: two independent computations of one problem.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "deformable_gf/io/model_file.h"
#include "sim_fixture.h"

namespace deformable_gf {
namespace {

using test::probe_config;

// The probe `depth` [m] below the top vertex, a little off it (inside a coarse patch).
Eigen::Isometry3d probe_pose(const GFModel& m, double depth) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = test::top_point(m) + Eigen::Vector3d(0.0021, 0.0013, -depth);
  return pose;
}

Eigen::Vector3d probe_force(Simulation& sim, double depth, double t) {
  sim.set_tool_pose(0, probe_pose(sim.model(), depth), t);
  const StepResult r = sim.step(t);
  EXPECT_TRUE(r.solved);
  EXPECT_TRUE(sim.haptic_buffer().tool[0].in_contact);
  return r.tool_force_object[0];
}

TEST(SimulationProbeLevels, CoarseLevelProbeMatchesDirectHierarchicalGFsAndPushes) {
  Simulation fine(probe_config()), coarse(probe_config()), direct(probe_config());
  fine.load_model(test::default_model());
  coarse.load_model(test::default_model());
  coarse.set_constraint_level(2);
  direct.load_model(DGF_TEST_MODELS "/nodule_h2.h5");
  ASSERT_EQ(direct.finest_level(), 2);
  const double d = 0.001;
  const Eigen::Vector3d ff = probe_force(fine, d, 0), fc = probe_force(coarse, d, 0), fd = probe_force(direct, d, 0);
  EXPECT_EQ(coarse.level(), 2);
  // pushes the probe out of the object (up, at the top) on every level
  for (const Eigen::Vector3d& f : {ff, fc, fd}) EXPECT_GT(f.z(), 0.9 * f.norm()) << f.transpose();
  // the two level-2 computations agree (float32 GFs in both files)
  EXPECT_LT((fc - fd).norm(), 1e-4 * fc.norm()) << fc.transpose() << " vs " << fd.transpose();
  // and the level matters: coarse constraints are a different (stiffer) problem
  EXPECT_GT((fc - ff).norm(), 0.01 * ff.norm());
  // deeper, more force, still the same on both level-2 computations
  const Eigen::Vector3d fc2 = probe_force(coarse, 2 * d, 1), fd2 = probe_force(direct, 2 * d, 1);
  EXPECT_GT(fc2.z(), 1.5 * fc.z());
  EXPECT_LT((fc2 - fd2).norm(), 1e-4 * fc2.norm());
  // the deformation is the level's, the same from both
  const Eigen::Matrix3Xd uc = coarse.deformation(), ud = direct.deformation();
  EXPECT_GT(uc.norm(), 0);
  EXPECT_LT((uc - ud).norm(), 1e-4 * uc.norm());
}

TEST(SimulationProbeLevels, StiffnessQueryUsesTheLevelInForce) {
  Simulation fine(probe_config()), direct(probe_config());
  fine.load_model(test::default_model());
  direct.load_model(DGF_TEST_MODELS "/nodule_h2.h5");
  const Eigen::Vector3d x = probe_pose(fine.model(), 0).translation();
  const auto qf = fine.stiffness(x), qd = direct.stiffness(x);
  ASSERT_TRUE(qf && qd);
  EXPECT_LT((qf->surface_point - qd->surface_point).norm(), 1e-12);
  // symmetric positive definite on both, and different: level 2 against point masks
  for (const Eigen::Matrix3d& K : {qf->stiffness, qd->stiffness}) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (K + K.transpose()));
    EXPECT_GT(es.eigenvalues().minCoeff(), 0);
  }
  EXPECT_GT((qf->stiffness - qd->stiffness).norm(), 0.01 * qf->stiffness.norm());
}

}  // namespace
}  // namespace deformable_gf
