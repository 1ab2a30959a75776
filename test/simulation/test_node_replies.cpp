// What the node answers (simulation/node_replies.h): its services' replies and its
// diagnostics status, on the default model, against the Simulation's own state.
#include <gtest/gtest.h>

#include <limits>

#include "deformable_gf/simulation/node_replies.h"
#include "sim_fixture.h"

namespace deformable_gf {
namespace {

const std::string kNoModel = "no model loaded (call ~load_model)";

std::string value(const Diagnostics& d, const std::string& key) {
  for (const auto& [k, v] : d.values)
    if (k == key) return v;
  return "(missing)";
}

TEST(NodeReplies, LoadModelLoadsAFileAndKeepsTheModelInForceOnFailure) {
  Simulation sim(test::sphere_config());
  std::string warning;
  EXPECT_EQ(load_model_reply(sim, "", "", warning).message, "load_model: empty path");
  const ServiceReply zones = load_model_reply(sim, DGF_DEFAULT_MODEL, "/z/zones.yaml", warning);
  EXPECT_FALSE(zones.success);
  EXPECT_EQ(zones.message, "load_model: the node runs the zone file /z/zones.yaml; restart it to change models");
  EXPECT_FALSE(sim.has_model());
  const ServiceReply missing = load_model_reply(sim, "/no/such/model.h5", "", warning);
  EXPECT_FALSE(missing.success);
  EXPECT_EQ(missing.message.rfind("load_model failed, keeping no model: ", 0), 0u) << missing.message;

  const ServiceReply loaded = load_model_reply(sim, DGF_DEFAULT_MODEL, "", warning);
  ASSERT_TRUE(loaded.success) << loaded.message;
  EXPECT_EQ(loaded.message, std::string("loaded ") + DGF_DEFAULT_MODEL + " (" + test::default_model()->provenance.source + ")");
  EXPECT_EQ(sim.model().num_vertices(), test::default_model()->num_vertices());
  const unsigned generation = sim.generation();
  const ServiceReply again = load_model_reply(sim, "/no/such/model.h5", "", warning);
  EXPECT_FALSE(again.success);
  EXPECT_EQ(again.message.rfind(std::string("load_model failed, keeping ") + DGF_DEFAULT_MODEL + ": ", 0), 0u) << again.message;
  EXPECT_EQ(sim.generation(), generation);  // the model in force stays
  EXPECT_EQ(sim.model_path(), DGF_DEFAULT_MODEL);
}

TEST(NodeReplies, NothingButLoadingIsAnsweredWithoutAModel) {
  Simulation sim(test::sphere_config());
  StiffnessQuery q;
  EXPECT_EQ(set_level_reply(sim, 0).message, kNoModel);
  EXPECT_EQ(reset_reply(sim).message, kNoModel);
  const ServiceReply s = stiffness_reply(sim, Eigen::Vector3d::Zero(), q);
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.message, kNoModel);
}

TEST(NodeReplies, SetLevelRequestsTheLevelOrSaysWhyNot) {
  Simulation sim(test::sphere_config());
  sim.load_model(test::default_model());
  const int finest = sim.finest_level();
  ASSERT_GT(finest, 0);
  const ServiceReply coarse = set_level_reply(sim, 0);
  EXPECT_TRUE(coarse.success);
  EXPECT_EQ(sim.requested_level(), 0);
  EXPECT_EQ(coarse.message, "constraint level 0 of 0.." + std::to_string(finest) + ": hierarchical constraints (thesis 3.4)");
  const ServiceReply too_fine = set_level_reply(sim, finest + 1);
  EXPECT_FALSE(too_fine.success);
  EXPECT_NE(too_fine.message.find(std::to_string(finest + 1)), std::string::npos) << too_fine.message;
  EXPECT_EQ(sim.requested_level(), 0);  // refused: the request stays
  const ServiceReply finest_reply = set_level_reply(sim, -1);
  EXPECT_TRUE(finest_reply.success);
  EXPECT_EQ(sim.requested_level(), finest);
  EXPECT_EQ(finest_reply.message, "constraint level " + std::to_string(finest) + " of 0.." + std::to_string(finest) + ": point constraints");
}

TEST(NodeReplies, ResetReturnsToRestAtTheFinestLevel) {
  auto sim = test::pressed_simulation(test::sphere_config(), 0.002);
  ASSERT_TRUE(set_level_reply(*sim, 0).success);
  const ServiceReply r = reset_reply(*sim);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.message, "reset to the rest state at constraint level " + std::to_string(sim->finest_level()));
  EXPECT_EQ(sim->level(), sim->finest_level());
  EXPECT_EQ(sim->requested_level(), sim->finest_level());  // the coarse request is gone
  EXPECT_TRUE(sim->solution().constrained.empty());
  EXPECT_EQ(sim->tool_force()[0].norm(), 0.0);
}

TEST(NodeReplies, StiffnessIsTheClosestSurfacePointsAndSaysWhenOnTheSupport) {
  Simulation sim(test::sphere_config());
  sim.load_model(test::default_model());
  const GFModel& m = sim.model();
  const Eigen::Vector3d above = test::top_point(m) + Eigen::Vector3d(0, 0, 0.002);
  StiffnessQuery q;
  const ServiceReply top = stiffness_reply(sim, above, q);
  ASSERT_TRUE(top.success) << top.message;
  EXPECT_EQ(top.message, "stiffness at the surface point closest to the query");
  const std::optional<StiffnessQuery> direct = sim.stiffness(above);
  ASSERT_TRUE(direct);
  EXPECT_EQ(q.surface_point, direct->surface_point);
  EXPECT_EQ(q.stiffness, direct->stiffness);
  EXPECT_EQ(q.haptic_stiffness, direct->haptic_stiffness);
  EXPECT_EQ(q.support_weight, 0.0);

  ASSERT_FALSE(m.fixed.empty());
  const Eigen::Vector3d held = m.length_scale_m * m.mesh.vertices.col(m.fixed[0]);  // on the support
  const ServiceReply support = stiffness_reply(sim, held, q);
  ASSERT_TRUE(support.success) << support.message;
  EXPECT_GT(q.support_weight, 0.0);
  EXPECT_EQ(support.message, "stiffness at the surface point closest to the query (partly on the rigid support)");

  const double size = sim.object_extent_m().norm();
  StiffnessQuery untouched;
  const ServiceReply far = stiffness_reply(sim, test::top_point(m) + Eigen::Vector3d(0, 0, 3 * size), untouched);
  EXPECT_FALSE(far.success);
  EXPECT_EQ(far.message, "get_stiffness: the point is farther from the surface than the object's size");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ServiceReply bad = stiffness_reply(sim, Eigen::Vector3d(nan, 0, 0), untouched);
  EXPECT_FALSE(bad.success);
  EXPECT_EQ(bad.message.rfind("get_stiffness failed: ", 0), 0u) << bad.message;
  EXPECT_EQ(untouched.stiffness, Eigen::Matrix3d::Zero());
}

TEST(NodeReplies, StatusIsAnErrorWithoutAModelAndNamesTheFirstProblem) {
  Simulation empty(test::sphere_config());
  const NodeStatus none = node_status(empty, nullptr, nullptr, {}, 0);
  EXPECT_EQ(none.level, StatusLevel::Error);
  EXPECT_EQ(none.message, "no model loaded");
  EXPECT_EQ(value(none.diagnostics, "callback errors"), "(missing)");

  auto sim = test::pressed_simulation(test::sphere_config(), 0.001);
  const NodeStatus ok = node_status(*sim, nullptr, nullptr, {}, 3);
  EXPECT_EQ(ok.level, StatusLevel::Ok);
  EXPECT_EQ(ok.message, "ok");
  EXPECT_EQ(value(ok.diagnostics, "callback errors"), "3");
  EXPECT_EQ(value(ok.diagnostics, "tool 'ball' pose"), "fresh");
  // the simulation's values first, in its order
  const Diagnostics own = sim->diagnostics();
  ASSERT_GE(ok.diagnostics.values.size(), own.values.size());
  for (size_t i = 0; i < own.values.size(); ++i) EXPECT_EQ(ok.diagnostics.values[i].first, own.values[i].first);

  const NodeStatus left_out = node_status(*sim, nullptr, nullptr, {"~tools[1]: no shape"}, 0);
  EXPECT_EQ(left_out.level, StatusLevel::Warn);
  EXPECT_EQ(left_out.message, "tool left out: ~tools[1]: no shape");
}

TEST(NodeReplies, StatusCountsAToolTheHapticLoopSeesStaleAndAddsTheLoopsValues) {
  auto sim = test::pressed_simulation(test::sphere_config(), 0.001);
  HapticLoop loop(1000, HapticRenderOptions(), [](const HapticOutput&) {});
  loop.set_buffer(sim->haptic_buffer());
  loop.step(0, 0.001);  // the loop never had a pose for the tool: stale there
  ASSERT_TRUE(loop.stale(0));
  const NodeStatus s = node_status(*sim, &loop, nullptr, {}, 0);
  EXPECT_EQ(s.level, StatusLevel::Warn);
  EXPECT_EQ(s.message, "stale tool pose: ball");
  EXPECT_EQ(value(s.diagnostics, "tool 'ball' pose"), "stale (older than the pose timeout)");
  EXPECT_EQ(value(s.diagnostics, "haptic rate requested [Hz]"), "1000");
}

}  // namespace
}  // namespace deformable_gf
