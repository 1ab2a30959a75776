// The synthetic probing robot: without noise its displacements are the FEM solution for
// the applied force (a direct sparse solve, not the GFs), its camera sees exactly the
// front-facing, unoccluded vertices in its field of view (analytic spheres), and the
// registration error and noise show up as stated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "../core/fixtures.h"
#include "deformable_gf/measured/synthetic_probing.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"

using namespace deformable_gf;

namespace {

const double kG = 2e4;

ProbePlan nodule_plan(const GFModel& m, int level, PressSpec press) {
  return plan_probes(recover_subdivision_hierarchy(m.mesh, level), m.length_scale_m, level, m.fixed, press);
}

// G = kG, a camera above and in front of the nodule (radius 5 cm about the origin).
SyntheticProbingOptions nodule_options() {
  SyntheticProbingOptions o;
  o.shear_modulus_pa = kG;
  DepthCamera c;
  c.camera_in_world = camera_looking_at(Eigen::Vector3d(0, -0.12, 0.2), Eigen::Vector3d::Zero());
  o.cameras = {c};
  return o;
}

TriangleMesh sphere_mesh(int levels, double r, const Eigen::Vector3d& c) {
  TriangleMesh s = loop_subdivide(icosahedron(), levels).mesh;
  for (int v = 0; v < s.num_vertices(); ++v) s.vertices.col(v) = c + r * s.vertices.col(v).normalized();
  return s;
}

// Whether the segment a -> b passes through the ball (c, r) (strictly inside).
bool segment_hits_ball(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double r) {
  const Eigen::Vector3d d = b - a;
  const double t = std::clamp((c - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
  return (a + t * d - c).norm() < r;
}

// 1 for each vertex the camera sees (the object at the world origin).
std::vector<char> seen_mask(const TriangleMesh& mesh, const DepthCamera& cam) {
  std::vector<char> out(mesh.num_vertices(), 0);
  for (int v : visible_vertices(mesh, Eigen::Isometry3d::Identity(), cam)) out[v] = 1;
  return out;
}

}  // namespace

TEST(SyntheticProbing, DisplacementsAreTheFemSolutionForTheForce) {
  const auto& f = test::nodule_fixture(2, GFPrecision::Float64);
  const GFModel& m = *f.model;
  const ProbePlan plan = nodule_plan(m, 1, {PressSpec::Kind::Force, 1.5});
  SyntheticProbingOptions o = nodule_options();
  o.directions = 3;
  const SyntheticSession s = simulate_probing(m, plan, o);
  ASSERT_EQ(s.presses.size(), 3 * plan.probes.size());
  const Eigen::Matrix3Xd rest = rest_positions_m(m);
  const double L = m.length_scale_m;
  for (const SyntheticPress& p : s.presses) {
    const int v = p.record.vertex;
    EXPECT_NEAR(p.true_force_n.norm(), 1.5, 1e-12);
    // Direct FEM solve with the traction f / a_v on the pressed vertex, support held.
    const Eigen::Matrix3Xd pT = p.true_force_n / (m.areas(v) * L * L);
    const test::DirectResult d = test::direct_solve(f, kG, {}, Eigen::Matrix3Xd(3, 0), {v}, pT);
    const double scale = d.u.cwiseAbs().maxCoeff();
    EXPECT_LT((p.displacement_m - d.u).cwiseAbs().maxCoeff(), 1e-9 * scale) << "vertex " << v;
    // Noise-free and exactly registered: the record is the truth at every seen vertex.
    EXPECT_LT((p.record.force_n - p.true_force_n).norm(), 1e-12);
    ASSERT_FALSE(p.record.displacements.empty());
    for (const ObservedDisplacement& od : p.record.displacements)
      EXPECT_LT((od.u_m - p.displacement_m.col(od.vertex)).norm(), 1e-12 * (1 + rest.col(od.vertex).norm()));
    // The probe tip sits on the deformed vertex.
    EXPECT_LT((p.probe_in_world.translation() - rest.col(v) - p.displacement_m.col(v)).norm(), 1e-15);
    // ... and the record carries it: the pressed vertex's displacement
    ASSERT_TRUE(p.record.has_tip);
    EXPECT_LT((p.record.tip_m - rest.col(v) - p.displacement_m.col(v)).norm(), 1e-15);
  }
  // Three presses per target in independent directions.
  const Eigen::Matrix3d dirs = (Eigen::Matrix3d() << s.presses[0].true_force_n, s.presses[1].true_force_n,
                                s.presses[2].true_force_n).finished();
  EXPECT_GT(std::abs(dirs.determinant()), 0.01);
}

// Six cameras around the nodule see every free vertex: each press is observed in full,
// the first camera's view of a vertex seen twice, and every vertex's record is the truth.
TEST(SyntheticProbing, CamerasAllAroundObserveEveryVertex) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float64).model;
  const ProbePlan plan = nodule_plan(m, 1, {PressSpec::Kind::Force, 1.0});
  SyntheticProbingOptions o = nodule_options();
  o.cameras.clear();
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.3, 0, 0.01), Eigen::Vector3d(-0.3, 0, 0.01), Eigen::Vector3d(0, 0.3, 0.01),
                                    Eigen::Vector3d(0, -0.3, 0.01), Eigen::Vector3d(0.01, 0, 0.3), Eigen::Vector3d(0.01, 0, -0.3)}) {
    DepthCamera c;
    c.camera_in_world = camera_looking_at(eye, Eigen::Vector3d::Zero());
    o.cameras.push_back(c);
  }
  const SyntheticSession s = simulate_probing(m, plan, o);
  ASSERT_EQ(s.camera_in_world.size(), 6u);
  for (const SyntheticPress& p : s.presses) {
    ASSERT_EQ(p.views.size(), 6u);
    std::vector<int> seen;
    for (const ObservedDisplacement& od : p.record.displacements) {
      seen.push_back(od.vertex);
      EXPECT_LT((od.u_m - p.displacement_m.col(od.vertex)).norm(), 1e-15) << "vertex " << od.vertex;
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_TRUE(std::adjacent_find(seen.begin(), seen.end()) == seen.end()) << "a vertex recorded twice";
    std::vector<int> all(m.num_vertices());
    std::iota(all.begin(), all.end(), 0);
    EXPECT_EQ(seen, all);
  }
}

TEST(SyntheticProbing, DepthPressesMoveTheVertexByTheDepth) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float64).model;
  const ProbePlan plan = nodule_plan(m, 1, {PressSpec::Kind::Depth, 0.002});
  SyntheticProbingOptions o = nodule_options();
  const SyntheticSession s = simulate_probing(m, plan, o);
  for (size_t k = 0; k < s.presses.size(); ++k)
    EXPECT_NEAR(plan.probes[k].approach.dot(s.presses[k].displacement_m.col(plan.probes[k].vertex)), 0.002, 1e-14);
}

TEST(SyntheticProbing, RegistrationErrorAndNoiseShowAsStated) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float64).model;
  const ProbePlan plan = nodule_plan(m, 1, {PressSpec::Kind::Force, 1.0});
  SyntheticProbingOptions o = nodule_options();
  o.object_in_world = Eigen::Translation3d(0.1, -0.2, 0.05) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  o.registration_error = Eigen::Translation3d(0.002, 0, -0.001) * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ());
  const SyntheticSession s = simulate_probing(m, plan, o);
  const Eigen::Matrix3Xd rest = rest_positions_m(m);
  const Eigen::Isometry3d E_inv = o.registration_error.inverse();
  for (const SyntheticPress& p : s.presses) {
    // Seen in the registered frame: E^-1 applied to the true deformed position.
    for (const ObservedDisplacement& od : p.record.displacements) {
      const Eigen::Vector3d x = rest.col(od.vertex) + p.displacement_m.col(od.vertex);
      EXPECT_LT((od.u_m - (E_inv * x - rest.col(od.vertex))).norm(), 1e-12);
    }
    EXPECT_LT((p.record.force_n - E_inv.linear() * p.true_force_n).norm(), 1e-12);
  }

  // Force noise: the measured-minus-true components have the stated deviation.
  o = nodule_options();
  o.force_noise_n = 0.05;
  o.repeats = 40;
  const SyntheticSession noisy = simulate_probing(m, plan, o);
  double sq = 0;
  int n = 0;
  for (const SyntheticPress& p : noisy.presses) sq += (p.record.force_n - p.true_force_n).squaredNorm(), n += 3;
  EXPECT_NEAR(std::sqrt(sq / n), 0.05, 0.05 * 4 / std::sqrt(n)) << n << " samples";  // 4 standard errors (~sigma/sqrt(2n))

  // Depth noise: each point stays on the ray from the camera through its vertex.
  o.force_noise_n = 0;
  o.repeats = 1;
  o.cameras[0].depth_noise_m = 1e-3;
  const SyntheticSession deep = simulate_probing(m, plan, o);
  double dsq = 0;
  int dn = 0;
  const Eigen::Isometry3d cam_inv = o.cameras[0].camera_in_world.inverse();
  for (const SyntheticPress& p : deep.presses)
    for (size_t k = 0; k < p.views[0].vertex.size(); ++k) {
      const int v = p.views[0].vertex[k];
      const Eigen::Vector3d truth = cam_inv * (rest.col(v) + p.displacement_m.col(v)), seen = p.views[0].points_m.col(k);
      EXPECT_LT(truth.normalized().cross(seen.normalized()).norm(), 1e-12);
      dsq += std::pow(seen.norm() - truth.norm(), 2), ++dn;
    }
  ASSERT_GT(dn, 100);
  EXPECT_NEAR(std::sqrt(dsq / dn), 1e-3, 1e-3 * 4 / std::sqrt(2.0 * dn));
}

// A sphere seen from outside: a vertex x is front-facing iff (eye - x).(x - c) > 0. The
// polyhedron differs from the sphere near the silhouette, so vertices within a thin band
// there may go either way; all others must be decided as on the sphere.
TEST(SyntheticProbing, CameraSeesOnlyFrontFacingUnoccludedVerticesInItsView) {
  const double R = 0.05;
  const Eigen::Vector3d c(0.01, -0.02, 0.0);
  const TriangleMesh big = sphere_mesh(3, R, c);
  DepthCamera cam;
  const Eigen::Vector3d eye(0.02, -0.03, 0.3);
  cam.camera_in_world = Eigen::Translation3d(eye) * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX());  // looks along -z
  cam.fov_x_rad = cam.fov_y_rad = 1.2;
  const std::vector<char> is_seen = seen_mask(big, cam);
  int front = 0;
  for (int v = 0; v < big.num_vertices(); ++v) {
    const Eigen::Vector3d x = big.vertices.col(v);
    const double facing = (eye - x).normalized().dot((x - c).normalized());  // cosine of the view angle
    if (facing > 0.1) {
      EXPECT_TRUE(is_seen[v]) << "front-facing vertex " << v << " not seen";
    } else if (facing < -0.1) {
      EXPECT_FALSE(is_seen[v]) << "back-facing vertex " << v << " seen";
    }
    front += facing > 0.1;
  }
  EXPECT_GT(front, 100);

  // Occlusion: a small ball between the camera and the big one hides what is behind it.
  const Eigen::Vector3d c2(0.015, -0.025, 0.12);
  const double r2 = 0.02;
  TriangleMesh both = big;
  const TriangleMesh small = sphere_mesh(2, r2, c2);
  both.vertices.conservativeResize(3, big.num_vertices() + small.num_vertices());
  both.vertices.rightCols(small.num_vertices()) = small.vertices;
  both.faces.conservativeResize(3, big.num_faces() + small.num_faces());
  both.faces.rightCols(small.num_faces()) = small.faces.array() + big.num_vertices();
  const std::vector<char> is_seen2 = seen_mask(both, cam);
  int hidden = 0;
  for (int v = 0; v < big.num_vertices(); ++v) {
    const Eigen::Vector3d x = big.vertices.col(v);
    if (segment_hits_ball(eye, x, c2, r2 * 0.95)) {  // behind the small ball (its polyhedron holds the ball of 0.95 r2)
      EXPECT_FALSE(is_seen2[v]) << "occluded vertex " << v << " seen";
      ++hidden;
    } else if (!segment_hits_ball(eye, x, c2, r2 * 1.01)) {  // clear of its circumscribed ball
      EXPECT_EQ(is_seen2[v], is_seen[v]) << "vertex " << v << " not behind the small ball";
    }
  }
  EXPECT_GT(hidden, 20);

  // Field of view and range: a narrow view sees only what lies within its half-angles.
  DepthCamera narrow = cam;
  narrow.fov_x_rad = 0.1;
  narrow.fov_y_rad = 0.3;
  for (int v : visible_vertices(big, Eigen::Isometry3d::Identity(), narrow)) {
    const Eigen::Vector3d xc = narrow.camera_in_world.inverse() * big.vertices.col(v);
    EXPECT_LE(std::abs(std::atan2(xc.x(), xc.z())), 0.05 + 1e-12);
    EXPECT_LE(std::abs(std::atan2(xc.y(), xc.z())), 0.15 + 1e-12);
    EXPECT_TRUE(is_seen[v]);
  }
  DepthCamera near = cam;
  near.max_range_m = 0.26;
  for (int v : visible_vertices(big, Eigen::Isometry3d::Identity(), near))
    EXPECT_LE((big.vertices.col(v) - eye).norm(), 0.26);
  EXPECT_FALSE(visible_vertices(big, Eigen::Isometry3d::Identity(), near).empty());
}

// A depth image of a sphere: every pixel whose ray passes inside the polyhedron's inscribed
// ball hits, none whose ray misses the circumscribed ball does, and each hit lies on the
// polyhedron (between the two balls), on its pixel's ray.
TEST(SyntheticProbing, DepthImageOfASphere) {
  const double R = 0.05;
  const Eigen::Vector3d c(0.01, -0.02, 0.0);
  const TriangleMesh ball = sphere_mesh(3, R, c);
  double inradius = R;
  for (int f = 0; f < ball.num_faces(); ++f) {
    const Eigen::Vector3d a = ball.vertices.col(ball.faces(0, f)), b = ball.vertices.col(ball.faces(1, f)),
                          d = ball.vertices.col(ball.faces(2, f));
    inradius = std::min(inradius, std::abs((a - c).dot((b - a).cross(d - a).normalized())));
  }
  DepthCamera cam;
  cam.camera_in_world = camera_looking_at(Eigen::Vector3d(0.05, -0.1, 0.25), c);
  cam.fov_x_rad = 0.5;
  cam.fov_y_rad = 0.4;
  cam.width = 40;
  cam.height = 32;
  const Eigen::Matrix3Xd img = depth_image(ball, Eigen::Isometry3d::Identity(), cam);
  const Eigen::Vector3d eye = cam.camera_in_world.translation();
  int surely_hit = 0, maybe = 0;
  for (int j = 0; j < cam.height; ++j)
    for (int i = 0; i < cam.width; ++i) {
      const Eigen::Vector3d ray = cam.camera_in_world.linear() *
                                  Eigen::Vector3d(std::tan(0.25) * (2 * (i + 0.5) / 40 - 1), std::tan(0.2) * (2 * (j + 0.5) / 32 - 1), 1).normalized();
      const double miss = (c - eye - ray * ray.dot(c - eye)).norm();  // distance of the centre from the ray
      surely_hit += miss < inradius;
      maybe += miss < inradius || miss < R;
    }
  EXPECT_GE(img.cols(), surely_hit);
  EXPECT_LE(img.cols(), maybe);
  EXPECT_GT(surely_hit, 100);
  for (Eigen::Index k = 0; k < img.cols(); ++k) {
    const Eigen::Vector3d x = cam.camera_in_world * Eigen::Vector3d(img.col(k));
    EXPECT_GE((x - c).norm(), inradius - 1e-12);
    EXPECT_LE((x - c).norm(), R + 1e-12);
    EXPECT_GT((eye - x).dot(x - c), 0) << "a hit on the far side";
  }
}

TEST(SyntheticProbing, BadInputIsRefused) {
  const GFModel& m = *test::nodule_fixture(2, GFPrecision::Float64).model;
  ProbePlan plan = nodule_plan(m, 1, {PressSpec::Kind::Force, 1.0});
  SyntheticProbingOptions o = nodule_options();
  test::expect_msg([&] { o.shear_modulus_pa = -1; simulate_probing(m, plan, o); }, "shear modulus");
  o = nodule_options();
  test::expect_msg([&] { o.directions = 2; simulate_probing(m, plan, o); }, "directions");
  o = nodule_options();
  test::expect_msg([&] { o.cameras.clear(); simulate_probing(m, plan, o); }, "at least one camera");
  o = nodule_options();
  test::expect_msg([&] { o.cameras[0].fov_x_rad = 4; simulate_probing(m, plan, o); }, "field of view");
  o = nodule_options();
  test::expect_msg([&] { o.cameras[0].width = o.cameras[0].height = 8; simulate_probing(m, plan, o); }, "not markers");
  o = nodule_options();
  ProbePlan other = plan;
  other.num_vertices += 1;
  test::expect_msg([&] { simulate_probing(m, other, o); }, "plan is for a mesh");
  ProbePlan held = plan;
  held.probes[0].vertex = m.fixed[0];
  test::expect_msg([&] { simulate_probing(m, held, o); }, "no GF column");
}
