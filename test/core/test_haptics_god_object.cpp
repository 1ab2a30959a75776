// God-object point contact with Coulomb friction (thesis 4.2.4). Expected proxy
// positions are constructed geometrically (a point pushed straight below a face
// interior has that face point as its closest surface point), not taken from the code.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "deformable_gf/haptics/god_object.h"
#include "fixtures.h"

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

using Scene = test::TopTriangleScene;
const Scene& scene() { return test::top_triangle_scene(); }

// Normal load N and tangential force magnitude on the object, from the state.
std::pair<double, double> split(const GodObjectState& st) {
  const double N = -st.contact_force.dot(st.normal);
  return {N, (st.contact_force + N * st.normal).norm()};
}

void expect_force_opposes_penetration(const Scene& s, const GodObjectState& st, const Eigen::Vector3d& device) {
  ASSERT_TRUE(st.in_contact);
  const Eigen::Vector3d uH = device - st.proxy_position;
  ASSERT_LT(uH.dot(st.normal), 0.0);
  EXPECT_GT(st.device_force.dot(st.normal), 0.0);  // pushes the device out
  EXPECT_LT(st.device_force.dot(uH), 0.0);         // against the penetration
  EXPECT_EQ(st.device_force, -st.contact_force);
  // f = K^H(x_C) u_H (eq. 4.33, 4.35)
  const Eigen::Vector3d f = s.sm->haptic_stiffness(st.proxy) * uH;
  EXPECT_LT((st.contact_force - f).norm(), 1e-12 * f.norm());
}

}  // namespace

TEST(HapticGodObject, WithoutFrictionTheProxySlidesToTheClosestSurfacePoint) {
  const Scene& s = scene();
  const GFModel& m = s.sm->model();
  GodObject go(s.sm, 0.0, 0.0);
  EXPECT_FALSE(go.update(s.x0 + 1e-3 * s.n0).in_contact);  // above the surface
  EXPECT_EQ(go.state().device_force, Eigen::Vector3d::Zero());
  const Eigen::Vector3d d0 = s.x0 - 1e-3 * s.n0;
  const GodObjectState& st0 = go.update(d0);
  ASSERT_TRUE(st0.in_contact);
  EXPECT_EQ(st0.proxy.triangle, s.t0);
  EXPECT_LT((st0.proxy_position - s.x0).norm(), 1e-12 * s.L);
  expect_force_opposes_penetration(s, st0, d0);
  // Into the neighbouring triangle: the proxy follows to the foot point there.
  const SurfacePoint target{s.t1, Eigen::Vector3d(0.2, 0.5, 0.3)};
  const Eigen::Vector3d x1 = surface_position(m.mesh, target) * s.L, n1 = face_normal(m.mesh, s.t1);
  const Eigen::Vector3d d1 = x1 - 0.5e-3 * n1;
  const GodObjectState& st1 = go.update(d1);
  ASSERT_TRUE(st1.in_contact);
  EXPECT_TRUE(st1.sliding);
  EXPECT_EQ(st1.proxy.triangle, s.t1);
  EXPECT_LT((st1.proxy.bary - target.bary).norm(), 1e-9);
  EXPECT_LT((st1.proxy_position - x1).norm(), 1e-9 * s.L);
  expect_force_opposes_penetration(s, st1, d1);
  // Leaving the surface releases the contact.
  EXPECT_FALSE(go.update(x1 + 1e-4 * n1).in_contact);
  EXPECT_EQ(go.state().contact_force, Eigen::Vector3d::Zero());
  EXPECT_EQ(go.deformation().norm(), 0.0);
}

TEST(HapticGodObject, WithHighFrictionTheProxySticks) {
  const Scene& s = scene();
  GodObject go(s.sm, 100.0, 100.0);
  const SurfacePoint start{s.t0, Eigen::Vector3d(0.3, 0.3, 0.4)};
  go.begin_contact(start);
  const Eigen::Vector3d xc = go.state().proxy_position;
  for (double shift : {0.5e-3, 1.5e-3, 3e-3}) {
    const Eigen::Vector3d device = xc + shift * s.tangent - 1e-3 * s.n0;
    const GodObjectState& st = go.update(device);
    ASSERT_TRUE(st.in_contact);
    EXPECT_FALSE(st.sliding);
    EXPECT_EQ(st.proxy.triangle, start.triangle);
    EXPECT_EQ(st.proxy.bary, start.bary);
    expect_force_opposes_penetration(s, st, device);
    EXPECT_LT(st.device_force.dot(s.tangent), 0.0);  // friction holds the device back
  }
  // The shown deformation pushes the contact point into the object.
  const Eigen::Matrix3Xd u = go.deformation();
  const auto c = s.sm->model().mesh.faces.col(s.t0);
  const Eigen::Vector3d uc = start.bary(0) * u.col(c(0)) + start.bary(1) * u.col(c(1)) + start.bary(2) * u.col(c(2));
  EXPECT_LT(uc.dot(s.n0), 0.0);
}

TEST(HapticGodObject, StaticCoefficientBreaksAwayAndKineticCoefficientBoundsTheSlidingForce) {
  const Scene& s = scene();
  const SurfacePoint start{s.t0, Eigen::Vector3d::Constant(1.0 / 3)};
  const Eigen::Vector3d device = s.x0 + 1e-3 * s.tangent - 1e-3 * s.n0;
  // The friction ratio |f_t| / N this device position needs, from the stiffness model.
  const Eigen::Vector3d f = s.sm->haptic_stiffness(start) * (device - s.x0);
  const double N = -f.dot(s.n0), ratio = (f + N * s.n0).norm() / N;
  ASSERT_GT(N, 0.0);
  ASSERT_GT(ratio, 0.1);
  {  // mu_s above the ratio: sticks although mu_k is below it
    GodObject go(s.sm, 1.5 * ratio, 0.5 * ratio);
    go.begin_contact(start);
    EXPECT_FALSE(go.update(device).sliding);
    EXPECT_EQ(go.state().proxy.bary, start.bary);
  }
  GodObject go(s.sm, 0.9 * ratio, 0.5 * ratio);
  go.begin_contact(start);
  const GodObjectState& st = go.update(device);
  ASSERT_TRUE(st.in_contact);
  EXPECT_TRUE(st.sliding);
  expect_force_opposes_penetration(s, st, device);
  const Eigen::Vector3d moved = st.proxy_position - s.x0;
  EXPECT_GT(moved.dot(s.tangent), 0.0);       // towards the device
  EXPECT_LT(moved.norm(), 1e-3);              // but not all the way (friction)
  const auto [Ns, Ts] = split(st);
  EXPECT_NEAR(Ts / Ns, 0.5 * ratio, 1e-6);    // on the kinetic cone
  // Holding still: now within the kinetic cone, so the proxy stays and is stuck again.
  const SurfacePoint held = st.proxy;
  EXPECT_FALSE(go.update(device).sliding);
  EXPECT_EQ(go.state().proxy.bary, held.bary);
}

TEST(HapticGodObject, BadInputIsRefusedWithItsName) {
  const Scene& s = scene();
  expect_msg([&] { GodObject(s.sm, 0.3, 0.5); }, "kinetic friction");
  expect_msg([&] { GodObject(s.sm, -0.1, 0.0); }, "static friction");
  expect_msg([&] { GodObject(s.sm, std::nan(""), 0.0); }, "static friction");
  expect_msg([&] { GodObject(nullptr, 0.5, 0.3); }, "null surface stiffness");
  GodObject go(s.sm, 0.5, 0.3);
  expect_msg([&] { go.begin_contact({s.sm->model().mesh.num_faces(), Eigen::Vector3d(1, 0, 0)}); }, "out of range");
  go.update(s.x0 - 1e-3 * s.n0);
  const GodObjectState before = go.state();
  ASSERT_TRUE(before.in_contact);
  expect_msg([&] { go.update(Eigen::Vector3d(0, std::nan(""), 0)); }, "device position");
  EXPECT_EQ(go.state().proxy_position, before.proxy_position);
  EXPECT_EQ(go.state().contact_force, before.contact_force);
}

TEST(HapticGodObject, ExternalCollisionLeavesTheContactStartToTheCaller) {
  const Scene& s = scene();
  GodObject go(s.sm, 0.0, 0.0, /*external_collision=*/true);
  EXPECT_TRUE(go.external_collision());
  EXPECT_FALSE(GodObject(s.sm, 0.0, 0.0).external_collision());
  const Eigen::Vector3d below = s.x0 - 1e-3 * s.n0;
  EXPECT_FALSE(go.update(below).in_contact);  // no closest-point search of its own
  EXPECT_EQ(go.state().device_force, Eigen::Vector3d::Zero());
  // Begun by the caller, the contact is the same as the default god object's.
  GodObject ref(s.sm, 0.0, 0.0);
  go.begin_contact({s.t0, Eigen::Vector3d::Constant(1.0 / 3)});
  const GodObjectState& st = go.update(below);
  const GodObjectState& r = ref.update(below);
  ASSERT_TRUE(st.in_contact);
  ASSERT_TRUE(r.in_contact);
  EXPECT_LT((st.contact_force - r.contact_force).norm(), 1e-12 * r.contact_force.norm());
  // Released by its own unilateral test, it stays released until begun again.
  EXPECT_FALSE(go.update(s.x0 + 1e-4 * s.n0).in_contact);
  EXPECT_FALSE(go.update(below).in_contact);
}
