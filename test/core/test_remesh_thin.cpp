// gf_remesh on thin and sharp parts with its default options (thesis 3.2.6): a rotor (thin
// blades on a hub) and a fandisk-like prism (chamfer, sharp ridge, V groove), generated here,
// must give outputs that TetGen's self-intersection check (gf_precompute's) accepts, within
// the Hausdorff gate; the gates themselves (Hausdorff, output size) and the diagnosis of an
// outlier vertex.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <vector>

#include "deformable_gf/contact/surface_ray_caster.h"
#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/remesh/displaced_subdivision.h"
#include "deformable_gf/remesh/mesh_defects.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/remesh/remesh.h"
#include "deformable_gf/precompute/rbvp_setup.h"
#include "deformable_gf/precompute/tet_mesh.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

using Profile = std::vector<Eigen::Vector2d>;

// The prism over a counter-clockwise polygon that is star-shaped about the origin, z in
// [0, height]: sides cut into pieces of at most `seg`, `layers` rows of side quads, caps fanned
// from the origin. Closed, manifold, outward.
TriangleMesh prism(const Profile& profile, double height, double seg, int layers) {
  Profile ring;
  for (size_t i = 0; i < profile.size(); ++i) {
    const Eigen::Vector2d a = profile[i], b = profile[(i + 1) % profile.size()];
    const int k = std::max(1, static_cast<int>(std::ceil((b - a).norm() / seg)));
    for (int j = 0; j < k; ++j) ring.push_back(a + (b - a) * j / k);
  }
  const int m = static_cast<int>(ring.size());
  TriangleMesh t;
  t.vertices.resize(3, m * (layers + 1) + 2);
  for (int l = 0; l <= layers; ++l)
    for (int i = 0; i < m; ++i) t.vertices.col(l * m + i) << ring[i], height * l / layers;
  const int bottom = m * (layers + 1), top = bottom + 1;
  t.vertices.col(bottom) << 0, 0, 0;
  t.vertices.col(top) << 0, 0, height;
  t.faces.resize(3, 2 * m * layers + 2 * m);
  int f = 0;
  for (int l = 0; l < layers; ++l)
    for (int i = 0; i < m; ++i) {
      const int a = l * m + i, b = l * m + (i + 1) % m, c = b + m, d = a + m;
      t.faces.col(f++) << a, b, c;
      t.faces.col(f++) << a, c, d;
    }
  for (int i = 0; i < m; ++i) {
    t.faces.col(f++) << bottom, (i + 1) % m, i;
    t.faces.col(f++) << top, layers * m + i, layers * m + (i + 1) % m;
  }
  return t;
}

// Three blades of thickness `thickness` from a hub of radius 0.3 to radius 1, 0.3 high.
TriangleMesh rotor(double thickness) {
  const int blades = 3, arc = 12;
  const double r = 0.3, R = 1.0, half = std::asin(thickness / 2 / r);
  Profile p;
  for (int k = 0; k < blades; ++k) {
    const double th = 2 * M_PI * k / blades;
    const Eigen::Rotation2Dd turn(th);
    const double x0 = std::sqrt(r * r - thickness * thickness / 4);
    for (const Eigen::Vector2d& q : {Eigen::Vector2d(x0, -thickness / 2), Eigen::Vector2d(R, -thickness / 2),
                                     Eigen::Vector2d(R, thickness / 2), Eigen::Vector2d(x0, thickness / 2)})
      p.push_back(turn * q);
    const double a0 = th + half, a1 = th + 2 * M_PI / blades - half;
    for (int j = 1; j < arc; ++j) {
      const double a = a0 + (a1 - a0) * j / arc;
      p.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  return prism(p, 0.3, 0.05, 6);
}

// A block with a chamfer, a V groove and a sharp ridge (about 18 degrees) along z.
TriangleMesh fandisk_like() {
  const Profile p = {{-1, -0.6}, {1, -0.6},    {1, 0.2},     {0.6, 0.6},   {0.25, 0.6}, {0.1, 0.25},
                     {-0.05, 0.6}, {-0.3, 0.6}, {-0.75, 1.3}, {-0.7, 0.6}, {-1, 0.6}};
  return prism(p, 0.8, 0.05, 16);
}

// Largest distance of the output's vertices from the input surface, by an exhaustive
// closest-point search (no Bullet, no CGAL).
double farthest_vertex(const TriangleMesh& out, const TriangleMesh& in) {
  double worst = 0;
  for (int v = 0; v < out.num_vertices(); ++v) {
    const Eigen::Vector3d x = out.vertices.col(v);
    worst = std::max(worst, (surface_position(in, closest_surface_point(in, x)) - x).norm());
  }
  return worst;
}

// The checks gf_remesh and gf_precompute apply, on a remesh() with default options.
void expect_sound_with_defaults(const TriangleMesh& in, const char* what) {
  ASSERT_EQ(check_closed_manifold(in), "") << what;
  ASSERT_EQ(count_self_intersections(in), 0) << what;
  const RemeshOptions o;
  RemeshResult r;
  try {
    r = remesh(in, o);
  } catch (const std::exception& e) {
    FAIL() << what << ": " << e.what();
  }
  const TriangleMesh& out = r.hierarchy.mesh;
  EXPECT_EQ(check_closed_manifold(out), "") << what;
  EXPECT_EQ(count_self_intersections(out), 0) << what;
  EXPECT_EQ(find_self_intersections(unit_surface(out, nullptr)), "") << what << "\n" << r.report.to_yaml();
  EXPECT_LT(r.report.hausdorff_relative(), o.max_hausdorff) << what;
  // The vertices the projection kept lie on the input, the others (the fold guard's) within the
  // Hausdorff distance; a vertex thrown to a far side would be off by up to the bound.
  EXPECT_LE(farthest_vertex(out, in), r.report.hausdorff + 1e-9 * r.report.bbox_diagonal) << what;
}

}  // namespace

TEST(RemeshThin, PointOnAThinSlabStaysOnItsSide) {
  // A slab 0.01 thick; a point on its top with the bound 0.2 would reach the bottom along -z.
  const TriangleMesh slab = prism({{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}, 0.01, 0.5, 1);
  const SurfaceRayCaster caster(slab, 1.0);
  Eigen::Matrix3Xd points(3, 3), normals(3, 3);
  points << 0.3, -0.2, 0.1, 0.4, 0.1, 0.2, 0.01, 0.012, 0.0093;  // on the top, 0.002 above, 0.0007 below it
  normals << 0, 0.6, 0, 0, 0, 0, 1, 0.8, 1;
  const Eigen::Vector3d top_points_z(0.01, 0.01, 0.01);
  ProjectionStats stats;
  Eigen::Matrix3Xd moved = points;
  project_along_normals(caster, normals, Eigen::VectorXd::Constant(3, 0.2), 0, 3, moved, stats);
  EXPECT_EQ(stats.hits, 3);
  EXPECT_EQ(stats.misses, 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(moved(2, i), top_points_z(i), 1e-12) << i;
  EXPECT_EQ(moved.col(0), points.col(0));  // on the surface: not moved
  // the tilted normal's crossing (0.0025 away) is kept; the inside point takes its near side
  EXPECT_NEAR((moved.col(1) - points.col(1)).norm(), 0.002 / 0.8, 1e-12);
  EXPECT_NEAR((moved.col(2) - points.col(2)).norm(), 0.0007, 1e-12);
}

TEST(RemeshThin, RotorWithDefaultsPassesTetGenAndTheGate) {
  // blades 0.02 thick: a fifth of the default base mesh's edge length
  expect_sound_with_defaults(rotor(0.02), "rotor");
}

TEST(RemeshThin, FandiskLikeWithDefaultsPassesTetGenAndTheGate) {
  expect_sound_with_defaults(fandisk_like(), "fandisk-like");
}

TEST(RemeshThin, HausdorffGateRefusesWithTheMeasuredValue) {
  const TriangleMesh in = fandisk_like();
  RemeshOptions o;
  o.base_faces = 1000;
  o.levels = 1;
  const RemeshResult ok = remesh(in, o);  // passes the default gate
  const double measured = ok.report.hausdorff_relative();
  ASSERT_GT(measured, 1e-3);
  // The gate is on the distance between the surfaces: an output vertex is at least this far
  // from the input, so a gate below that distance must refuse.
  const double vertex_lower_bound = farthest_vertex(ok.hierarchy.mesh, in) / ok.report.bbox_diagonal;
  EXPECT_LE(vertex_lower_bound, measured + 1e-9);
  o.max_hausdorff = 0.5 * measured;
  try {
    remesh(in, o);
    ADD_FAILURE() << "not refused at a gate of half the measured distance";
  } catch (const RemeshRefused& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("more than max_hausdorff"), std::string::npos) << msg;
    EXPECT_NE(msg.find("larger --base-faces"), std::string::npos) << msg;
    EXPECT_NEAR(e.result.report.hausdorff_relative(), measured, 1e-12);
  }
  // The tool: exit status 1, the measured value named, nothing written.
  const std::string dir = ::testing::TempDir(), input = dir + "dgf_gate_in.off", out = dir + "dgf_gate_out.off";
  write_off(input, in);
  std::remove(out.c_str());
  char gate[32];
  std::snprintf(gate, sizeof gate, "%.6g", 0.5 * measured);
  const test::ToolRun run = test::run(std::string(DGF_GF_REMESH) + " " + input + " " + out +
                                      " --base-faces 1000 --levels 1 --max-hausdorff " + gate);
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("more than max_hausdorff"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("nothing written"), std::string::npos) << run.output;
  EXPECT_FALSE(std::ifstream(out).good());
  std::remove(input.c_str());
}

TEST(RemeshThin, RunawaySizeIsRefusedBeforeAnyWork) {
  // An open tetrahedron: with fill_holes off it would be refused as open; the size comes first.
  TriangleMesh open = prism({{-1, -1}, {1, -1}, {0, 1}}, 1, 10, 1);
  open.faces.conservativeResize(3, open.num_faces() - 1);
  RemeshOptions o;
  o.fill_holes = false;
  o.base_faces = 640;
  o.levels = 8;
  try {
    remesh(open, o);
    ADD_FAILURE() << "not refused";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("would have up to " + std::to_string(640LL << 16) + " faces"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--max-output-faces"), std::string::npos) << msg;
  }
  // The bound is the face count F_0 4^L with F_0 = base_faces: one face more is allowed.
  const TriangleMesh closed = prism({{-1, -1}, {1, -1}, {0, 1}}, 1, 10, 1);
  o = RemeshOptions();
  ASSERT_EQ(closed.num_faces(), 12);
  o.base_faces = 12;  // not decimated
  o.levels = 2;
  o.max_output_faces = 191;
  EXPECT_THROW(remesh(closed, o), std::invalid_argument);
  o.max_output_faces = 192;
  o.max_hausdorff = 1;
  EXPECT_EQ(remesh(closed, o).report.output_faces, 192);
  const test::ToolRun run = test::run(std::string(DGF_GF_REMESH) + " " + DGF_DATA_DIR + "/bunny.off " +
                                      ::testing::TempDir() + "dgf_runaway.off --levels 8");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("more than max_output_faces 1000000"), std::string::npos) << run.output;
}

TEST(RemeshThin, OutlierVertexIsNamedNotCalledInverted) {
  TriangleMesh m = fandisk_like();
  ASSERT_EQ(check_closed_manifold(m), "");
  const int top = m.num_vertices() - 1;  // the top cap's centre
  ASSERT_EQ(m.vertices.col(top), Eigen::Vector3d(0, 0, 0.8));
  m.vertices.col(top) << 0, 0, -1000;  // through the block and far below: its fan turns inside out
  ASSERT_LT(enclosed_volume(m), 0);
  const std::string problem = check_closed_manifold(m);
  EXPECT_NE(problem.find("vertex " + std::to_string(top) + " at (0, 0, -1000) is an outlier"), std::string::npos)
      << problem;
  EXPECT_EQ(problem.find("inward"), std::string::npos) << problem;
  // gf_precompute's input check and gf_remesh give the same diagnosis
  try {
    check_precompute_input(m, 0.3);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("surface mesh refused: vertex " + std::to_string(top)), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find("reverse"), std::string::npos) << e.what();
  }
  RemeshOptions o;
  o.base_faces = 200;
  try {
    remesh(m, o);
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vertex " + std::to_string(top) + " is an outlier"), std::string::npos)
        << e.what();
  }
  // A truly inverted mesh is still called so, and a vertex far out that keeps the volume
  // positive is no orientation problem.
  TriangleMesh inverted = fandisk_like();
  inverted.faces.row(1).swap(inverted.faces.row(2));
  EXPECT_NE(check_closed_manifold(inverted).find("oriented inward"), std::string::npos);
  TriangleMesh spike = fandisk_like();
  spike.vertices.col(top) << 0, 0, 1000;
  EXPECT_EQ(check_closed_manifold(spike), "");
}

TEST(RemeshThin, FarComponentKeepsItsOrientation) {
  // A second block 1e7 away: about the origin its volume would be lost to round-off; each
  // component is measured about its own vertex.
  const TriangleMesh a = fandisk_like();
  TriangleMesh b = a;
  b.vertices.colwise() += Eigen::Vector3d(1e7, 3e6, -2e6);
  TriangleMesh two;
  two.vertices.resize(3, 2 * a.num_vertices());
  two.vertices << a.vertices, b.vertices;
  two.faces.resize(3, 2 * a.num_faces());
  two.faces << a.faces, (b.faces.array() + a.num_vertices()).matrix();
  EXPECT_EQ(check_closed_manifold(two), "");
  // The far one inverted and larger (scaled 2x about its vertex 0): that component is named.
  TriangleMesh big = b;
  big.vertices = ((b.vertices.colwise() - b.vertices.col(0)) * 2).colwise() + b.vertices.col(0);
  big.faces.row(1).swap(big.faces.row(2));
  two.vertices.rightCols(b.num_vertices()) = big.vertices;
  two.faces.rightCols(b.num_faces()) = (big.faces.array() + a.num_vertices()).matrix();
  const std::string problem = check_closed_manifold(two);
  EXPECT_NE(problem.find("1 of 2 connected components enclose negative volume (component of vertex " +
                         std::to_string(a.num_vertices())),
            std::string::npos)
      << problem;
}
