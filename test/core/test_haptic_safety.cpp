// The haptic step between a contact solve and a hand: passivity against a simulated
// device on a delayed stiff wall, force and force-rate limits, extrapolation clamp,
// blending of model switches and the fade of a stale tool.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>

#include "deformable_gf/contact/haptic_renderer.h"

using namespace deformable_gf;

namespace {

// A buffer model of a frictionless wall z = 0 with stiffness k, linearised at p0 (what
// a contact solve at the device position p0 returns).
HapticBuffer wall_buffer(const Eigen::Vector3d& p0, double k, uint64_t id) {
  HapticBuffer b;
  b.num_tools = 1;
  for (auto& m : b.K) m.setZero();
  for (auto& m : b.KT) m.setZero();
  b.tool[0].p0 = p0;
  b.tool[0].in_contact = p0.z() < 0;
  b.tool[0].f0 = Eigen::Vector3d(0, 0, b.tool[0].in_contact ? -k * p0.z() : 0.0);
  b.K[0] = Eigen::Vector3d(0, 0, k).asDiagonal();
  b.solve_id = id;
  return b;
}

// Force and rate limits out of the way, so that a test sees the part it is about.
HapticRenderOptions without_limits(bool passivity) {
  HapticRenderOptions o;
  o.safety.max_force = 1e6;
  o.safety.max_force_rate = 1e12;
  o.safety.passivity = passivity;
  return o;
}

struct BounceRun {
  double energy_gain = 0;  // largest device energy between bounces above the start [J]
  double max_force = 0, max_rate = 0;
};

// A 50 g handle pushed onto the wall by a constant 1 N (a resting hand); the contact
// solve runs every 10 ms on the position `delay_ms` old. The device's mechanical energy
// (kinetic + the hand's potential) can only grow by work the renderer does on it.
BounceRun bounce(double delay_ms, bool passivity, int steps) {
  const double dt = 1e-3, m = 0.05, F_hand = -1.0, k = 2000.0;
  HapticRenderOptions o = without_limits(passivity);  // passivity alone
  o.max_extrapolation = 1.0;
  o.blend_time = 0;
  HapticRenderer r(o);
  Eigen::Vector3d x(0, 0, 0.005), v = Eigen::Vector3d::Zero(), f_prev = Eigen::Vector3d::Zero();
  std::deque<Eigen::Vector3d> history;
  HapticBuffer b = wall_buffer(x, k, 0);
  uint64_t id = 0;
  const int lag = static_cast<int>(delay_ms + 0.5);
  auto energy = [&] { return 0.5 * m * v.squaredNorm() - F_hand * x.z(); };
  const double e0 = energy();
  BounceRun out;
  for (int n = 0; n < steps; ++n) {
    history.push_back(x);
    if (static_cast<int>(history.size()) > lag + 1) history.pop_front();
    if (n % 10 == 0) b = wall_buffer(history.front(), k, ++id);
    Eigen::Vector3d f, tau;
    const double age = 0;
    r.step(b, &x, &age, dt, &f, &tau);
    out.max_force = std::max(out.max_force, f.norm());
    out.max_rate = std::max(out.max_rate, (f - f_prev).norm() / dt);
    f_prev = f;
    // exact motion under a force held over the step (zero-order hold)
    const Eigen::Vector3d a = (f + Eigen::Vector3d(0, 0, F_hand)) / m;
    x += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    if (x.z() > 0 && f.norm() == 0) out.energy_gain = std::max(out.energy_gain, energy() - e0);
  }
  return out;
}

}  // namespace

TEST(HapticSafety, ADelayedStiffWallGainsNoEnergyWithThePassivityController) {
  for (double delay : {10.0, 30.0, 50.0}) {
    const BounceRun off = bounce(delay, false, 100000);
    const BounceRun on = bounce(delay, true, 100000);
    // without the controller the delayed wall pumps energy into the device (the test can fail)
    EXPECT_GT(off.energy_gain, 0.01) << "delay " << delay << " ms";
    // with it: at most the work of one step per bounce is left over (the debt free air
    // forgives), and it does not accumulate: below 5% of the 5 mJ the hand put in
    EXPECT_LT(on.energy_gain, 0.05 * 5e-3) << "delay " << delay << " ms";
  }
}

TEST(HapticSafety, ForceAndForceRateNeverExceedTheirLimits) {
  HapticSafetyOptions o;
  o.max_force = 3.0;
  o.max_force_rate = 200.0;
  HapticSafetyFilter f(o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  Eigen::Vector3d prev = Eigen::Vector3d::Zero(), x = Eigen::Vector3d::Zero();
  const double dt = 1e-3;
  for (int n = 0; n < 20000; ++n) {
    Eigen::Vector3d want(U(rng), U(rng), U(rng));
    want *= std::pow(10.0, 12 * U(rng));  // up to 1e12 N
    if (n % 97 == 0) want(0) = std::numeric_limits<double>::quiet_NaN();
    x += 1e-4 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const Eigen::Vector3d out = f.step(x, want, dt);
    ASSERT_TRUE(out.allFinite());
    EXPECT_LE(out.norm(), o.max_force * (1 + 1e-12));
    const bool falls = out.norm() <= prev.norm() && out.dot(prev) >= 0;  // towards zero: allowed at once
    if (!falls) {
      EXPECT_LE((out - prev).norm(), o.max_force_rate * dt * (1 + 1e-9));
    }
    EXPECT_LE(out.norm() - prev.norm(), o.max_force_rate * dt * (1 + 1e-9));
    prev = out;
  }
  EXPECT_GT(f.limited(), 0);
  HapticSafetyOptions bad;
  bad.max_force = 0;
  EXPECT_THROW(HapticSafetyFilter{bad}, std::invalid_argument);
}

TEST(HapticSafety, LeavingContactInOneJumpLeavesNoForceInFreeAir) {
  // A driver that jumps out of contact in one 5 mm step while 3 N are rendered: the
  // observer books the held force over the jump as energy returned; free air must not
  // pay that back as drag.
  HapticSafetyFilter f;
  const double dt = 1e-3;
  Eigen::Vector3d x(0, 0, -0.002), out;
  for (int n = 0; n < 200; ++n) out = f.step(x, Eigen::Vector3d(0, 0, 3.0), dt);
  ASSERT_NEAR(out.z(), 3.0, 1e-12);
  x.z() = 0.003;
  out = f.step(x, Eigen::Vector3d::Zero(), dt);
  EXPECT_EQ(out.norm(), 0.0) << "the force falls at once when contact ends";
  for (int n = 0; n < 2000; ++n) {  // slow free motion, 10 mm/s
    x.x() += 1e-5;
    out = f.step(x, Eigen::Vector3d::Zero(), dt);
    ASSERT_EQ(out.norm(), 0.0) << "force in free air at step " << n;
  }
}

TEST(HapticRenderer, FarFromItsSolvePoseTheBufferIsNotExtrapolated) {
  HapticRenderOptions o = without_limits(false);
  o.max_extrapolation = 0.002;
  HapticRenderer r(o);
  const double k = 500;
  const HapticBuffer b = wall_buffer(Eigen::Vector3d(0, 0, -0.001), k, 1);
  const double age = 0;
  Eigen::Vector3d f, tau;
  for (double z : {-0.001, -0.002, -0.003, -0.01, -1e9}) {
    const Eigen::Vector3d p(0, 0, z);
    r.step(b, &p, &age, 1e-3, &f, &tau);
    const double linear = k * -z, clamped = k * (0.001 + std::min(-z - 0.001, 0.002));
    EXPECT_NEAR(f.z(), std::min(linear, clamped), 1e-9) << z;
  }
}

TEST(HapticRenderer, AModelSwitchIsBlendedAndAStaleToolFadesOut) {
  HapticRenderOptions o = without_limits(false);
  o.blend_time = 0.005;
  o.pose_timeout = 0.1;
  o.stale_fade_time = 0.05;
  HapticRenderer r(o);
  const double dt = 1e-3;
  Eigen::Vector3d p(0, 0, -0.002), f, tau;
  double age = 0;
  HapticBuffer a = wall_buffer(p, 1000, 1);  // 2 N
  for (int n = 0; n < 10; ++n) r.step(a, &p, &age, dt, &f, &tau);
  EXPECT_NEAR(f.z(), 2.0, 1e-12);
  // a new solve says 1 N at the same pose (say, a coarser constraint level)
  HapticBuffer b = wall_buffer(p, 500, 2);
  double last = f.z();
  for (int n = 0; n < 10; ++n) {
    r.step(b, &p, &age, dt, &f, &tau);
    EXPECT_LE(std::abs(f.z() - last), 1.0 * dt / o.blend_time + 1e-12) << "step " << n;
    last = f.z();
  }
  EXPECT_NEAR(f.z(), 1.0, 1e-12);
  // the pose source stops: after pose_timeout + stale_fade_time the force is gone
  for (double t = 0; t <= 0.2; t += dt) {
    age = t;
    r.step(b, &p, &age, dt, &f, &tau);
    if (t > o.pose_timeout + o.stale_fade_time) {
      EXPECT_EQ(f.norm(), 0.0) << t;
    }
    if (t <= o.pose_timeout) {
      EXPECT_NEAR(f.z(), 1.0, 1e-12) << t;
    }
  }
  EXPECT_TRUE(r.stale(0));
  // the source comes back: the force returns, blended
  age = 0;
  r.step(b, &p, &age, dt, &f, &tau);
  EXPECT_FALSE(r.stale(0));
  EXPECT_LT(f.z(), 0.5);
  for (int n = 0; n < 10; ++n) r.step(b, &p, &age, dt, &f, &tau);
  EXPECT_NEAR(f.z(), 1.0, 1e-12);
}

TEST(HapticRenderer, ToolMotionInTheStepOfAModelSwitchIsRenderedAtOnce) {
  HapticRenderOptions o = without_limits(false);
  o.blend_time = 0.005;
  HapticRenderer r(o);
  const double dt = 1e-3, age = 0, k = 1000;
  Eigen::Vector3d p(0, 0, -0.002), f, tau;
  const HapticBuffer a = wall_buffer(p, k, 1);
  for (int n = 0; n < 10; ++n) r.step(a, &p, &age, dt, &f, &tau);
  // the tool steps 0.2 mm deeper in the very step the next solve (of the same wall) arrives
  p.z() = -0.0022;
  const HapticBuffer b = wall_buffer(Eigen::Vector3d(0, 0, -0.0021), k, 2);
  r.step(b, &p, &age, dt, &f, &tau);
  EXPECT_NEAR(f.z(), k * 0.0022, 1e-9) << "the step's own motion was blended out";
}
