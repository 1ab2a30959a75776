// Sticking contact at a coarse constraint level: pressing deeper never lowers the force.
// A stuck vertex keeps the tangential displacement it had when it came into contact; held
// at zero tangential displacement instead, a ring of level-2 nodes entering contact pulls
// the surface near the first contact back through its wide hats, and the force of this
// press drops by about a sixth (the test fails so).
#include <gtest/gtest.h>

#include "sim_fixture.h"

using namespace deformable_gf;

TEST(SimulationSticking, CoarseLevelForceGrowsWithDepth) {
  struct Case {
    const char* name;
    std::shared_ptr<const GFModel> model;
    int level;  // -1: the model's finest
  };
  const auto h2 = std::make_shared<const GFModel>(load_model(std::string(DGF_TEST_MODELS) + "/nodule_h2.h5"));
  const std::vector<Case> cases = {{"dense, level 2", test::default_model(), 2},
                                   {"dense, finest level", test::default_model(), -1},
                                   {"hierarchical GFs of level 2", h2, -1}};
  constexpr double r = 0.008;  // [m] the probe of config/tools_probe.yaml
  for (const Case& k : cases)
    for (double dx : {0.0, 0.0007, 0.002, 0.004}) {
      SimulationConfig c = test::sphere_config();
      c.tools[0].parts[0].shape = RigidTool::sphere(r);
      c.contact_mode = ContactMode::Sticking;
      Simulation sim(c);
      sim.load_model(k.model);
      if (k.level >= 0) sim.set_constraint_level(k.level);
      const GFModel& m = sim.model();
      double running = 0, t = 0;
      int in_contact = 0;
      for (double depth = 0.0002; depth <= 0.008 + 1e-12; depth += 0.0002, t += 0.01) {
        Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // the ball's lowest point `depth` below the top
        pose.translation() = test::top_point(m) + Eigen::Vector3d(dx, 0, r - depth);
        sim.set_tool_pose(0, pose, t);
        const StepResult s = sim.step(t);
        ASSERT_TRUE(s.solved);
        if (sim.contact().vertices.empty()) continue;
        ++in_contact;
        const double fz = s.tool_force_object[0].z();
        EXPECT_TRUE(sim.contact().converged) << k.name << ", dx " << dx << ", depth " << depth;
        EXPECT_GT(fz, 0) << k.name << ", dx " << dx << ", depth " << depth;
        EXPECT_GE(fz, running * (1 - 1e-9)) << "the force fell: " << k.name << ", dx " << dx << ", depth " << depth;
        running = std::max(running, fz);
      }
      EXPECT_GT(in_contact, 10) << k.name;
    }
}
