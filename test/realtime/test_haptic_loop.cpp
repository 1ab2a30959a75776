// The haptic loop's step on a fake clock: what the realtime thread does at each tick,
// without threads or ROS.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "deformable_gf/realtime/haptic_loop.h"
#include "unlimited_options.h"

using namespace deformable_gf;

namespace {

constexpr long long kMs = 1000000;  // ns

// One tool touching at the origin: 1 N on the tool along +z at the solve, and a contact
// stiffness that pushes back harder the deeper the tool goes.
HapticBuffer pressed_buffer() {
  HapticBuffer b;
  b.num_tools = 1;
  b.tool[0].in_contact = true;
  b.tool[0].f0 = Eigen::Vector3d(0, 0, 1);
  for (auto& k : b.K) k.setZero();
  for (auto& k : b.KT) k.setZero();
  b.K[0] = Eigen::Vector3d(100, 100, 1000).asDiagonal();
  b.solve_id = 1;
  return b;
}

using test::no_limits;

struct Collected {
  std::vector<HapticOutput> out;
  HapticLoop::Publish publish() {
    return [this](const HapticOutput& o) { out.push_back(o); };
  }
};

ToolPose pose_at(const Eigen::Vector3d& p, const Eigen::Matrix3d& R = Eigen::Matrix3d::Identity()) {
  ToolPose t;
  t.p = p;
  t.R = R;
  t.valid = true;
  return t;
}

}  // namespace

TEST(HapticLoopStep, RendersTheBufferInTheToolFrameAndPushesBackHarderWhenDeeper) {
  Collected c;
  HapticLoop loop(1000, no_limits(), c.publish());
  const HapticBuffer b = pressed_buffer();
  loop.set_buffer(b);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  double previous = 0;
  long long t = 0;
  for (double depth : {0.0, 0.5e-3, 1e-3, 2e-3}) {
    const Eigen::Vector3d p(0, 0, -depth);
    t += kMs;
    loop.set_pose(0, pose_at(p, R), t);
    loop.step(t, 0.001);
    loop.drain_once();
    ASSERT_FALSE(c.out.empty());
    Eigen::Vector3d f_ref, tau_ref;
    render_haptic_buffer(b, &p, &f_ref, &tau_ref);  // object frame
    const HapticOutput& o = c.out.back();
    EXPECT_EQ(o.num_tools, 1);
    EXPECT_LT((o.force[0] - R.transpose() * f_ref).norm(), 1e-12) << "depth " << depth;
    const Eigen::Vector3d f_obj = R * o.force[0];
    EXPECT_GT(f_obj.z(), previous) << "force on the tool must grow along +z with depth " << depth;
    previous = f_obj.z();
  }
  EXPECT_FALSE(loop.stale(0));
}

TEST(HapticLoopStep, AStalePoseFadesTheForceToZero) {
  HapticRenderOptions o = no_limits();
  o.pose_timeout = 0.1;
  o.stale_fade_time = 0.05;
  Collected c;
  HapticLoop loop(1000, o, c.publish());
  loop.set_buffer(pressed_buffer());
  loop.set_pose(0, pose_at(Eigen::Vector3d(0, 0, -1e-3)), 0);
  std::vector<double> force;
  for (long long t : {50 * kMs, 120 * kMs, 200 * kMs}) {
    loop.step(t, 0.001);
    loop.drain_once();
    force.push_back(c.out.back().force[0].norm());
  }
  EXPECT_GT(force[0], 1.5);                         // fresh: the full 2 N
  EXPECT_GT(force[1], 0.0);                         // 20 ms past the timeout: fading
  EXPECT_LT(force[1], force[0]);
  EXPECT_EQ(force[2], 0.0);                         // past timeout + fade: off
  EXPECT_TRUE(loop.stale(0));
}

TEST(HapticLoopStep, TheFirstStepAfterAStallIsNotOneLongHold) {
  HapticRenderOptions o = no_limits();
  o.safety.max_force_rate = 10;  // N/s
  Collected c;
  HapticLoop loop(1000, o, c.publish());
  loop.set_buffer(pressed_buffer());
  loop.set_pose(0, pose_at(Eigen::Vector3d(0, 0, -1e-3)), 0);
  loop.step(kMs, 1.0);  // a whole second since the last tick
  loop.drain_once();
  // dt is taken as at most 20 periods: the force rises by at most 10 N/s * 20 ms
  EXPECT_LE(c.out.back().force[0].norm(), 10 * 0.02 + 1e-12);
  EXPECT_GT(c.out.back().force[0].norm(), 0.0);
}

TEST(HapticLoopStep, OutputsThePublisherCannotTakeAreCountedNotOverwritten) {
  Collected c;
  HapticLoop loop(1000, no_limits(), c.publish());
  loop.set_buffer(pressed_buffer());
  for (int i = 0; i < 1100; ++i) {
    loop.set_pose(0, pose_at(Eigen::Vector3d(0, 0, -1e-6 * i)), i * kMs);
    loop.step(i * kMs, 0.001);
  }
  EXPECT_EQ(loop.dropped(), 1100 - 1024);
  loop.drain_once();
  ASSERT_EQ(c.out.size(), 1024u);
  for (size_t i = 1; i < c.out.size(); ++i)  // the oldest kept, in order: forces grow with depth
    ASSERT_GT(c.out[i].force[0].z(), c.out[i - 1].force[0].z());
}

TEST(HapticLoopStep, NoBufferYetMeansNoForce) {
  Collected c;
  HapticLoop loop(1000, no_limits(), c.publish());
  loop.step(kMs, 0.001);
  loop.drain_once();
  ASSERT_EQ(c.out.size(), 1u);
  EXPECT_EQ(c.out[0].num_tools, 0);
  EXPECT_THROW(HapticLoop(0, no_limits(), c.publish()), std::invalid_argument);
  EXPECT_THROW(HapticLoop(30000, no_limits(), c.publish()), std::invalid_argument);
}

// A model of another size is loaded while the loop runs: the extrapolation clamp follows
// it from the next step, so a far pose is extrapolated only to the new bound.
TEST(HapticLoopStep, TheExtrapolationClampFollowsTheLoadedModel) {
  Collected c;
  HapticLoop loop(1000, no_limits(), c.publish());  // clamp 10 mm
  const HapticBuffer b = pressed_buffer();
  loop.set_buffer(b);
  const Eigen::Vector3d p(0, 0, -0.02);  // 20 mm below the solve point
  auto force_z = [&](long long t) {
    loop.set_pose(0, pose_at(p), t);
    loop.step(t, 0.001);
    loop.drain_once();
    return c.out.back().force[0].z();
  };
  // f = f0 - K (q - p0), q the pose clamped to the bound: 1 N + 1000 N/m * bound
  EXPECT_NEAR(force_z(kMs), 1 + 1000 * 0.01, 1e-9);
  loop.set_max_extrapolation(0.002);
  EXPECT_EQ(loop.max_extrapolation(), 0.002);
  EXPECT_NEAR(force_z(2 * kMs), 1 + 1000 * 0.002, 1e-9);
  EXPECT_THROW(loop.set_max_extrapolation(0), std::invalid_argument);
  EXPECT_THROW(loop.set_max_extrapolation(std::nan("")), std::invalid_argument);
  EXPECT_EQ(loop.max_extrapolation(), 0.002);  // a refused value changes nothing
  EXPECT_NEAR(force_z(3 * kMs), 1 + 1000 * 0.002, 1e-9);
  // a model's buffer and clamp arrive together; a refused clamp keeps both
  HapticBuffer none = b;
  none.tool[0].in_contact = false;
  EXPECT_THROW(loop.set_model(none, -1), std::invalid_argument);
  EXPECT_NEAR(force_z(4 * kMs), 1 + 1000 * 0.002, 1e-9);
  loop.set_model(b, 0.005);
  EXPECT_NEAR(force_z(5 * kMs), 1 + 1000 * 0.005, 1e-9);
}
