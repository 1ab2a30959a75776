// recover_subdivision_hierarchy against the hierarchy loop_subdivide recorded itself
// (an independent construction), and its refusals.
#include <gtest/gtest.h>

#include <algorithm>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"

using namespace deformable_gf;

namespace {

std::vector<std::array<int, 3>> face_set(const Eigen::Matrix3Xi& f) {
  std::vector<std::array<int, 3>> s;
  for (int i = 0; i < f.cols(); ++i) {
    std::array<int, 3> t{f(0, i), f(1, i), f(2, i)};
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());  // keeps orientation
    s.push_back(t);
  }
  std::sort(s.begin(), s.end());
  return s;
}

void expect_same_hierarchy(const SubdivisionHierarchy& want, const SubdivisionHierarchy& got) {
  ASSERT_EQ(got.levels(), want.levels());
  EXPECT_EQ(got.level_vertex_count, want.level_vertex_count);
  EXPECT_EQ(got.vertex_level, want.vertex_level);
  for (int l = 0; l <= want.levels(); ++l)
    EXPECT_EQ(face_set(got.level_faces[l]), face_set(want.level_faces[l])) << "level " << l;
  ASSERT_EQ(got.parent_edge.size(), want.parent_edge.size());
  for (size_t v = 0; v < want.parent_edge.size(); ++v) {
    auto a = want.parent_edge[v];
    std::sort(a.begin(), a.end());
    EXPECT_EQ(got.parent_edge[v], a) << "vertex " << v;
  }
}

}  // namespace

TEST(SubdivisionConnectivity, RecoversTheNoduleHierarchy) {
  const SubdivisionHierarchy h = nodule(4);
  expect_same_hierarchy(h, recover_subdivision_hierarchy(h.mesh, 4));
}

TEST(SubdivisionConnectivity, RecoversASubdividedIcosahedronAndIgnoresPositions) {
  SubdivisionHierarchy h = loop_subdivide(icosahedron(), 3);
  TriangleMesh moved = h.mesh;
  moved.vertices += 0.1 * Eigen::Matrix3Xd::Random(3, moved.num_vertices());  // displaced subdivision
  expect_same_hierarchy(h, recover_subdivision_hierarchy(moved));
}

TEST(SubdivisionConnectivity, AMeshWithoutSplitsHasLevelZeroAndIsRefusedWhenLevelsAreNeeded) {
  const TriangleMesh ico = icosahedron();
  EXPECT_EQ(recover_subdivision_hierarchy(ico).levels(), 0);
  try {
    recover_subdivision_hierarchy(ico, 1);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("run gf_remesh first"), std::string::npos) << e.what();
  }
}

TEST(SubdivisionConnectivity, AFlippedEdgeOrShuffledIdsStopTheRecovery) {
  SubdivisionHierarchy h = nodule(3);
  // Shuffle two vertex ids across levels: the nesting is gone at the finest level.
  TriangleMesh shuffled = h.mesh;
  const int a = 1, b = h.mesh.num_vertices() - 1;
  for (int f = 0; f < shuffled.faces.cols(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& v = shuffled.faces(k, f);
      v = v == a ? b : v == b ? a : v;
    }
  EXPECT_EQ(recover_subdivision_hierarchy(shuffled).levels(), 0);
  // Flip the edge shared by two fine faces: that level is no longer a 1-to-4 split.
  TriangleMesh flipped = h.mesh;
  const int f0 = 0;
  const int p = flipped.faces(0, f0), q = flipped.faces(1, f0), r = flipped.faces(2, f0);
  int f1 = -1, s = -1;
  for (int f = 1; f < flipped.faces.cols() && f1 < 0; ++f)
    for (int k = 0; k < 3; ++k)
      if (flipped.faces(k, f) == q && flipped.faces((k + 1) % 3, f) == p) f1 = f, s = flipped.faces((k + 2) % 3, f);
  ASSERT_GE(f1, 0);
  flipped.faces.col(f0) << r, s, q;
  flipped.faces.col(f1) << s, r, p;
  try {
    recover_subdivision_hierarchy(flipped, 3);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0 level(s)"), std::string::npos) << e.what();
  }
}

TEST(SubdivisionConnectivity, DroppingCoarseLevelsEqualsSubdividingTheFinerBase) {
  const SubdivisionHierarchy h = loop_subdivide(icosahedron(), 3);
  TriangleMesh base1;  // level 1 as a control mesh (connectivity is all that matters here)
  base1.vertices = h.mesh.vertices.leftCols(h.level_vertex_count[1]);
  base1.faces = h.level_faces[1];
  SubdivisionHierarchy got = drop_coarse_levels(h, 1);
  for (auto& e : got.parent_edge) std::sort(e.begin(), e.end());
  expect_same_hierarchy(loop_subdivide(base1, 2), got);
  EXPECT_EQ(drop_coarse_levels(h, 3).levels(), 0);
  EXPECT_EQ(drop_coarse_levels(h, 0).vertex_level, h.vertex_level);
  EXPECT_THROW(drop_coarse_levels(h, 4), std::invalid_argument);
  EXPECT_THROW(drop_coarse_levels(h, -1), std::invalid_argument);
}
