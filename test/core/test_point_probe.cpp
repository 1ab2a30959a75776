// SurfaceRayCaster (Bullet ray and sphere queries) and PointProbe (god object started by
// them). Expected values come from computations written here, independent of Bullet:
// Möller–Trumbore ray/triangle intersection over every triangle, the brute-force
// closest_surface_point, the half-space test of a convex mesh, and a GodObject driven by
// hand with begin_contact at the analytic entry point.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <random>

#include "deformable_gf/contact/point_probe.h"
#include "deformable_gf/contact/surface_ray_caster.h"
#include "fixtures.h"

#include <LinearMath/btAlignedAllocator.h>  // to count Bullet's allocations

using deformable_gf::test::expect_msg;

using namespace deformable_gf;

namespace {

struct Crossing {
  int triangle = -1;
  double t = std::numeric_limits<double>::infinity();  // fraction along the segment
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();
  bool entering = false;
};

// Möller–Trumbore against every triangle of `mesh` (metres), first crossing on [0, 1].
std::optional<Crossing> analytic_first_crossing(const TriangleMesh& mesh, const Eigen::Vector3d& from,
                                                const Eigen::Vector3d& to, bool entering_only = false) {
  const Eigen::Vector3d d = to - from;
  std::optional<Crossing> best;
  for (int t = 0; t < mesh.num_faces(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.col(mesh.faces(0, t)), b = mesh.vertices.col(mesh.faces(1, t)),
                          c = mesh.vertices.col(mesh.faces(2, t));
    const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-300) continue;
    const Eigen::Vector3d s = from - a;
    const double u = s.dot(p) / det;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    const double tt = e2.dot(q) / det;
    if (u < 0 || v < 0 || u + v > 1 || tt < 0 || tt > 1) continue;
    const bool entering = d.dot(e1.cross(e2)) < 0;
    if (entering_only && !entering) continue;
    if (!best || tt < best->t) best = Crossing{t, tt, Eigen::Vector3d(1 - u - v, u, v), entering};
  }
  return best;
}

TriangleMesh scaled(TriangleMesh m, double L) {
  m.vertices *= L;
  return m;
}

// Compares a Bullet hit with the analytic crossing on the same segment.
void expect_same_crossing(const TriangleMesh& mesh_m, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                          const std::optional<SurfaceHit>& hit, const std::optional<Crossing>& ref, double L) {
  ASSERT_EQ(hit.has_value(), ref.has_value()) << "from " << from.transpose() << " to " << to.transpose();
  if (!ref) return;
  const Eigen::Vector3d x_ref = from + ref->t * (to - from);
  EXPECT_NEAR(hit->fraction, ref->t, 1e-9);
  EXPECT_LT((hit->position_m - x_ref).norm(), 1e-9 * L);
  // On an edge either neighbour is right; well inside a face it must be that face.
  if (ref->bary.minCoeff() > 1e-6) {
    EXPECT_EQ(hit->point.triangle, ref->triangle);
    EXPECT_LT((hit->point.bary - ref->bary).norm(), 1e-8);
  }
  EXPECT_EQ(hit->entering, ref->entering);
  EXPECT_NO_THROW(check_surface_point(mesh_m, hit->point, "hit"));
  // The barycentric coordinates reproduce the hit point.
  EXPECT_LT((surface_position(mesh_m, hit->point) - hit->position_m).norm(), 1e-9 * L);
  EXPECT_LT((hit->normal - face_normal(mesh_m, hit->point.triangle)).norm(), 1e-12);
}

Eigen::Vector3d random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

using Scene = test::TopTriangleScene;
const Scene& scene() { return test::top_triangle_scene(); }

}  // namespace

TEST(SurfaceRayCaster, FirstHitMatchesMollerTrumboreOnTheNoduleAndAnIcosphere) {
  const Scene& s = scene();
  const double Lico = 0.03;
  const TriangleMesh ico = loop_subdivide(icosahedron(), 2).mesh;
  struct Case {
    const TriangleMesh* mesh;
    double L;
  };
  for (const Case& c : {Case{&s.sm->model().mesh, s.L}, Case{&ico, Lico}}) {
    const SurfaceRayCaster caster(*c.mesh, c.L);
    const TriangleMesh mesh_m = scaled(*c.mesh, c.L);
    EXPECT_EQ(caster.mesh_m().vertices, mesh_m.vertices);
    Eigen::Vector3d lo, hi;
    bounding_box(mesh_m, lo, hi);
    const Eigen::Vector3d center = 0.5 * (lo + hi);
    const double R = (hi - lo).norm();
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    int hits = 0, entering = 0, leaving = 0;
    for (int i = 0; i < 200; ++i) {
      // From outside towards a point inside (enters), from inside out (leaves), and
      // segments that pass by or stop short.
      const Eigen::Vector3d outside = center + R * random_unit(rng);
      const Eigen::Vector3d inside = center + 0.1 * R * uni(rng) * random_unit(rng);
      const Eigen::Vector3d near = center + (0.3 + 0.6 * uni(rng)) * R * random_unit(rng);
      for (const auto& [from, to] : {std::pair{outside, inside}, std::pair{inside, outside}, std::pair{outside, near},
                                     std::pair{near, inside}}) {
        const std::optional<SurfaceHit> hit = caster.first_hit(from, to);
        const std::optional<Crossing> ref = analytic_first_crossing(mesh_m, from, to);
        expect_same_crossing(mesh_m, from, to, hit, ref, c.L);
        if (hit) ++hits, (hit->entering ? ++entering : ++leaving);
        expect_same_crossing(mesh_m, from, to, caster.first_entry(from, to),
                             analytic_first_crossing(mesh_m, from, to, true), c.L);
      }
    }
    EXPECT_GE(entering, 200);  // every outside -> inside segment
    EXPECT_GE(leaving, 200);   // every inside -> outside segment
    EXPECT_LT(hits, 800);      // and some segments miss
  }
}

namespace {
int bullet_allocations = 0;
void* counting_alloc(size_t n) {
  ++bullet_allocations;
  return std::malloc(n);
}
void counting_free(void* p) { std::free(p); }
}  // namespace

TEST(SurfaceRayCaster, FirstHitDoesNotMakeBulletAllocate) {
  const Scene& s = scene();
  const SurfaceRayCaster caster(s.sm->model().mesh, s.L);  // warms up this thread's ray stack
  // Bullet's default allocator is malloc/free, so swapping in these for a while is safe.
  btAlignedAllocSetCustom(counting_alloc, counting_free);
  bullet_allocations = 0;
  int hits = 0;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d from = s.x0 + (1e-3 + 1e-5 * i) * s.n0, to = s.x0 - 5e-2 * s.n0 + 1e-4 * i * s.tangent;
    hits += caster.first_hit(from, to).has_value() + caster.first_entry(from, to).has_value();
  }
  const int during_rays = bullet_allocations;
  (void)caster.closest_point(s.x0, 1e-2);  // this one may allocate (collision algorithms)
  btAlignedAllocSetCustom(nullptr, nullptr);
  EXPECT_EQ(hits, 200);
  EXPECT_EQ(during_rays, 0);
}

TEST(SurfaceRayCaster, SegmentsThatDoNotReachTheSurfaceHaveNoHit) {
  const Scene& s = scene();
  const SurfaceRayCaster caster(s.sm->model().mesh, s.L);
  EXPECT_FALSE(caster.first_hit(s.x0 + 2e-3 * s.n0, s.x0 + 1e-3 * s.n0));  // stops short
  EXPECT_FALSE(caster.first_hit(s.x0 - 2e-3 * s.n0, s.x0 - 1e-3 * s.n0));  // inside
  EXPECT_FALSE(caster.first_hit(s.x0, s.x0));                               // empty
  const auto down = caster.first_hit(s.x0 + 2e-3 * s.n0, s.x0 - 1e-3 * s.n0);
  ASSERT_TRUE(down);
  EXPECT_TRUE(down->entering);
  EXPECT_EQ(down->point.triangle, s.t0);
  EXPECT_NEAR(down->fraction, 2.0 / 3.0, 1e-12);
  EXPECT_LT((down->point.bary - Eigen::Vector3d::Constant(1.0 / 3)).norm(), 1e-9);
  // Leaving again on the way up; first_entry ignores that crossing.
  const auto up = caster.first_hit(s.x0 - 1e-3 * s.n0, s.x0 + 2e-3 * s.n0);
  ASSERT_TRUE(up);
  EXPECT_FALSE(up->entering);
  EXPECT_FALSE(caster.first_entry(s.x0 - 1e-3 * s.n0, s.x0 + 2e-3 * s.n0));
}

TEST(SurfaceRayCaster, ClosestPointMatchesTheBruteForceSearch) {
  const Scene& s = scene();
  const TriangleMesh& mesh = s.sm->model().mesh;
  const SurfaceRayCaster caster(mesh, s.L);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 150; ++i) {
    // Near the surface (inside and outside) and near the support.
    const int v = static_cast<int>((uni(rng) + 1) / 2 * (mesh.num_vertices() - 1));
    const Eigen::Vector3d x = (mesh.vertices.col(v) * (1 + 0.1 * uni(rng)) +
                               0.05 * Eigen::Vector3d(uni(rng), uni(rng), uni(rng))) * s.L;
    const SurfacePoint ref = closest_surface_point(mesh, x / s.L);
    const double d_ref = (surface_position(mesh, ref) * s.L - x).norm();
    const std::optional<SurfacePoint> p = caster.closest_point(x, 2 * d_ref + 1e-4);
    ASSERT_TRUE(p) << x.transpose();
    EXPECT_NO_THROW(check_surface_point(mesh, *p, "closest"));
    const double d = (surface_position(mesh, *p) * s.L - x).norm();
    EXPECT_NEAR(d, d_ref, 1e-12 * s.L);
    EXPECT_LT((surface_position(mesh, *p) - surface_position(mesh, ref)).norm() * s.L, 1e-9 * s.L);
    // Nothing within a radius below the distance.
    if (d_ref > 1e-4) {
      EXPECT_FALSE(caster.closest_point(x, 0.9 * d_ref));
    }
  }
}

TEST(SurfaceRayCaster, ContainsMatchesTheHalfSpacesOfAConvexMesh) {
  const double L = 0.04;
  const TriangleMesh ico = icosahedron();
  const SurfaceRayCaster caster(ico, L);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0.0, 1.3);
  int in = 0, out = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d x = uni(rng) * L * random_unit(rng);
    bool inside = true;
    for (int t = 0; t < ico.num_faces(); ++t)
      inside = inside && (x / L - ico.vertices.col(ico.faces(0, t))).dot(face_normal(ico, t)) < 0;
    EXPECT_EQ(caster.contains(x), inside) << x.transpose();
    (inside ? in : out) += 1;
  }
  EXPECT_GT(in, 50);
  EXPECT_GT(out, 50);
  // The nodule (not convex-checked): shrunk and grown vertices.
  const Scene& s = scene();
  const SurfaceRayCaster nod(s.sm->model().mesh, s.L);
  const Eigen::Vector3d c = s.sm->model().mesh.vertices.rowwise().mean() * s.L;
  for (int v = 0; v < s.sm->model().num_vertices(); v += 7) {
    const Eigen::Vector3d p = s.sm->model().mesh.vertices.col(v) * s.L;
    EXPECT_TRUE(nod.contains(c + 0.7 * (p - c)));
    EXPECT_FALSE(nod.contains(c + 1.3 * (p - c)));
  }
}

TEST(SurfaceRayCaster, BadInputIsRefusedWithItsName) {
  const TriangleMesh ico = icosahedron();
  expect_msg([&] { SurfaceRayCaster(ico, 0.0); }, "length scale");
  expect_msg([&] { SurfaceRayCaster(ico, std::nan("")); }, "length scale");
  expect_msg([&] { SurfaceRayCaster(TriangleMesh(), 1.0); }, "no triangles");
  TriangleMesh bad = ico;
  bad.faces(1, 3) = bad.num_vertices();
  expect_msg([&] { SurfaceRayCaster(bad, 1.0); }, "face index");
  bad = ico;
  bad.vertices(0, 2) = std::nan("");
  expect_msg([&] { SurfaceRayCaster(bad, 1.0); }, "not finite");
  const SurfaceRayCaster caster(ico, 1.0);
  const Eigen::Vector3d nan(std::nan(""), 0, 0);
  expect_msg([&] { caster.first_hit(nan, Eigen::Vector3d::Zero()); }, "segment start");
  expect_msg([&] { caster.first_hit(Eigen::Vector3d::Zero(), nan); }, "segment end");
  expect_msg([&] { caster.closest_point(nan, 1.0); }, "query point");
  expect_msg([&] { caster.closest_point(Eigen::Vector3d::Zero(), 0.0); }, "max distance");
  expect_msg([&] { caster.contains(nan); }, "query point");
}

TEST(PointProbe, PressingDownOnTheTopGivesTheGodObjectForceAtTheAnalyticEntryPoint) {
  const Scene& s = scene();
  const TriangleMesh mesh_m = scaled(s.sm->model().mesh, s.L);
  PointProbe probe(s.sm, 0.6, 0.4);
  // Straight down (-z) through a point of the top triangle, from 3 mm above.
  const SurfacePoint q{s.t0, Eigen::Vector3d(0.2, 0.5, 0.3)};
  const Eigen::Vector3d xq = surface_position(s.sm->model().mesh, q) * s.L, down(0, 0, -1);
  const Eigen::Vector3d start = xq - 3e-3 * down;
  EXPECT_FALSE(probe.update(start).in_contact);
  EXPECT_FALSE(probe.update(start + 2e-3 * down).in_contact);  // still above
  const Eigen::Vector3d d1 = start + 4e-3 * down;
  const std::optional<Crossing> entry = analytic_first_crossing(mesh_m, start + 2e-3 * down, d1);
  ASSERT_TRUE(entry);
  ASSERT_EQ(entry->triangle, s.t0);
  GodObject ref(s.sm, 0.6, 0.4);
  ref.begin_contact({entry->triangle, entry->bary});
  for (double depth : {4e-3, 4.5e-3, 5.5e-3}) {
    const Eigen::Vector3d device = start + depth * down;
    const GodObjectState& st = probe.update(device);
    const GodObjectState& r = ref.update(device);
    ASSERT_TRUE(st.in_contact);
    ASSERT_TRUE(r.in_contact);
    EXPECT_EQ(st.proxy.triangle, s.t0);
    EXPECT_LT((st.proxy_position - xq).norm(), 1e-9 * s.L);
    EXPECT_LT((st.contact_force - r.contact_force).norm(), 1e-9 * r.contact_force.norm());
    EXPECT_GT(st.device_force.z(), 0.0);  // pushes the device up
    // f = K^H(x_C) u_H, independently
    const Eigen::Vector3d f = s.sm->haptic_stiffness(q) * (device - xq);
    EXPECT_LT((st.contact_force - f).norm(), 1e-8 * f.norm());
  }
  const Eigen::Matrix3Xd u = probe.deformation(), u_ref = ref.deformation();
  EXPECT_LT((u - u_ref).norm(), 1e-9 * u_ref.norm());
  EXPECT_GT(u.norm(), 0.0);
}

TEST(PointProbe, FrictionlessSlidingFollowsTheClosestPoint) {
  const Scene& s = scene();
  const TriangleMesh& mesh = s.sm->model().mesh;
  PointProbe probe(s.sm, 0.0, 0.0);
  probe.update(s.x0 + 2e-3 * s.n0);
  ASSERT_TRUE(probe.update(s.x0 - 1e-3 * s.n0).in_contact);
  for (int k = 1; k <= 12; ++k) {
    const Eigen::Vector3d device = s.x0 + 0.5e-3 * k * s.tangent - 1e-3 * s.n0;
    const GodObjectState& st = probe.update(device);
    ASSERT_TRUE(st.in_contact) << k;
    const SurfacePoint ref = closest_surface_point(mesh, device / s.L);
    EXPECT_LT((st.proxy_position - surface_position(mesh, ref) * s.L).norm(), 1e-9 * s.L) << k;
    EXPECT_GT(st.device_force.dot(st.normal), 0.0) << k;
  }
}

TEST(PointProbe, AFastMoveThroughTheObjectStartsContactWhereItEnters) {
  // From above the top to below the whole object in one step: the device ends outside,
  // where a closest-point test sees no contact; the ray test finds the entry at the top.
  const Scene& s = scene();
  PointProbe probe(s.sm, 100.0, 100.0);
  probe.update(s.x0 + 1e-3 * s.n0);
  const Eigen::Vector3d device = s.x0 - 0.2 * s.n0;
  ASSERT_FALSE(probe.ray_caster().contains(device));
  const GodObjectState& st = probe.update(device);
  ASSERT_TRUE(st.in_contact);
  EXPECT_EQ(st.proxy.triangle, s.t0);
  EXPECT_LT((st.proxy_position - s.x0).norm(), 1e-9 * s.L);
  const Eigen::Vector3d f = s.sm->haptic_stiffness(st.proxy) * (device - s.x0);
  EXPECT_LT((st.contact_force - f).norm(), 1e-8 * f.norm());
}

TEST(PointProbe, LeavingReleasesWithZeroForce) {
  const Scene& s = scene();
  PointProbe probe(s.sm, 0.5, 0.3);
  probe.update(s.x0 + 1e-3 * s.n0);
  ASSERT_TRUE(probe.update(s.x0 - 1e-3 * s.n0).in_contact);
  EXPECT_GT(probe.state().device_force.norm(), 0.0);
  const GodObjectState& st = probe.update(s.x0 + 0.5e-3 * s.n0);
  EXPECT_FALSE(st.in_contact);
  EXPECT_EQ(st.contact_force, Eigen::Vector3d::Zero());
  EXPECT_EQ(st.device_force, Eigen::Vector3d::Zero());
  EXPECT_EQ(probe.deformation().norm(), 0.0);
  // Moving around above the surface does not start contact; going in again does.
  EXPECT_FALSE(probe.update(s.x0 + 1e-3 * s.n0 + 1e-3 * s.tangent).in_contact);
  EXPECT_TRUE(probe.update(s.x0 - 1e-3 * s.n0).in_contact);
}

TEST(PointProbe, StartingInsideBeginsAtTheClosestPoint) {
  const Scene& s = scene();
  const TriangleMesh& mesh = s.sm->model().mesh;
  const Eigen::Vector3d inside = s.x0 - 1.5e-3 * s.n0 + 0.3e-3 * s.tangent;
  const SurfacePoint ref = closest_surface_point(mesh, inside / s.L);
  const Eigen::Vector3d xc = surface_position(mesh, ref) * s.L;
  for (double mu : {0.0, 0.8}) {
    PointProbe probe(s.sm, mu, mu / 2);
    const GodObjectState& st = probe.update(inside);
    ASSERT_TRUE(st.in_contact);
    EXPECT_LT((st.proxy_position - xc).norm(), 1e-9 * s.L);
    const Eigen::Vector3d f = s.sm->haptic_stiffness(st.proxy) * (inside - st.proxy_position);
    EXPECT_LT((st.contact_force - f).norm(), 1e-9 * f.norm());
    // After reset the same holds; starting outside does not touch.
    probe.reset();
    EXPECT_FALSE(probe.state().in_contact);
    EXPECT_FALSE(probe.previous_position());
    EXPECT_FALSE(probe.update(s.x0 + 1e-3 * s.n0).in_contact);
    probe.reset();
    EXPECT_TRUE(probe.update(inside).in_contact);
  }
  // Deep inside (the centre): the closest point over the whole surface.
  PointProbe probe(s.sm, 0.0, 0.0);
  const Eigen::Vector3d deep = mesh.vertices.rowwise().mean() * s.L;
  const GodObjectState& st = probe.update(deep);
  ASSERT_TRUE(st.in_contact);
  const SurfacePoint r = closest_surface_point(mesh, deep / s.L);
  EXPECT_NEAR((st.proxy_position - deep).norm(), (surface_position(mesh, r) * s.L - deep).norm(), 1e-12);
}

TEST(PointProbe, NonFiniteInputThrowsAndKeepsTheState) {
  const Scene& s = scene();
  expect_msg([&] { PointProbe(nullptr, 0.5, 0.3); }, "null surface stiffness");
  expect_msg([&] { PointProbe(s.sm, 0.3, 0.5); }, "kinetic friction");
  PointProbe probe(s.sm, 0.5, 0.3);
  expect_msg([&] { probe.update(Eigen::Vector3d(std::nan(""), 0, 0)); }, "device position");
  EXPECT_FALSE(probe.previous_position());
  probe.update(s.x0 + 1e-3 * s.n0);
  probe.update(s.x0 - 1e-3 * s.n0);
  const GodObjectState before = probe.state();
  const Eigen::Vector3d prev = *probe.previous_position();
  ASSERT_TRUE(before.in_contact);
  expect_msg([&] { probe.update(Eigen::Vector3d(0, std::nan(""), 0)); }, "device position");
  expect_msg([&] { probe.update(Eigen::Vector3d(0, 0, INFINITY)); }, "device position");
  EXPECT_EQ(probe.state().proxy_position, before.proxy_position);
  EXPECT_EQ(probe.state().contact_force, before.contact_force);
  EXPECT_EQ(probe.state().in_contact, before.in_contact);
  EXPECT_EQ(*probe.previous_position(), prev);
}
