// gf_remesh (thesis 3.2.6): semi-regular remeshing of arbitrary closed meshes, checked against
// analytic geometry (a torus), the Loop vertex-count formula, and the refusal messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include "deformable_gf/remesh/displaced_subdivision.h"
#include "deformable_gf/remesh/mesh_defects.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/remesh/remesh.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"

using namespace deformable_gf;

namespace {

constexpr double kR = 1.0, kr = 0.4;  // torus radii

// Distance of x from the torus of radii kR, kr about the z axis (analytic).
double torus_distance(const Eigen::Vector3d& x) {
  const double q = std::hypot(x.x(), x.y()) - kR;
  return std::abs(std::hypot(q, x.z()) - kr);
}

Eigen::Vector3d torus_point(double u, double v) {
  return {(kR + kr * std::cos(v)) * std::cos(u), (kR + kr * std::cos(v)) * std::sin(u), kr * std::sin(v)};
}

// A torus mesh with irregular connectivity: jittered (u, v) grid, every quad split along a
// random diagonal (valences 4..8); all vertices exactly on the torus.
TriangleMesh irregular_torus(int nu, int nv, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  std::bernoulli_distribution coin(0.5);
  TriangleMesh m;
  m.vertices.resize(3, nu * nv);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      m.vertices.col(i * nv + j) = torus_point(2 * M_PI * (i + jitter(rng)) / nu, 2 * M_PI * (j + jitter(rng)) / nv);
  m.faces.resize(3, 2 * nu * nv);
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                d = i * nv + (j + 1) % nv;
      if (coin(rng)) {
        m.faces.col(f++) << a, b, c;
        m.faces.col(f++) << a, c, d;
      } else {
        m.faces.col(f++) << a, b, d;
        m.faces.col(f++) << b, c, d;
      }
    }
  return m;
}

// Max analytic torus distance over barycentric samples (k per edge) of every face.
double max_torus_distance(const TriangleMesh& m, int k) {
  double worst = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) {
        const double a = double(i) / k, b = double(j) / k;
        const Eigen::Vector3d x = (1 - a - b) * m.vertices.col(m.faces(0, f)) + a * m.vertices.col(m.faces(1, f)) +
                                  b * m.vertices.col(m.faces(2, f));
        worst = std::max(worst, torus_distance(x));
      }
  return worst;
}

// Removes the faces around vertex v (one hole per call, for vertices far apart).
TriangleMesh without_faces_at(const TriangleMesh& m, const std::vector<int>& vs) {
  std::vector<int> keep;
  for (int f = 0; f < m.num_faces(); ++f) {
    bool touches = false;
    for (int v : vs) touches |= (m.faces.col(f).array() == v).any();
    if (!touches) keep.push_back(f);
  }
  TriangleMesh out;
  out.vertices = m.vertices;
  out.faces.resize(3, keep.size());
  for (size_t i = 0; i < keep.size(); ++i) out.faces.col(i) = m.faces.col(keep[i]);
  return out;
}

std::string refusal(const TriangleMesh& m, const RemeshOptions& o) {
  try {
    remesh(m, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(not refused)";
}

TriangleMesh tetrahedron(const Eigen::Vector3d& c, double s) {
  TriangleMesh t;
  t.vertices.resize(3, 4);
  t.vertices << 1, -1, -1, 1, 1, -1, 1, -1, 1, 1, -1, -1;
  t.vertices = (s * t.vertices).colwise() + c;
  t.faces.resize(3, 4);
  t.faces << 0, 0, 0, 1, 2, 3, 1, 2, 1, 2, 3, 3;  // outward for this vertex set (checked below)
  return t;
}

TriangleMesh concatenate(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.vertices.resize(3, a.num_vertices() + b.num_vertices());
  m.vertices << a.vertices, b.vertices;
  m.faces.resize(3, a.num_faces() + b.num_faces());
  m.faces << a.faces, (b.faces.array() + a.num_vertices()).matrix();
  return m;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(Remesh, TorusReproducesTheSurfaceWithLoopVertexCount) {
  const TriangleMesh in = irregular_torus(48, 20, 7);
  ASSERT_EQ(check_closed_manifold(in), "");
  const double input_error = max_torus_distance(in, 8);  // the input's own chord error
  RemeshOptions o;
  o.base_faces = 400;
  o.levels = 2;
  const RemeshResult r = remesh(in, o);
  const TriangleMesh& out = r.hierarchy.mesh;
  const RemeshReport& rep = r.report;
  // V_L = V_0 + E_0 (4^L - 1) / 3 with E_0 = 3 F_0 / 2 (closed), F_L = 4^L F_0.
  EXPECT_LE(rep.base_faces, 400);
  EXPECT_GE(rep.base_faces, 380);
  EXPECT_EQ(rep.base_vertices, rep.base_faces / 2);  // genus 1: V - E + F = 0
  EXPECT_EQ(out.num_vertices(), loop_vertex_count(rep.base_vertices, 3 * rep.base_faces / 2, 2));
  EXPECT_EQ(out.num_vertices(), rep.base_vertices + rep.base_faces / 2 * 3 * 5);
  EXPECT_EQ(out.num_faces(), 16 * rep.base_faces);
  EXPECT_EQ(check_closed_manifold(out), "");
  EXPECT_EQ(rep.output_self_intersections, 0);
  EXPECT_EQ(rep.misses, 0);
  EXPECT_LT(rep.reverted, out.num_vertices() / 20);  // the fold guard puts back a few percent at most
  // Nested ids: the level-0 vertices are the base mesh, and Loop subdivision of it gives
  // exactly the output's connectivity.
  EXPECT_TRUE(out.vertices.leftCols(rep.base_vertices).isApprox(r.base.vertices));
  EXPECT_EQ(r.hierarchy.level_vertex_count.back(), out.num_vertices());
  EXPECT_TRUE(loop_subdivide(r.base, 2).mesh.faces == out.faces);

  // Every displaced vertex lies on the input surface, hence within the input's chord error of
  // the torus; the others (put back by the fold guard) within the Hausdorff distance of it.
  int on_input = 0;
  double worst_vertex = 0;
  for (int v = 0; v < out.num_vertices(); ++v) {
    const double t = torus_distance(out.vertices.col(v));
    on_input += t <= input_error + 1e-9;
    worst_vertex = std::max(worst_vertex, t);
  }
  EXPECT_GE(on_input, rep.displaced_vertices);
  EXPECT_LE(worst_vertex, rep.hausdorff + input_error + 1e-9);
  // Independent check of the reported Hausdorff distance: H(out, torus) is at least the
  // sampled analytic distance and at most H(out, in) + H(in, torus) (triangle inequality).
  const double sampled = max_torus_distance(out, 4);
  const double diag = rep.bbox_diagonal;
  EXPECT_LE(sampled, rep.hausdorff + input_error + 2 * o.hausdorff_error * diag);
  EXPECT_GE(rep.hausdorff, rep.hausdorff_output_to_input);
  EXPECT_GE(rep.hausdorff, rep.hausdorff_input_to_output);
  // Stated bound for this input: within 0.5% of the bounding-box diagonal (0.26% measured).
  EXPECT_LT(rep.hausdorff_relative(), 0.005) << rep.to_yaml();
  EXPECT_LT(sampled, 0.005 * diag);
  EXPECT_NEAR(diag, std::sqrt(2 * std::pow(2 * (kR + kr), 2) + std::pow(2 * kr, 2)), 0.05);
}

TEST(Remesh, OffFileKeepsTheNestedOrder) {
  RemeshOptions o;
  o.base_faces = 120;
  o.levels = 2;
  const RemeshResult r = remesh(irregular_torus(24, 12, 3), o);
  const std::string path = "/tmp/dgf_remesh_test_order.off";
  write_off(path, r.hierarchy.mesh, {"test", "second comment"});
  const TriangleMesh back = read_off(path);
  const TriangleMesh through_read_mesh = read_mesh(path);  // the reader gf_precompute --mesh uses
  std::remove(path.c_str());
  EXPECT_EQ(back.vertices, r.hierarchy.mesh.vertices);  // %.17g: exact
  EXPECT_EQ(back.faces, r.hierarchy.mesh.faces);
  // The file alone proves L levels of subdivision connectivity (connectivity, not positions).
  const SubdivisionHierarchy rec = recover_subdivision_hierarchy(back, 2);
  ASSERT_EQ(rec.levels(), 2);
  EXPECT_EQ(rec.level_vertex_count, r.hierarchy.level_vertex_count);
  for (int l = 0; l <= 2; ++l)
    EXPECT_TRUE(rec.level_faces[l].cols() == r.hierarchy.level_faces[l].cols() &&
                rec.level_faces[l] == r.hierarchy.level_faces[l]) << l;
  // read_mesh, as gf_precompute --mesh uses it, keeps the order too
  ASSERT_EQ(through_read_mesh.num_vertices(), back.num_vertices());
  EXPECT_EQ(through_read_mesh.vertices, back.vertices);
  EXPECT_EQ(recover_subdivision_hierarchy(through_read_mesh).levels(), 2);
}

TEST(Remesh, HolesAreFilledOrRefusedWithTheirCount) {
  const TriangleMesh torus = irregular_torus(48, 20, 11);
  const TriangleMesh open = without_faces_at(torus, {5 * 20 + 3, 30 * 20 + 12});  // two holes far apart
  TopologyDefects d = topology_defects(open);
  ASSERT_EQ(d.holes, 2);
  RemeshOptions o;
  o.base_faces = 240;
  o.levels = 1;
  o.fill_holes = false;
  const std::string msg = refusal(open, o);
  EXPECT_NE(msg.find("open: 2 holes with " + std::to_string(d.boundary_edges) + " boundary edges"), std::string::npos)
      << msg;
  o.fill_holes = true;
  const RemeshResult r = remesh(open, o);
  EXPECT_EQ(r.report.holes_filled, 2);
  EXPECT_EQ(r.report.hole_boundary_edges, d.boundary_edges);
  EXPECT_GT(r.report.hole_faces_added, 0);
  EXPECT_EQ(check_closed_manifold(r.surface), "");
  EXPECT_EQ(check_closed_manifold(r.hierarchy.mesh), "");
  // The filled patches are faired caps of small holes: the fit stays near the torus
  // (1.1% of the diagonal measured, at the caps).
  EXPECT_LT(max_torus_distance(r.hierarchy.mesh, 2), 0.02 * r.report.bbox_diagonal);
}

TEST(Remesh, RefusesNonManifoldDegenerateSelfIntersectingInputAndBadOptions) {
  RemeshOptions o;
  o.base_faces = 4;
  o.levels = 1;
  const TriangleMesh tet = tetrahedron(Eigen::Vector3d::Zero(), 1);
  ASSERT_EQ(check_closed_manifold(tet), "");
  // two tetrahedra sharing one vertex: a non-manifold vertex
  TriangleMesh bow = concatenate(tet, tetrahedron(Eigen::Vector3d(2, 2, 2), 1));
  for (int f = 0; f < bow.num_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      if (bow.faces(k, f) == 4) bow.faces(k, f) = 0;  // the second shares vertex 0 of the first
  EXPECT_NE(refusal(bow, o).find("non-manifold: 0 edges with more than two faces, 1 vertex whose faces do not form one fan"),
            std::string::npos) << refusal(bow, o);
  // a fin: a third face on an edge
  TriangleMesh fin = tet;
  fin.vertices.conservativeResize(3, 5);
  fin.vertices.col(4) << 3, 3, 3;
  fin.faces.conservativeResize(3, 5);
  fin.faces.col(4) << 0, 1, 4;
  EXPECT_NE(refusal(fin, o).find("non-manifold: 1 edge with more than two faces"), std::string::npos)
      << refusal(fin, o);
  // inconsistent orientation
  TriangleMesh flip = tet;
  flip.faces.col(0).tail<2>().reverseInPlace();
  EXPECT_NE(refusal(flip, o).find("not consistently oriented"), std::string::npos) << refusal(flip, o);
  // a zero-area face: vertex 3 moved onto the segment 0-1... keep it closed, make face (0,1,3) flat
  TriangleMesh flat = tet;
  flat.vertices.col(3) = 0.5 * (flat.vertices.col(0) + flat.vertices.col(1));
  EXPECT_NE(refusal(flat, o).find("degenerate (zero-area) face"), std::string::npos) << refusal(flat, o);
  // two interpenetrating closed tetrahedra
  const TriangleMesh crossing = concatenate(tet, tetrahedron(Eigen::Vector3d(0.5, 0.3, 0.2), 1));
  EXPECT_NE(refusal(crossing, o).find("self-intersects"), std::string::npos) << refusal(crossing, o);
  // an open mesh without filling: named as such
  o.fill_holes = false;
  EXPECT_NE(refusal(without_faces_at(tet, {3}), o).find("open: 1 hole with 3 boundary edges"), std::string::npos);
  // options
  RemeshOptions bad;
  bad.base_faces = 2;
  EXPECT_NE(refusal(tet, bad).find("base_faces must be at least 4"), std::string::npos);
  bad = RemeshOptions();
  bad.levels = 9;
  EXPECT_NE(refusal(tet, bad).find("levels must be in [0, 8]"), std::string::npos);
  bad = RemeshOptions();
  bad.max_displacement = 0;
  EXPECT_NE(refusal(tet, bad).find("max_displacement must be in (0, 1]"), std::string::npos);
  EXPECT_NE(refusal(TriangleMesh(), RemeshOptions()).find("no triangles"), std::string::npos);
}

TEST(Remesh, BunnyAtSmallSize) {
  const TriangleMesh bunny = read_off(std::string(DGF_DATA_DIR) + "/bunny.off");
  ASSERT_EQ(bunny.num_vertices(), 1839);
  RemeshOptions o;
  o.base_faces = 640;
  o.levels = 1;
  const RemeshResult r = remesh(bunny, o);
  EXPECT_EQ(r.report.output_vertices, loop_vertex_count(r.report.base_vertices, 3 * r.report.base_faces / 2, 1));
  EXPECT_EQ(check_closed_manifold(r.hierarchy.mesh), "");
  EXPECT_EQ(r.report.output_self_intersections, 0);
  // Stated bound: within 1.5% of the bounding-box diagonal (0.9% measured).
  EXPECT_LT(r.report.hausdorff_relative(), 0.015) << r.report.to_yaml();
  // Independent upper bound of H(input -> output): samples s of the input faces (k per edge,
  // every input point within delta = longest edge / k of one) and their nearest output vertex:
  // d(x, output) <= |x - s| + d(s, output) <= delta + min_w |s - w|.
  const int k = 2;
  double nearest = 0, longest = 0;
  const Eigen::Matrix3Xd& w = r.hierarchy.mesh.vertices;
  for (int f = 0; f < bunny.num_faces(); ++f) {
    const Eigen::Vector3d a = bunny.vertices.col(bunny.faces(0, f)), b = bunny.vertices.col(bunny.faces(1, f)),
                          c = bunny.vertices.col(bunny.faces(2, f));
    longest = std::max({longest, (a - b).norm(), (b - c).norm(), (c - a).norm()});
    for (int i = 0; i <= k; ++i)
      for (int j = 0; i + j <= k; ++j) {
        const Eigen::Vector3d x = a + (b - a) * i / k + (c - a) * j / k;
        nearest = std::max(nearest, (w.colwise() - x).colwise().squaredNorm().minCoeff());
      }
  }
  EXPECT_LE(r.report.hausdorff_input_to_output, std::sqrt(nearest) + longest / k);
}

TEST(Remesh, ToolWritesOffWithReportAndRefusesOpenInput) {
  const std::string out = "/tmp/dgf_remesh_tool.off", log = "/tmp/dgf_remesh_tool.log";
  const std::string cmd = std::string(DGF_GF_REMESH) + " " + DGF_DATA_DIR + "/bunny.off " + out +
                          " --base-faces 320 --levels 1 --report /tmp/dgf_remesh_tool.yaml > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const TriangleMesh m = read_off(out);
  const std::string yaml = slurp("/tmp/dgf_remesh_tool.yaml");
  EXPECT_NE(yaml.find("output_vertices: " + std::to_string(m.num_vertices())), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("hausdorff_relative: "), std::string::npos);
  EXPECT_NE(yaml.find("tetgen_self_intersection_check: passed"), std::string::npos) << yaml;
  // open input with --no-fill-holes: refused, the message names the holes
  TriangleMesh open = read_off(std::string(DGF_DATA_DIR) + "/bunny.off");
  open = without_faces_at(open, {0});
  write_off("/tmp/dgf_remesh_open.off", open);
  const std::string bad = std::string(DGF_GF_REMESH) + " /tmp/dgf_remesh_open.off " + out +
                          " --no-fill-holes > " + log + " 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  const std::string refused = slurp(log);
  EXPECT_NE(refused.find("the input is open: 1 hole with"), std::string::npos) << refused;
  for (const char* p : {"/tmp/dgf_remesh_tool.off", "/tmp/dgf_remesh_tool.yaml", "/tmp/dgf_remesh_tool.log",
                        "/tmp/dgf_remesh_open.off"})
    std::remove(p);
}

TEST(Remesh, ToolGatesACoarseFitByItsHausdorffDistance) {
  // The bunny on an 80-face base with 4 levels: 5.8% of the diagonal from the input (the ears),
  // above the default gate of 5%: refused with the value; under a raised gate it is written
  // and passes TetGen's check too.
  const std::string out = "/tmp/dgf_remesh_gate.off", log = "/tmp/dgf_remesh_gate.log";
  std::remove(out.c_str());
  const std::string cmd = std::string(DGF_GF_REMESH) + " " + DGF_DATA_DIR + "/bunny.off " + out +
                          " --base-faces 80 --levels 4";
  EXPECT_NE(std::system((cmd + " > " + log + " 2>&1").c_str()), 0);
  std::string text = slurp(log);
  EXPECT_NE(text.find("more than max_hausdorff 5%"), std::string::npos) << text;
  EXPECT_FALSE(std::ifstream(out).good()) << "written despite the refusal";
  ASSERT_EQ(std::system((cmd + " --max-hausdorff 0.07 > " + log + " 2>&1").c_str()), 0) << slurp(log);
  text = slurp(log);
  EXPECT_NE(text.find("TetGen's self-intersection check (the one gf_precompute applies): passed"), std::string::npos)
      << text;
  const TriangleMesh m = read_off(out);
  EXPECT_EQ(m.num_faces() % 256, 0);  // 4^4 F_0
  std::remove(out.c_str());
  std::remove(log.c_str());
}

TEST(Remesh, FoldGuardPutsBackAFoldedVertex) {
  // A flat hexagonal fan, centre vertex 6 last; moving it outside the ring folds faces over.
  Eigen::Matrix3Xd ring(3, 7);
  for (int k = 0; k < 6; ++k) ring.col(k) << std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0;
  ring.col(6).setZero();
  Eigen::Matrix3Xi faces(3, 6);
  for (int k = 0; k < 6; ++k) faces.col(k) << 6, k, (k + 1) % 6;
  Eigen::Matrix3Xd points = ring;
  points.col(6) << 3, 0, 0.01;
  Eigen::Matrix3Xd midpoint = ring;
  midpoint.col(6) << 0.1, 0, 0;
  EXPECT_EQ(revert_folds(faces, 6, {ring, midpoint}, points), 1);
  EXPECT_EQ(points, ring);
  // a small move that folds nothing stays
  points.col(6) << 0.2, 0.1, 0.05;
  EXPECT_EQ(revert_folds(faces, 6, {ring, midpoint}, points), 0);
  EXPECT_DOUBLE_EQ(points(0, 6), 0.2);
  try {
    revert_folds(faces, 6, {}, points);
    ADD_FAILURE() << "no fallbacks accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no fallback positions"), std::string::npos);
  }
}

TEST(Remesh, FoldGuardUndoesFinsAndCollapsedFaces) {
  // Two faces on the edge (0,0,0)-(1,0,0), wings 100 degrees apart in the fallback; displaced,
  // each wing turns 48 degrees (under the 60-degree limit) and they close to 4 degrees: a fin.
  auto wing = [](double deg, double side) {
    return Eigen::Vector3d(0.5, std::cos(deg * M_PI / 180), side * std::sin(deg * M_PI / 180));
  };
  Eigen::Matrix3Xd fallback(3, 4), points(3, 4);
  fallback << Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), wing(50, 1), wing(50, -1);
  points << Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), wing(2, 1), wing(2, -1);
  Eigen::Matrix3Xi faces(3, 2);
  faces << 0, 1, 1, 0, 2, 3;
  Eigen::Matrix3Xd p = points;
  EXPECT_EQ(revert_folds(faces, 2, {fallback}, p), 2);
  EXPECT_EQ(p, fallback);
  // 20 degrees apart is no fin: kept
  points.col(2) = wing(10, 1);
  points.col(3) = wing(10, -1);
  p = points;
  EXPECT_EQ(revert_folds(faces, 2, {fallback}, p), 0);
  EXPECT_EQ(p, points);
  // a wing moved onto the edge collapses its face
  points.col(2) << 0.5, 0, 0;
  p = points;
  EXPECT_EQ(revert_folds(faces, 2, {fallback}, p), 1);
  EXPECT_EQ(p.col(2), fallback.col(2));
}
