// rostest: bad start-up input does not crash deformable_sim. Without a model it reports
// an ERROR diagnostic and refuses services with a reason; the tool whose URDF link has
// no collision geometry is left out and named; ~load_model then brings the node up and
// the remaining tool works.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/LoadModel.h>
#include <deformable_gf/SetConstraintLevel.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include "spin_until.h"

TEST(BadStart, NoModelAndAToolWithoutCollisionGeometry) {
  ros::NodeHandle nh;
  diagnostic_msgs::DiagnosticStatus diag;
  int diags = 0;
  ros::Subscriber sd = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status)
          if (s.name.find("deformable_sim") != std::string::npos) {
            diag = s;
            ++diags;
          }
      });
  deformable_gf::ContactState state;
  int states = 0;
  ros::Subscriber sc = nh.subscribe<deformable_gf::ContactState>(
      "deformable_sim/contact_state", 10, [&](const deformable_gf::ContactState::ConstPtr& m) {
        state = *m;
        ++states;
      });
  ASSERT_TRUE(ros::service::waitForService("deformable_sim/load_model", ros::Duration(60)));
  using deformable_gf::test::spin_until;
  ASSERT_TRUE(spin_until([&] { return diags > 0; }, 10));
  EXPECT_EQ(diag.level, diagnostic_msgs::DiagnosticStatus::ERROR);
  EXPECT_EQ(diag.message, "no model loaded");
  std_srvs::Trigger reset;
  ASSERT_TRUE(ros::service::call("deformable_sim/reset", reset));
  EXPECT_FALSE(reset.response.success);
  EXPECT_NE(reset.response.message.find("no model loaded"), std::string::npos);
  deformable_gf::SetConstraintLevel lvl;
  lvl.request.level = 0;
  ASSERT_TRUE(ros::service::call("deformable_sim/set_constraint_level", lvl));
  EXPECT_FALSE(lvl.response.success);

  deformable_gf::LoadModel load;
  load.request.path = DGF_DEFAULT_MODEL;
  ASSERT_TRUE(ros::service::call("deformable_sim/load_model", load));
  ASSERT_TRUE(load.response.success) << load.response.message;
  lvl.request.level = 4;  // above the default nodule's finest level: refused, with the reason
  ASSERT_TRUE(ros::service::call("deformable_sim/set_constraint_level", lvl));
  EXPECT_FALSE(lvl.response.success);
  EXPECT_NE(lvl.response.message.find("constraint level 4 is above the model's finest level 3"), std::string::npos)
      << lvl.response.message;
  EXPECT_EQ(lvl.response.level, 3);
  const int d0 = diags;
  ASSERT_TRUE(spin_until([&] { return diags > d0; }, 10));
  EXPECT_EQ(diag.level, diagnostic_msgs::DiagnosticStatus::WARN);
  EXPECT_NE(diag.message.find("tool left out: ~tools[0]"), std::string::npos) << diag.message;

  // the remaining tool ('probe', now tool 0) presses the object through tf
  tf2_ros::TransformBroadcaster tf;
  auto press = [&](double depth, double seconds, auto done) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end && !done()) {
      geometry_msgs::TransformStamped T;
      T.header.stamp = ros::Time::now();
      T.header.frame_id = "deformable_object";
      T.child_frame_id = "probe_tip";
      T.transform.translation.z = 0.0218966 + 0.01 - depth;  // below the nodule's top
      T.transform.rotation.w = 1;
      tf.sendTransform(T);
      spin_until([] { return false; }, 0.05);
    }
  };
  press(0.003, 20, [&] { return states > 0 && !state.vertex_ids.empty(); });
  ASSERT_FALSE(state.vertex_ids.empty());
  ASSERT_EQ(state.tool_names.size(), 1u);
  EXPECT_EQ(state.tool_names[0], "probe");
  EXPECT_GT(state.tool_wrenches[0].force.z, 0.0);
  // over the budget of 3 vertices at the finest level: the level was lowered, and said so
  EXPECT_LE(state.vertex_ids.size(), 3u);
  EXPECT_LT(state.constraint_level, 3);
  const int d1 = diags;
  ASSERT_TRUE(spin_until([&] { return diags > d1; }, 10));
  bool budget = false;
  for (const auto& kv : diag.values)
    if (kv.key == "contact budget exceeded") budget = std::stol(kv.value) > 0;
  EXPECT_TRUE(budget);
  EXPECT_EQ(diag.level, diagnostic_msgs::DiagnosticStatus::WARN);
  // a tool whose centre is 2 cm inside (beyond a quarter of the object) is refused: no new state
  const int n = states;
  const double fz = state.tool_wrenches[0].force.z;
  press(0.03, 1.0, [] { return false; });
  spin_until([] { return false; }, 0.2);
  EXPECT_EQ(states, n);
  EXPECT_EQ(state.tool_wrenches[0].force.z, fz);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_bad_start");
  return RUN_ALL_TESTS();
}
