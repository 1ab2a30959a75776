// Tool poses on their way into the Simulation and its haptic loop (simulation/tool_poses.h):
// message poses, transforms fresh or stale, re-read transforms, the frames a caller
// broadcasts; on the default model with the sphere tool.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "deformable_gf/simulation/tool_poses.h"
#include "../realtime/unlimited_options.h"
#include "sim_fixture.h"

namespace deformable_gf {
namespace {

long long steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

ToolSpec spec(const SimulationTool& tool, const std::string& frame, const std::string& pose_topic) {
  ToolSpec s;
  s.tool = tool;
  s.frame = frame;
  s.pose_topic = pose_topic;  // empty: from tf2
  return s;
}

// `n` sphere tools named ball0.. with a pose timeout, on the default model.
std::unique_ptr<Simulation> spheres(int n, double pose_timeout) {
  SimulationConfig c = test::sphere_config();
  const SimulationTool ball = c.tools[0];
  c.tools.assign(n, ball);
  for (int t = 0; t < n; ++t) c.tools[t].name = "ball" + std::to_string(t);
  c.pose_timeout = pose_timeout;
  auto sim = std::make_unique<Simulation>(c);
  sim->load_model(test::default_model());
  return sim;
}

TEST(ToolPoses, FramesNamedOrEmptyAreTheObjectFrame) {
  EXPECT_TRUE(in_object_frame("", "object"));
  EXPECT_TRUE(in_object_frame("object", "object"));
  EXPECT_FALSE(in_object_frame("world", "object"));
}

TEST(ToolPoses, MessagePosesNeedAFiniteUnitQuaternion) {
  const Eigen::Vector3d t(0.01, -0.02, 0.3);
  const Eigen::AngleAxisd turn(0.7, Eigen::Vector3d(1, 2, 2).normalized());
  const auto exact = pose_from_quaternion(t, Eigen::Quaterniond(turn));
  ASSERT_TRUE(exact);
  EXPECT_LT((exact->linear() - turn.toRotationMatrix()).norm(), 1e-12);
  EXPECT_EQ(exact->translation(), t);
  // a driver's rounding is normalised away: the same rotation, orthonormal
  const auto rounded = pose_from_quaternion(t, Eigen::Quaterniond(Eigen::Quaterniond(turn).coeffs() * (1 + 5e-4)));
  ASSERT_TRUE(rounded);
  EXPECT_LT((rounded->linear() - turn.toRotationMatrix()).norm(), 1e-12);
  EXPECT_FALSE(pose_from_quaternion(t, Eigen::Quaterniond(Eigen::Quaterniond(turn).coeffs() * 1.01)));
  EXPECT_FALSE(pose_from_quaternion(t, Eigen::Quaterniond(0, 0, 0, 0)));
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(pose_from_quaternion(Eigen::Vector3d(nan, 0, 0), Eigen::Quaterniond::Identity()));
  EXPECT_FALSE(pose_from_quaternion(t, Eigen::Quaterniond(inf, 0, 0, 0)));
  EXPECT_FALSE(pose_from_quaternion(t, Eigen::Quaterniond(nan, 0, 0, 0)));
}

TEST(ToolPoses, APoseGoesToTheSimulationAndTheHapticLoop) {
  auto sim = spheres(1, 0);
  ToolPoses poses(*sim, {spec(sim->config().tools[0], "ball", "dev/pose")}, "object", 0.5);
  std::vector<HapticOutput> out;
  HapticLoop loop(1000, test::no_limits(), [&](const HapticOutput& h) { out.push_back(h); });
  // a buffer model whose force tells where the loop thinks the tool is
  HapticBuffer b = sim->empty_buffer();
  b.tool[0].in_contact = true;
  const Eigen::Isometry3d pose = test::pressed(sim->model(), 0.001);
  b.tool[0].p0 = pose.translation() + Eigen::Vector3d(0.001, -0.002, 0.0005);  // a few mm off: a force that tells
  b.tool[0].f0 = Eigen::Vector3d(0, 0, 1);
  for (auto& k : b.K) k.setZero();
  for (auto& k : b.KT) k.setZero();
  b.K[0] = Eigen::Vector3d(100, 200, 1000).asDiagonal();
  b.solve_id = 1;
  loop.set_buffer(b);
  poses.set_haptic(&loop);

  loop.step(steady_ns(), 0.001);
  EXPECT_TRUE(loop.stale(0));  // no pose yet
  poses.set(0, pose, 0);
  EXPECT_TRUE(sim->tool_seen(0));
  EXPECT_TRUE(sim->tool_pose(0).isApprox(pose, 1e-15));
  loop.step(steady_ns(), 0.001);
  loop.drain_once();
  EXPECT_FALSE(loop.stale(0));
  ASSERT_FALSE(out.empty());
  const Eigen::Vector3d p = pose.translation();
  Eigen::Vector3d f, tau;
  render_haptic_buffer(b, &p, &f, &tau);  // the buffer model at the pose given, object frame
  ASSERT_GT((f - b.tool[0].f0).norm(), 0.5);  // away from p0: the force says where the tool is
  EXPECT_LT((out.back().force[0] - pose.linear().transpose() * f).norm(), 1e-9 * f.norm());

  // a refused pose reaches neither
  Eigen::Isometry3d far = pose;
  far.translation().x() = 1e6;
  EXPECT_THROW(poses.set(0, far, 0.1), std::invalid_argument);
  EXPECT_TRUE(sim->tool_pose(0).isApprox(pose, 1e-15));
  EXPECT_EQ(sim->counters().refused_poses, 1);
  loop.step(steady_ns(), 0.001);
  loop.drain_once();
  EXPECT_LT((out.back().force[0] - pose.linear().transpose() * f).norm(), 1e-9 * f.norm());
}

TEST(ToolPoses, ThePosesOwnStampDecidesWhetherTheNewestTransformMayBeUsed) {
  auto sim = spheres(1, 0);
  const ToolPoses poses(*sim, {spec(sim->config().tools[0], "ball", "dev/pose")}, "object", 0.5);
  EXPECT_EQ(poses.newest_transform_refusal("world", 10.0, 9.7), "");  // 0.3 s apart: within the timeout
  EXPECT_EQ(poses.newest_transform_refusal("world", 9.7, 10.0), "");
  const std::string why = poses.newest_transform_refusal("world", 10.0, 9.0);
  EXPECT_EQ(why.rfind("the newest transform world -> object is 1.0", 0), 0u) << why;
  EXPECT_NE(why.find("(> ~tf_timeout)"), std::string::npos);
  EXPECT_EQ(poses.newest_transform_refusal("world", 10.0, 0), "");  // a static transform
  EXPECT_EQ(poses.newest_transform_refusal("world", 0, 9.0), "");   // an unstamped pose
}

TEST(ToolPoses, TransformsOlderThanTheTimeoutAreRefusedStaticOnesNever) {
  auto sim = spheres(1, 0);
  ToolPoses poses(*sim, {spec(sim->config().tools[0], "hand", "")}, "object", 0.5);
  const Eigen::Isometry3d pose = test::pressed(sim->model(), 0.001);
  EXPECT_EQ(poses.apply_transform(0, pose, 20.0, 21.0, 0), "transform hand -> object is 1.00 s old (> ~tf_timeout)");
  EXPECT_FALSE(sim->tool_seen(0));
  EXPECT_EQ(poses.apply_transform(0, pose, 20.0, 20.4, 0), "");
  EXPECT_TRUE(sim->tool_pose(0).isApprox(pose, 1e-15));
  Eigen::Isometry3d moved = pose;
  moved.translation().z() += 1e-4;
  EXPECT_EQ(poses.apply_transform(0, moved, 0, 1e6, 0), "");  // static: stamp 0, never stale
  EXPECT_TRUE(sim->tool_pose(0).isApprox(moved, 1e-15));
}

TEST(ToolPoses, AReReadTransformKeepsItsToolFreshWithoutANewSolve) {
  auto sim = spheres(1, 0.1);
  ToolPoses poses(*sim, {spec(sim->config().tools[0], "hand", "")}, "object", 0.5);
  const Eigen::Isometry3d pose = test::pressed(sim->model(), 0.0015);
  ASSERT_EQ(poses.apply_transform(0, pose, 5.0, 5.0, 0), "");
  ASSERT_TRUE(sim->step(0).solved);
  const Eigen::Vector3d F = sim->tool_force()[0];
  ASSERT_GT(F.norm(), 0.0);
  double t = 0;
  for (int k = 0; k < 5; ++k) {  // the same transform re-read every 0.08 s, longer than the timeout in all
    t += 0.08;
    ASSERT_EQ(poses.apply_transform(0, pose, 5.0, 5.0 + 0.01 * k, t), "");
    EXPECT_FALSE(sim->step(t + 0.05).solved) << "nothing moved: no solve";
    EXPECT_FALSE(sim->tool_stale(0));
  }
  EXPECT_EQ(sim->tool_force()[0], F);
  // a new stamp is a new pose, moved or not: solved again
  ASSERT_EQ(poses.apply_transform(0, pose, 5.5, 5.5, t + 0.06), "");
  EXPECT_TRUE(sim->step(t + 0.07).solved);
  // the same stamp at another pose is a move, not a refresh
  Eigen::Isometry3d deeper = pose;
  deeper.translation().z() -= 2e-4;
  ASSERT_EQ(poses.apply_transform(0, deeper, 5.5, 5.5, t + 0.08), "");
  EXPECT_TRUE(sim->step(t + 0.09).solved);
  EXPECT_GT(sim->tool_force()[0].norm(), F.norm());
  // silent past the pose timeout: stale, out of the contact
  EXPECT_TRUE(sim->step(t + 0.3).solved);
  EXPECT_TRUE(sim->tool_stale(0));
  EXPECT_EQ(sim->tool_force()[0].norm(), 0.0);
}

TEST(ToolPoses, OnlyFreshTopicDrivenToolsOutsideTheObjectFrameAreBroadcast) {
  auto sim = spheres(3, 0.1);
  const auto& tools = sim->config().tools;
  ToolPoses poses(*sim, {spec(tools[0], "ball0", "dev0/pose"), spec(tools[1], "hand", ""), spec(tools[2], "object", "dev2/pose")},
                  "object", 0.5);
  EXPECT_TRUE(poses.frames_to_broadcast().empty());  // no poses yet
  const Eigen::Isometry3d pose = test::pressed(sim->model(), -0.005);  // above the object
  poses.set(0, pose, 0);
  ASSERT_EQ(poses.apply_transform(1, pose, 1.0, 1.0, 0), "");
  poses.set(2, pose, 0);
  sim->step(0);
  EXPECT_EQ(poses.frames_to_broadcast(), std::vector<int>{0});
  sim->step(1.0);  // all of them stale
  EXPECT_TRUE(poses.frames_to_broadcast().empty());
}

}  // namespace
}  // namespace deformable_gf
