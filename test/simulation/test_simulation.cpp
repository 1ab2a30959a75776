// Simulation without ROS: a sphere pressed into the default model, checked against the
// CMA solved directly (CapacitanceSolver), analytic sphere gaps and static equilibrium;
// stale and refused tools; prescribed displacements and the deformation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>

#include "deformable_gf/mesh/triangle_mesh.h"
#include "sim_fixture.h"

using namespace deformable_gf;
using test::default_model;
using test::pressed;

namespace {

// The frictionless contact of `sim`'s last step solved again by a fresh CMA: every
// contact vertex held at its gap along its rest normal (thesis 5.3, eq. 2.36).
ContactSolution direct_solve(const Simulation& sim) {
  const GFModel& m = sim.model();
  const ContactResult& c = sim.contact();
  const Eigen::Matrix3Xd normals = vertex_normals(m.mesh);
  Eigen::Matrix3Xd n(3, c.vertices.size());
  Eigen::VectorXd gap(c.vertices.size());
  for (size_t i = 0; i < c.vertices.size(); ++i) {
    n.col(i) = normals.col(c.vertices[i]);
    gap(i) = c.gaps[i];
  }
  CapacitanceSolver direct(sim.model_ptr(), sim.config().shear_modulus);
  direct.set_constraints({}, c.vertices, n);
  return direct.solve(Eigen::Matrix3Xd(3, 0), gap, {}, Eigen::Matrix3Xd());
}

}  // namespace

TEST(Simulation, SphereForceOpposesPenetrationGrowsWithDepthAndEqualsTheDirectCMA) {
  Simulation sim(test::sphere_config());
  sim.load_model(default_model());
  const GFModel& m = sim.model();
  const double L = m.length_scale_m;
  const Eigen::Matrix3Xd normals = vertex_normals(m.mesh);
  double previous = 0;
  double t = 0;
  for (double depth : {0.0005, 0.001, 0.0015, 0.002, 0.0025}) {
    const Eigen::Isometry3d pose = pressed(m, depth);
    sim.set_tool_pose(0, pose, t);
    const StepResult r = sim.step(t);
    t += 0.01;
    ASSERT_TRUE(r.solved);
    EXPECT_EQ(r.level, sim.finest_level());
    const ContactResult& c = sim.contact();
    ASSERT_FALSE(c.vertices.empty()) << depth;
    EXPECT_TRUE(c.converged);
    // the gaps are the sphere's, computed without Bullet
    for (size_t i = 0; i < c.vertices.size(); ++i)
      EXPECT_NEAR(c.gaps[i], test::sphere_gap(L * m.mesh.vertices.col(c.vertices[i]), normals.col(c.vertices[i]),
                                             pose.translation(), test::kRadius), 1e-9);
    const Eigen::Vector3d F = r.tool_force_object[0];
    // pushed down into the object, the tool is pushed back up
    EXPECT_GT(F.z(), 0.0) << depth;
    EXPECT_GT(F.z(), 0.9 * F.norm()) << depth;
    EXPECT_GT(F.norm(), previous) << depth;
    previous = F.norm();
    // the reaction on the tool equals minus the force of a fresh CMA solve on the object
    const ContactSolution d = direct_solve(sim);
    EXPECT_LT((F + d.force).norm(), 1e-9 * d.force.norm()) << depth;
    // torque about the tool origin, lever arms from the rest contact points (linear theory)
    Eigen::Vector3d tau = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < d.constrained.size(); ++i)
      tau += (L * m.mesh.vertices.col(d.constrained[i]) - pose.translation()).cross(-d.nodal_forces.col(i));
    EXPECT_LT((r.tool_torque_object[0] - tau).norm(), 1e-9 * d.force.norm() * test::kRadius) << depth;
    // the tool frame is the object frame here (identity rotation)
    EXPECT_LT((r.tool_force[0] - F).norm(), 1e-15 * F.norm());
    // the haptic buffer renders the same force at the solve pose
    const HapticBuffer& b = sim.haptic_buffer();
    EXPECT_TRUE(b.tool[0].in_contact);
    EXPECT_LT((b.tool[0].f0 - F).norm(), 1e-12 * F.norm());
    // the object's total force is the contacts' (eq. 4.11)
    EXPECT_LT((sim.solution().force + F).norm(), 1e-9 * F.norm());
  }
}

TEST(Simulation, ContactReportBalancesAndGivesTheStiffnessOfTheContact) {
  const auto p = test::pressed_simulation(test::sphere_config(), 0.002);
  Simulation& sim = *p;
  const ContactReport r = sim.contact_report();
  ASSERT_EQ(r.tool_names, std::vector<std::string>{"ball"});
  ASSERT_FALSE(r.vertex_ids.empty());
  ASSERT_EQ(r.vertex_forces.cols(), static_cast<Eigen::Index>(r.vertex_ids.size()));
  // the nodal forces on the object balance the force on the tool (Newton's third law)
  const Eigen::Vector3d on_object = r.vertex_forces.rowwise().sum();
  EXPECT_LT((on_object + r.tool_force[0]).norm(), 1e-9 * on_object.norm());
  EXPECT_GT(r.tool_force[0].z(), 0);
  ASSERT_EQ(r.contact_stiffness.rows(), 3);
  ASSERT_EQ(r.tool_stiffness.rows(), 3);
  const Eigen::Matrix3d KT = r.tool_stiffness;
  EXPECT_LT((KT - KT.transpose()).norm(), 1e-6 * KT.norm());  // frictionless FEM: symmetric
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (KT + KT.transpose()));
  EXPECT_GE(es.eigenvalues().minCoeff(), -1e-9 * KT.norm());  // never pulls
}

TEST(Simulation, RotatedToolReportsItsWrenchInTheToolFrame) {
  Simulation sim(test::sphere_config());
  sim.load_model(default_model());
  Eigen::Isometry3d pose = pressed(sim.model(), 0.0015);
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  sim.set_tool_pose(0, pose, 0);
  const StepResult r = sim.step(0);
  ASSERT_TRUE(r.solved);
  const Eigen::Vector3d F = r.tool_force_object[0];
  ASSERT_GT(F.norm(), 0);
  EXPECT_LT((pose.linear() * r.tool_force[0] - F).norm(), 1e-12 * F.norm());
  EXPECT_LT((pose.linear() * r.tool_torque[0] - r.tool_torque_object[0]).norm(), 1e-12 * F.norm());
}

TEST(Simulation, SupportWrenchBalancesTheContactForce) {
  const auto p = test::pressed_simulation(test::sphere_config(), 0.002);
  const Simulation& sim = *p;
  const ContactSolution& sol = sim.solution();
  ASSERT_GT(sol.force.norm(), 0);
  // a static body: the force and torque the contacts exert on it reach the support
  // (contact + support reaction = 0, the support feels what the contacts push with)
  const SupportWrench s = sim.support_wrench();
  const double tol = 1e-5;  // the default model's GFs are float32
  EXPECT_LT((s.force - sol.force).norm(), tol * sol.force.norm());
  const double lever = sim.object_extent_m().norm();
  EXPECT_LT((s.torque - sol.torque).norm(), tol * sol.force.norm() * lever);
}

TEST(Simulation, StaleToolLeavesTheContactAndComesBack) {
  SimulationConfig c = test::sphere_config();
  c.pose_timeout = 0.1;
  const auto p = test::pressed_simulation(c, 0.002);
  Simulation& sim = *p;
  EXPECT_FALSE(sim.tool_stale(0));
  StepResult r = sim.step(0.08);  // nothing changed, still fresh
  EXPECT_FALSE(r.solved);
  r = sim.step(0.2);  // 0.2 s without a pose
  ASSERT_TRUE(r.solved);
  EXPECT_TRUE(sim.tool_stale(0));
  EXPECT_TRUE(sim.solution().constrained.empty());
  EXPECT_EQ(r.tool_force_object[0].norm(), 0.0);
  EXPECT_FALSE(sim.haptic_buffer().tool[0].in_contact);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("tool 'ball': no pose for"), std::string::npos) << r.warnings[0];
  auto value = [](const Diagnostics& d, const std::string& key) {
    for (const auto& kv : d.values)
      if (kv.first == key) return kv.second;
    return std::string("missing");
  };
  Diagnostics d = sim.diagnostics();
  EXPECT_EQ(value(d, "tool 'ball' pose").rfind("stale", 0), 0u);
  EXPECT_EQ(value(d, "stale tools"), "ball");
  ASSERT_FALSE(d.problems.empty());
  EXPECT_EQ(d.problems.front(), "stale tool pose: ball");
  sim.set_tool_pose(0, pressed(sim.model(), 0.002), 0.25);
  r = sim.step(0.26);
  ASSERT_TRUE(r.solved);
  EXPECT_FALSE(sim.tool_stale(0));
  EXPECT_GT(r.tool_force_object[0].z(), 0);
  d = sim.diagnostics();
  EXPECT_EQ(value(d, "tool 'ball' pose"), "fresh");
  EXPECT_TRUE(d.problems.empty());
  // the haptic loop's own timeout (stale_elsewhere) makes it stale too
  d = sim.diagnostics({true});
  EXPECT_EQ(value(d, "stale tools"), "ball");
}

TEST(Simulation, RefusedPosesAndFramesKeepTheLastGoodState) {
  SimulationConfig c = test::sphere_config();
  c.max_penetration = 0.004;
  Simulation sim(c);
  sim.load_model(default_model());
  const Eigen::Isometry3d good = pressed(sim.model(), 0.0015);
  sim.set_tool_pose(0, good, 0);
  const StepResult r0 = sim.step(0);
  const Eigen::Vector3d F0 = r0.tool_force[0];
  const std::vector<int> S0 = sim.solution().constrained;
  ASSERT_GT(F0.norm(), 0);

  // far away (a unit error) or not finite: refused at once, the last good pose stays
  Eigen::Isometry3d far = good;
  far.translation().x() = 1e6;
  EXPECT_THROW(sim.set_tool_pose(0, far, 0.01), std::invalid_argument);
  Eigen::Isometry3d nan = good;
  nan.translation().y() = std::nan("");
  EXPECT_THROW(sim.set_tool_pose(0, nan, 0.01), std::invalid_argument);
  EXPECT_TRUE(sim.tool_pose(0).isApprox(good));
  EXPECT_FALSE(sim.step(0.01).solved);
  EXPECT_THROW(sim.set_tool_pose(3, good, 0.01), std::invalid_argument);

  // deeper than max_penetration: the frame is refused
  sim.set_tool_pose(0, pressed(sim.model(), 0.006), 0.02);
  try {
    sim.step(0.02);
    ADD_FAILURE() << "a tool 6 mm deep was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_penetration"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.solution().constrained, S0);
  EXPECT_EQ(sim.tool_force()[0], F0);
  EXPECT_EQ(sim.level(), sim.finest_level());
  // the haptic loop holds the last good force, without stiffness
  const HapticBuffer& held = sim.haptic_buffer();
  EXPECT_TRUE(held.tool[0].in_contact);
  EXPECT_LT((held.tool[0].f0 - r0.tool_force_object[0]).norm(), 1e-15);
  EXPECT_EQ(held.K[0].norm(), 0.0);
  const SimulationCounters n = sim.counters();
  EXPECT_EQ(n.rejected, 1);
  EXPECT_EQ(n.refused_poses, 3);  // far, NaN and deep

  // back to a good pose: solved again from the last good state
  sim.set_tool_pose(0, good, 0.03);
  const StepResult r1 = sim.step(0.03);
  ASSERT_TRUE(r1.solved);
  EXPECT_LT((r1.tool_force[0] - F0).norm(), 1e-9 * F0.norm());
}

TEST(Simulation, PrescribedDisplacementsEqualTheDirectCMAAndBadFramesAreRefused) {
  Simulation tools(test::sphere_config());
  tools.load_model(default_model());
  EXPECT_THROW(tools.set_prescribed_contacts({0}, Eigen::Matrix3Xd::Zero(3, 1)), std::invalid_argument);

  Simulation sim{SimulationConfig()};
  sim.load_model(default_model());
  const GFModel& m = sim.model();
  std::vector<int> S = {m.free[0], m.free[5], m.free[9]};
  const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 3, -4e-4);
  const PrescribedResult p = sim.set_prescribed_contacts(S, u);
  EXPECT_TRUE(p.refactored);
  EXPECT_EQ(p.level, sim.finest_level());
  CapacitanceSolver direct(sim.model_ptr(), sim.config().shear_modulus);
  direct.set_constraints(S);
  const ContactSolution d = direct.solve(u);
  EXPECT_LT((sim.solution().force - d.force).norm(), 1e-9 * d.force.norm());
  // the deformation, full (incremental) and selective, is the solver's
  const Eigen::Matrix3Xd full = direct.displacements(d);
  EXPECT_LT((sim.deformation() - full).norm(), 1e-9 * full.norm());

  // refused: a displacement larger than the object, a fixed vertex; the last state stays
  Eigen::Matrix3Xd huge = u;
  huge(2, 1) = -10;
  EXPECT_THROW(sim.set_prescribed_contacts(S, huge), std::invalid_argument);
  EXPECT_THROW(sim.set_prescribed_contacts({m.fixed[0]}, u.leftCols(1)), std::invalid_argument);
  EXPECT_EQ(sim.solution().constrained, S);
  EXPECT_LT((sim.solution().force - d.force).norm(), 1e-9 * d.force.norm());
  EXPECT_EQ(sim.counters().rejected, 2);
}

TEST(Simulation, RegionOfInterestIsEvaluatedSelectively) {
  Simulation full_sim(test::sphere_config());
  full_sim.load_model(default_model());
  SimulationConfig c = test::sphere_config();
  const GFModel& m = *default_model();
  c.region_of_interest = {m.free[1], m.free[20], m.free[40], m.fixed[0]};
  Simulation sim(c);
  sim.load_model(default_model());
  for (Simulation* s : {&full_sim, &sim}) {
    s->set_tool_pose(0, pressed(m, 0.002), 0);
    s->step(0);
  }
  const Eigen::Matrix3Xd all = full_sim.deformation(), roi = sim.deformation();
  for (int v = 0; v < m.num_vertices(); ++v) {
    const bool in = std::find(c.region_of_interest.begin(), c.region_of_interest.end(), v) != c.region_of_interest.end();
    if (in) EXPECT_LT((roi.col(v) - all.col(v)).norm(), 1e-12 + 1e-9 * all.norm()) << v;
    else EXPECT_EQ(roi.col(v).norm(), 0.0) << v;
  }
  c.region_of_interest = {m.num_vertices()};
  Simulation bad(c);
  EXPECT_THROW(bad.load_model(default_model()), std::invalid_argument);
  EXPECT_FALSE(bad.has_model());
}

TEST(Simulation, ConfigurationErrorsNameTheField) {
  auto message = [](SimulationConfig c) {
    try {
      Simulation s(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  SimulationConfig c;
  c.shear_modulus = -1;
  EXPECT_NE(message(c).find("shear_modulus must be > 0"), std::string::npos) << message(c);
  c = SimulationConfig();
  c.max_contact_vertices = 0;
  EXPECT_NE(message(c).find("max_contact_vertices"), std::string::npos);
  c = SimulationConfig();
  c.pose_timeout = std::nan("");
  EXPECT_NE(message(c).find("pose_timeout"), std::string::npos);
  c = test::sphere_config();
  c.tools.push_back(c.tools[0]);
  EXPECT_NE(message(c).find("tools[1] ('ball'): the name is used twice"), std::string::npos) << message(c);
  c = SimulationConfig();
  c.region_of_interest = {-2};
  EXPECT_NE(message(c).find("region_of_interest"), std::string::npos);
}

TEST(Simulation, PointProbeRendersTheSurfaceStiffnessAtItsProxy) {
  const SimulationConfig c = test::probe_config();
  Simulation sim(c);
  sim.load_model(default_model());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = test::top_point(sim.model()) + Eigen::Vector3d(0.0005, 0.0003, -0.001);
  sim.set_tool_pose(0, pose, 0);
  const StepResult r = sim.step(0);
  ASSERT_TRUE(r.solved);
  const HapticBuffer& b = sim.haptic_buffer();
  ASSERT_TRUE(b.tool[0].in_contact);
  // f = -K^H(x_C) (x_H - x_C) at the closest surface point x_C (eq. 4.33, 4.35)
  const auto q = sim.stiffness(pose.translation());
  ASSERT_TRUE(q);
  const Eigen::Vector3d f = -q->haptic_stiffness * (pose.translation() - q->surface_point);
  EXPECT_GT(f.z(), 0);
  EXPECT_LT((b.tool[0].f0 - f).norm(), 1e-9 * f.norm());
  EXPECT_LT((b.K[0] - q->haptic_stiffness).norm(), 1e-9 * q->haptic_stiffness.norm());
  EXPECT_LT((r.tool_force_object[0] - f).norm(), 1e-9 * f.norm());
  // no rigid-tool constraints: the CMA stays at rest
  EXPECT_TRUE(sim.solution().constrained.empty());
}

TEST(Simulation, AModelThatCannotBeLoadedLeavesTheRunningOne) {
  const auto p = test::pressed_simulation(test::sphere_config(), 0.002);
  Simulation& sim = *p;
  const unsigned generation = sim.generation();
  const Eigen::Vector3d F = sim.tool_force()[0];
  EXPECT_THROW(sim.load_model("/nonexistent/model.h5"), std::exception);
  EXPECT_THROW(sim.load_model(std::shared_ptr<const GFModel>()), std::invalid_argument);
  EXPECT_EQ(sim.generation(), generation);
  EXPECT_EQ(sim.model_ptr(), default_model());
  EXPECT_EQ(sim.tool_force()[0], F);
  EXPECT_FALSE(sim.solution().constrained.empty());
  // a new model starts at rest, with no force from the old one
  sim.load_model(default_model());
  EXPECT_EQ(sim.generation(), generation + 1);
  EXPECT_TRUE(sim.solution().constrained.empty());
  EXPECT_FALSE(sim.haptic_buffer().tool[0].in_contact);
  EXPECT_EQ(sim.tool_force()[0].norm(), 0.0);
  // the diagnostics count what happened
  const Diagnostics d = sim.diagnostics();
  auto value = [&](const std::string& key) {
    for (const auto& kv : d.values)
      if (kv.first == key) return kv.second;
    return std::string("missing");
  };
  EXPECT_EQ(value("contact solves"), "1");
  EXPECT_EQ(value("constraint level"), "3 of 0..3");
  EXPECT_TRUE(d.problems.empty());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
