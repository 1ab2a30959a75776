#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <cstdio>
#include <fstream>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"

using namespace deformable_gf;

TEST(LoopSubdivision, VertexAndFaceCountsFollowEulerForASphere) {
  const SubdivisionHierarchy h = nodule(3);
  ASSERT_EQ(h.levels(), 3);
  const std::vector<int> expected = {6, 18, 66, 258};  // V_{l+1} = V_l + E_l, E_l = 3 F_l / 2
  EXPECT_EQ(h.level_vertex_count, expected);
  EXPECT_EQ(h.mesh.num_faces(), 8 * 64);
  EXPECT_EQ(check_closed_manifold(h.mesh), "");
  EXPECT_GT(enclosed_volume(h.mesh), 0);
}

TEST(LoopSubdivision, HierarchyRecordsLevelsAndParentEdges) {
  const SubdivisionHierarchy h = nodule(3);
  for (int v = 0; v < h.mesh.num_vertices(); ++v) {
    const int l = h.vertex_level[v];
    const int lo = l == 0 ? 0 : h.level_vertex_count[l - 1];
    EXPECT_GE(v, lo);
    EXPECT_LT(v, h.level_vertex_count[l]);
    if (l == 0) {
      EXPECT_EQ(h.parent_edge[v][0], -1);
    } else {
      // parents are vertices of the previous level joined by one of its edges
      const int a = h.parent_edge[v][0], b = h.parent_edge[v][1];
      EXPECT_LT(a, lo);
      EXPECT_LT(b, lo);
      bool is_edge = false;
      const Eigen::Matrix3Xi& F = h.level_faces[l - 1];
      for (int f = 0; f < F.cols() && !is_edge; ++f)
        for (int k = 0; k < 3; ++k)
          is_edge |= (F(k, f) == a && F((k + 1) % 3, f) == b) || (F(k, f) == b && F((k + 1) % 3, f) == a);
      EXPECT_TRUE(is_edge) << "vertex " << v;
    }
  }
}

TEST(LoopSubdivision, OneStepMatchesLoopMasksOnTheOctahedron) {
  const TriangleMesh oct = octahedron();
  const SubdivisionHierarchy h = loop_subdivide(oct, 1);
  // Even vertex of valence 4: beta = (5/8 - (3/8 + cos(pi/2)/4)^2) / 4 = (5/8 - 9/64) / 4.
  const double beta = (5.0 / 8.0 - 9.0 / 64.0) / 4.0;
  // +z vertex (id 4): neighbours +-x, +-y sum to zero.
  EXPECT_NEAR((h.mesh.vertices.col(4) - (1 - 4 * beta) * oct.vertices.col(4)).norm(), 0, 1e-14);
  for (int v = 6; v < h.mesh.num_vertices(); ++v) {
    const int a = h.parent_edge[v][0], b = h.parent_edge[v][1];
    // The two vertices opposite edge (a,b) on the octahedron are the two that are
    // neither a, b, nor antipodal to either.
    Eigen::Vector3d opp = Eigen::Vector3d::Zero();
    for (int c = 0; c < 6; ++c)
      if (c != a && c != b && oct.vertices.col(c).dot(oct.vertices.col(a)) > -0.5 &&
          oct.vertices.col(c).dot(oct.vertices.col(b)) > -0.5)
        opp += oct.vertices.col(c);
    const Eigen::Vector3d expect = 0.375 * (oct.vertices.col(a) + oct.vertices.col(b)) + 0.125 * opp;
    EXPECT_NEAR((h.mesh.vertices.col(v) - expect).norm(), 0, 1e-14) << "odd vertex " << v;
  }
}

TEST(TriangleMesh, VertexAreasSumToSurfaceArea) {
  const TriangleMesh m = nodule(3).mesh;
  double area = 0;
  for (int f = 0; f < m.num_faces(); ++f)
    area += 0.5 * (m.vertices.col(m.faces(1, f)) - m.vertices.col(m.faces(0, f)))
                      .cross(m.vertices.col(m.faces(2, f)) - m.vertices.col(m.faces(0, f)))
                      .norm();
  EXPECT_NEAR(vertex_areas(m).sum(), area, 1e-12 * area);
  // A unit cube of 12 triangles: corner areas total 6.
  TriangleMesh icos = icosahedron();
  EXPECT_EQ(check_closed_manifold(icos), "");
}

TEST(TriangleMesh, NormalsPointOutwardOnAConvexSurface) {
  const TriangleMesh m = nodule(2).mesh;
  const Eigen::Matrix3Xd n = vertex_normals(m);
  for (int v = 0; v < m.num_vertices(); ++v) EXPECT_GT(n.col(v).dot(m.vertices.col(v)), 0);
}

TEST(TriangleMesh, OpenAndNonManifoldMeshesAreNamed) {
  TriangleMesh m = octahedron();
  TriangleMesh open = m;
  open.faces.conservativeResize(3, 7);
  EXPECT_NE(check_closed_manifold(open).find("open mesh"), std::string::npos);
  TriangleMesh dup = m;
  dup.faces.conservativeResize(3, 9);
  dup.faces.col(8) = dup.faces.col(0);
  EXPECT_NE(check_closed_manifold(dup).find("non-manifold"), std::string::npos);
  TriangleMesh flipped = m;
  flipped.faces.row(0).swap(flipped.faces.row(1));
  EXPECT_NE(check_closed_manifold(flipped).find("inward"), std::string::npos);
  EXPECT_THROW(loop_subdivide(open, 1), std::invalid_argument);
}

TEST(MeshIO, ReadsTheShippedBunny) {
  const TriangleMesh b = read_mesh(std::string(DGF_TEST_DATA) + "/bunny.obj");
  EXPECT_EQ(b.num_vertices(), 1839);
  EXPECT_EQ(b.num_faces(), 3674);
  EXPECT_EQ(check_closed_manifold(b), "");
}

TEST(MeshIO, RoundTripsObjPlyStlAndReadsOff) {
  const TriangleMesh m = nodule(2).mesh;
  const double vol = enclosed_volume(m);
  for (const char* ext : {"obj", "ply", "stl"}) {
    const std::string path = std::string("/tmp/dgf_mesh_io_test.") + ext;
    write_mesh(path, m);
    const TriangleMesh r = read_mesh(path);
    EXPECT_EQ(r.num_vertices(), m.num_vertices()) << ext;
    EXPECT_EQ(r.num_faces(), m.num_faces()) << ext;
    EXPECT_EQ(check_closed_manifold(r), "") << ext;
    EXPECT_NEAR(enclosed_volume(r), vol, 1e-5 * vol) << ext;  // assimp stores float32
    std::remove(path.c_str());
  }
  // OFF: written here as text (assimp has no OFF exporter), read through assimp.
  const std::string off = "/tmp/dgf_mesh_io_test.off";
  {
    std::ofstream o(off);
    o << "OFF\n" << m.num_vertices() << " " << m.num_faces() << " 0\n";
    for (int v = 0; v < m.num_vertices(); ++v) o << m.vertices.col(v).transpose() << "\n";
    for (int f = 0; f < m.num_faces(); ++f) o << "3 " << m.faces.col(f).transpose() << "\n";
  }
  const TriangleMesh r = read_mesh(off, 2.0);
  EXPECT_EQ(r.num_vertices(), m.num_vertices());
  EXPECT_NEAR(enclosed_volume(r), 8 * vol, 1e-5 * vol);
  std::remove(off.c_str());
  EXPECT_THROW(write_mesh("/tmp/x.off", m), std::runtime_error);
  EXPECT_THROW(read_mesh("/nonexistent/file.obj"), std::runtime_error);
}

TEST(VertexSelection, PlaneBoxAndList) {
  const TriangleMesh m = nodule(2).mesh;
  const auto below = select_below_plane(m, Eigen::Vector3d(0, 0, 1), 0.0);
  for (int v = 0; v < m.num_vertices(); ++v)
    EXPECT_EQ(std::count(below.begin(), below.end(), v) == 1, m.vertices(2, v) <= 0.0);
  const auto box = select_in_box(m, Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(1, 1, 0.0));
  EXPECT_EQ(box, below);
  const std::string path = "/tmp/dgf_vertex_list.txt";
  { std::ofstream(path) << "# ids\n3, 1 2\n1\n"; }
  EXPECT_EQ(read_vertex_list(path, 10), (std::vector<int>{1, 2, 3}));
  { std::ofstream(path) << "3 x\n"; }
  EXPECT_THROW(read_vertex_list(path, 10), std::runtime_error);
  { std::ofstream(path) << "10\n"; }
  EXPECT_THROW(read_vertex_list(path, 10), std::runtime_error);
}
