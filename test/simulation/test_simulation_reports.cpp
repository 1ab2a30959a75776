// What Simulation reports for a caller to pass on as it is: the per-solve tool wrench
// within a force limit, the prescribed frame's report against a direct CMA, solve and
// deformation times in the diagnostics, tools left out, the unmoved-pose refresh, the
// constraint-level texts, the deformed positions and the buffer model's reach.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sim_fixture.h"

using namespace deformable_gf;
using test::default_model;
using test::pressed;

namespace {

// The diagnostics value named `key` (fails the test if there is none).
std::string value_of(const Diagnostics& d, const std::string& key) {
  for (const auto& [k, v] : d.values)
    if (k == key) return v;
  ADD_FAILURE() << "no diagnostics value '" << key << "'";
  return "";
}

// The percentile the diagnostics state for `seconds` samples: the element at n/2 (p50)
// or at 99n/100 (p99) of the sorted samples, in ms.
double percentile_ms(std::vector<double> seconds, bool p99) {
  std::sort(seconds.begin(), seconds.end());
  const size_t n = seconds.size();
  return 1e3 * seconds[p99 ? std::min(n - 1, n * 99 / 100) : n / 2];
}

void expect_ms(const Diagnostics& d, const std::string& key, double expected_ms) {
  // printed with 6 significant digits
  EXPECT_NEAR(std::stod(value_of(d, key)), expected_ms, 1e-5 * expected_ms) << key;
}

// The sphere tool whose pose goes stale 0.1 s after it arrived; no model yet.
std::unique_ptr<Simulation> sphere_with_pose_timeout() {
  SimulationConfig c = test::sphere_config();
  c.pose_timeout = 0.1;
  return std::make_unique<Simulation>(c);
}

}  // namespace

TEST(SimulationReports, LimitedToolWrenchScalesForceAndTorqueTogether) {
  auto sim = test::pressed_simulation(test::sphere_config(), 0.002);
  const Eigen::Vector3d F = sim->tool_force()[0], T = sim->tool_torque()[0];
  ASSERT_GT(F.z(), 0.0) << "the object pushes the pressing tool up";
  const double n = F.norm();
  const Wrench weak = sim->limited_tool_wrench(0, 0.25 * n);
  EXPECT_NEAR(weak.force.norm(), 0.25 * n, 1e-12 * n);
  EXPECT_LT((weak.force - 0.25 * F).norm(), 1e-12 * n);
  EXPECT_LT((weak.torque - 0.25 * T).norm(), 1e-12 * (T.norm() + 1e-300));
  const Wrench strong = sim->limited_tool_wrench(0, 4 * n);  // within the limit: as solved
  EXPECT_EQ(strong.force, F);
  EXPECT_EQ(strong.torque, T);
  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(sim->limited_tool_wrench(0, bad), std::invalid_argument) << bad;
  EXPECT_THROW(sim->limited_tool_wrench(1, 1.0), std::invalid_argument);
}

TEST(SimulationReports, PrescribedFrameReportIsTheDirectCMAs) {
  Simulation sim{SimulationConfig()};
  sim.load_model(default_model());
  const GFModel& m = sim.model();
  const std::vector<int> S = {m.free[2], m.free[7], m.free[30]};
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 3, -3e-4);
  u(0, 1) = 2e-4;
  const PrescribedResult p = sim.set_prescribed_contacts(S, u);
  CapacitanceSolver direct(sim.model_ptr(), sim.config().shear_modulus);
  direct.set_constraints(S);
  const ContactSolution d = direct.solve(u);
  EXPECT_LT((p.wrench.force - d.force).norm(), 1e-9 * d.force.norm());
  // the torque about the model origin, summed here from the nodal forces
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < S.size(); ++i) torque += (m.length_scale_m * m.mesh.vertices.col(S[i])).cross(Eigen::Vector3d(d.nodal_forces.col(i)));
  EXPECT_LT((p.wrench.torque - torque).norm(), 1e-9 * torque.norm());
  EXPECT_NEAR(p.capacitance_rcond, direct.capacitance_rcond(), 1e-9 * direct.capacitance_rcond());
  EXPECT_GT(p.capacitance_rcond, 0.0);
  EXPECT_LE(p.capacitance_rcond, 1.0);
  EXPECT_EQ(p.model_generation, 1u);
  EXPECT_EQ(p.constrained_vertices, 3);
  sim.load_model(default_model());
  EXPECT_EQ(sim.set_prescribed_contacts(S, u).model_generation, 2u);
}

TEST(SimulationReports, DiagnosticsGiveTheSolveAndDeformationTimes) {
  Simulation sim(test::sphere_config());
  sim.load_model(default_model());
  std::vector<double> solves;
  double t = 0;
  for (double depth : {0.0005, 0.001, 0.0015, 0.002, 0.0025}) {
    sim.set_tool_pose(0, pressed(sim.model(), depth), t);
    const StepResult r = sim.step(t);
    ASSERT_TRUE(r.solved);
    solves.push_back(r.seconds);
    EXPECT_FALSE(sim.step(t += 0.01).solved);  // nothing moved: not a solve
  }
  std::vector<double> deformations;
  for (int k = 0; k < 3; ++k) {
    sim.deformation();
    deformations.push_back(sim.counters().last_deformation_seconds);
  }
  sim.count_skipped_deformation();
  sim.count_skipped_deformation();
  const Diagnostics d = sim.diagnostics();
  expect_ms(d, "contact solve p50 [ms]", percentile_ms(solves, false));
  expect_ms(d, "contact solve p99 [ms]", percentile_ms(solves, true));
  EXPECT_GT(std::stod(value_of(d, "contact solve rate [Hz]")), 0.0);
  expect_ms(d, "deformation p50 [ms]", percentile_ms(deformations, false));
  expect_ms(d, "deformation p99 [ms]", percentile_ms(deformations, true));
  EXPECT_EQ(value_of(d, "skipped: global deformation (no mesh subscriber)"), "2");
  EXPECT_EQ(value_of(d, "global deformations computed"), "3");

  // prescribed frames are solves too: the capacitance update and the force
  Simulation frames{SimulationConfig()};
  frames.load_model(default_model());
  std::vector<double> frame_seconds;
  for (double z : {-1e-4, -2e-4, -3e-4}) {
    const PrescribedResult p = frames.set_prescribed_contacts({frames.model().free[4]}, Eigen::Matrix3Xd::Constant(3, 1, z));
    frame_seconds.push_back(p.factor_seconds + p.force_seconds);
  }
  expect_ms(frames.diagnostics(), "contact solve p50 [ms]", percentile_ms(frame_seconds, false));
}

TEST(SimulationReports, ToolsLeftOutAreTheFirstProblemsAfterAMissingModel) {
  const auto owned = sphere_with_pose_timeout();
  Simulation& sim = *owned;
  const std::vector<std::string> left_out = {"~tools[1]: no shape"};
  EXPECT_EQ(sim.diagnostics({}, left_out).problems,
            (std::vector<std::string>{"no model loaded", "tool left out: ~tools[1]: no shape"}));
  sim.load_model(default_model());
  sim.set_tool_pose(0, pressed(sim.model(), 0.001), 0);
  sim.step(0);
  sim.step(1.0);  // the tool is stale
  const std::vector<std::string> problems = sim.diagnostics({}, left_out).problems;
  ASSERT_EQ(problems.size(), 2u);
  EXPECT_EQ(problems[0], "tool left out: ~tools[1]: no shape");
  EXPECT_EQ(problems[1], "stale tool pose: ball");
}

TEST(SimulationReports, AnUnmovedPoseReReadKeepsTheToolFreshWithoutASolve) {
  const auto owned = sphere_with_pose_timeout();
  Simulation& sim = *owned;
  sim.load_model(default_model());
  const Eigen::Isometry3d pose = pressed(sim.model(), 0.0015);
  EXPECT_FALSE(sim.refresh_tool_if_at(0, pose, 0));  // no pose yet
  EXPECT_FALSE(sim.tool_seen(0));
  sim.set_tool_pose(0, pose, 0);
  ASSERT_TRUE(sim.step(0).solved);
  const Eigen::Vector3d F = sim.tool_force()[0];
  ASSERT_GT(F.norm(), 0.0);
  double t = 0;
  for (int k = 0; k < 5; ++k) {  // re-read every 0.08 s: never older than the timeout
    t += 0.08;
    EXPECT_TRUE(sim.refresh_tool_if_at(0, pose, t));
    EXPECT_FALSE(sim.step(t + 0.05).solved);
    EXPECT_FALSE(sim.tool_stale(0));
  }
  Eigen::Isometry3d moved = pose;
  moved.translation().z() += 1e-4;
  EXPECT_FALSE(sim.refresh_tool_if_at(0, moved, t + 0.06));  // moved: not a refresh, nothing changes
  EXPECT_TRUE(sim.tool_pose(0).isApprox(pose, 1e-15));
  const StepResult r = sim.step(t + 0.2);  // so the tool went stale and left the contact
  EXPECT_TRUE(r.solved);
  EXPECT_TRUE(sim.tool_stale(0));
  EXPECT_EQ(sim.tool_force()[0].norm(), 0.0);
}

TEST(SimulationReports, ConstraintLevelTextsNameTheLevels) {
  Simulation sim(test::sphere_config());
  sim.load_model(default_model());
  const int finest = sim.finest_level();
  ASSERT_GT(finest, 0);
  const std::string levels = "(levels are 0.." + std::to_string(finest) + ", -1: finest)";
  try {
    sim.set_constraint_level(-7);
    ADD_FAILURE() << "level -7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("constraint level -7"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(levels), std::string::npos) << e.what();
  }
  try {
    sim.set_constraint_level(finest + 1);
    ADD_FAILURE() << "a level above the finest accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).find("levels are"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.describe_level(finest), "constraint level " + std::to_string(finest) + " of 0.." + std::to_string(finest) +
                                            ": point constraints");
  EXPECT_EQ(sim.describe_level(1), "constraint level 1 of 0.." + std::to_string(finest) +
                                       ": hierarchical constraints (thesis 3.4)");
}

TEST(SimulationReports, DeformedPositionsAreTheRestPositionsMovedByTheDeformation) {
  auto sim = test::pressed_simulation(test::sphere_config(), 0.002);
  const GFModel& m = sim->model();
  const Eigen::Matrix3Xd rest = m.length_scale_m * m.mesh.vertices;
  const Eigen::Matrix3Xd u = sim->deformation(), x = sim->deformed_positions();
  ASSERT_EQ(x.cols(), m.num_vertices());
  EXPECT_LT((x - rest - u).norm(), 1e-12 * rest.norm());
  Eigen::Index top;
  m.mesh.vertices.row(2).maxCoeff(&top);
  EXPECT_LT(x(2, top), rest(2, top)) << "the pressed top moves down";
}

TEST(SimulationReports, TheBufferModelReachesAMeshSpacingUnlessGiven) {
  Simulation sim(test::sphere_config());
  EXPECT_EQ(sim.haptic_extrapolation_m(), 0.002);  // no model yet
  sim.load_model(default_model());
  const GFModel& m = sim.model();
  double lo = 1e300, hi = 0;
  for (int f = 0; f < m.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const double e = m.length_scale_m * (m.mesh.vertices.col(m.mesh.faces(k, f)) - m.mesh.vertices.col(m.mesh.faces((k + 1) % 3, f))).norm();
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
  const double reach = sim.haptic_extrapolation_m();
  EXPECT_EQ(reach, sim.mean_edge_m());
  EXPECT_GT(reach, lo);
  EXPECT_LT(reach, hi);
  EXPECT_EQ(sim.haptic_extrapolation_m(0.003), 0.003);
}
