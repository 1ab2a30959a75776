// The graded interior: a volume mesh fine at the contactable vertices and coarser away
// from them (TetGen's sizing function) must keep the contactable compliance of the
// uniform mesh while using far fewer nodes; the sizes themselves follow their rule.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/tet_mesh.h"

using namespace deformable_gf;

namespace {

// The vertices in the top `fraction` of the height (a contact patch on the crown).
std::vector<int> crown(const TriangleMesh& s, double fraction) {
  const double zmax = s.vertices.row(2).maxCoeff(), zmin = s.vertices.row(2).minCoeff();
  return select_below_plane(s, Eigen::Vector3d(0, 0, -1), -(zmax - fraction * (zmax - zmin)));
}

// The own 3x3 compliance blocks (Xi_jj / a_j) of the contactable vertices, stacked.
Eigen::VectorXd own_compliance(const GFModel& m, const std::vector<int>& vertices) {
  const Eigen::MatrixXd M = compliance_block(m, vertices);
  Eigen::VectorXd out(9 * vertices.size());
  for (size_t c = 0; c < vertices.size(); ++c)
    out.segment<9>(9 * c) = Eigen::Map<const Eigen::VectorXd>(M.block<3, 3>(3 * c, 3 * c).eval().data(), 9);
  return out;
}

}  // namespace

TEST(GradedInterior, SizesGrowWithDistanceFromTheRegionUpToTheCap) {
  const TriangleMesh s = nodule(3).mesh;
  const std::vector<int> top = crown(s, 0.2);
  ASSERT_FALSE(top.empty());
  const std::vector<double> h = graded_interior_sizes(s, top, 0.5);
  ASSERT_EQ(h.size(), static_cast<size_t>(s.num_vertices()));
  const double h0 = h[top[0]];
  const double extent = (s.vertices.rowwise().maxCoeff() - s.vertices.rowwise().minCoeff()).maxCoeff();
  for (int v : top) EXPECT_DOUBLE_EQ(h[v], h0);
  // h0: 0.6 of the mean length of the edges that touch the region
  std::vector<char> in(s.num_vertices(), 0);
  for (int v : top) in[v] = 1;
  double sum = 0;
  int count = 0;
  for (int f = 0; f < s.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.faces(k, f), b = s.faces((k + 1) % 3, f);
      if (in[a] || in[b]) sum += (s.vertices.col(a) - s.vertices.col(b)).norm(), ++count;
    }
  EXPECT_NEAR(h0, 0.6 * sum / count, 1e-15);
  for (int i = 0; i < s.num_vertices(); ++i) {
    double d = INFINITY;
    for (int v : top) d = std::min(d, (s.vertices.col(i) - s.vertices.col(v)).norm());
    EXPECT_NEAR(h[i], std::min(h0 + 0.5 * d, 0.25 * extent), 1e-15) << i;
  }
  EXPECT_THROW(graded_interior_sizes(s, {}), std::invalid_argument);
  EXPECT_THROW(graded_interior_sizes(s, {s.num_vertices()}), std::invalid_argument);
  EXPECT_THROW(graded_interior_sizes(s, top, 0), std::invalid_argument);
}

TEST(GradedInterior, KeepsTheContactableComplianceWithFewerNodes) {
  const TriangleMesh s = nodule(4).mesh;  // 1,026 vertices
  const std::vector<int> fixed = select_bottom_fraction(s, 2, 0.15);
  const std::vector<int> top = crown(s, 0.06);
  ASSERT_GE(top.size(), 5u);
  auto run = [&](InteriorSizing sizing, double max_volume, FemReport& rep) {
    FemOptions o;
    o.element = ElementOrder::Linear;  // the sizing under test; linear keeps the fine reference affordable
    o.columns.vertices = top;
    o.interior = sizing;
    o.tet.max_volume = max_volume;
    return precompute_fem(s, fixed, 0.4, o, &rep);
  };
  FemReport uniform_rep, graded_rep, default_rep, fine_rep;
  const GFModel uniform = run(InteriorSizing::Uniform, 0, uniform_rep);
  const GFModel graded = run(InteriorSizing::Graded, 0, graded_rep);
  const GFModel by_default = run(InteriorSizing::Default, 0, default_rep);  // uniform: a small surface
  // the reference: a uniform mesh of 0.6 of the default spacing (0.22 of its volume bound)
  double edge = 0;
  for (int f = 0; f < s.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) edge += (s.vertices.col(s.faces(k, f)) - s.vertices.col(s.faces((k + 1) % 3, f))).norm();
  edge /= 3.0 * s.num_faces();
  const GFModel fine = run(InteriorSizing::Uniform, std::pow(0.6 * edge, 3) / (6 * std::sqrt(2.0)), fine_rep);
  EXPECT_EQ(default_rep.tet_nodes, uniform_rep.tet_nodes);
  EXPECT_NE(graded.provenance.details.find("graded from the contactable vertices"), std::string::npos)
      << graded.provenance.details;
  EXPECT_LT(graded_rep.tet_nodes, 0.7 * uniform_rep.tet_nodes)
      << graded_rep.tet_nodes << " graded vs " << uniform_rep.tet_nodes << " uniform nodes";
  const Eigen::VectorXd cu = own_compliance(uniform, top), cg = own_compliance(graded, top),
                        cf = own_compliance(fine, top);
  const double diff = (cg - cu).norm() / cu.norm();
  const double err_uniform = (cu - cf).norm() / cf.norm(), err_graded = (cg - cf).norm() / cf.norm();
  // against the finer mesh, the graded interior loses little of the uniform one's accuracy
  EXPECT_LT(err_graded, err_uniform + 0.02) << "graded " << err_graded << ", uniform " << err_uniform
                                            << " relative to the finer uniform mesh (" << fine_rep.tet_nodes << " nodes)";
  RecordProperty("graded_vs_uniform", std::to_string(diff));
  RecordProperty("graded_vs_fine", std::to_string(err_graded));
  RecordProperty("uniform_vs_fine", std::to_string(err_uniform));
  // both are FEM: reciprocal, so the graded model still takes the Cholesky path
  EXPECT_TRUE(graded.reciprocal());
  // a graded interior needs the region it grades from
  FemOptions all;
  all.interior = InteriorSizing::Graded;
  EXPECT_THROW(precompute_fem(s, fixed, 0.4, all), std::invalid_argument);
  EXPECT_THROW(parse_interior_sizing("coarse"), std::invalid_argument);
}

// The default grades only where it pays (bench_interior_sizing): a large surface with a
// contactable subset of at most a quarter of its free vertices; an explicit choice or a
// volume bound is kept.
TEST(GradedInterior, TheDefaultGradesLargeSurfacesWithFewContactableVertices) {
  const int big = kGradedDefaultVertices;
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Default, big, 4000, 1000), InteriorSizing::Graded);
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Default, big, 4000, 1001), InteriorSizing::Uniform);
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Default, big - 1, 3000, 10), InteriorSizing::Uniform);
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Default, big, 4000, 0), InteriorSizing::Uniform);  // all columns
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Uniform, big, 4000, 10), InteriorSizing::Uniform);
  EXPECT_EQ(resolve_interior_sizing(InteriorSizing::Graded, 100, 90, 80), InteriorSizing::Graded);

  // The 4,098-vertex nodule with a crown patch: graded by default (the report says so),
  // uniform with an explicit volume bound (the same one the default spacing would pick).
  const TriangleMesh s = nodule(5).mesh;
  ASSERT_GE(s.num_vertices(), big);
  const std::vector<int> fixed = select_bottom_fraction(s, 2, 0.15);
  FemOptions o;
  o.element = ElementOrder::Linear;  // the choice of sizing does not depend on it; linear is faster
  o.columns.vertices = crown(s, 0.03);
  ASSERT_GE(o.columns.vertices.size(), 5u);
  FemReport rep;
  const GFModel graded = precompute_fem(s, fixed, 0.4, o, &rep);
  EXPECT_NE(graded.provenance.details.find("graded from the contactable vertices"), std::string::npos)
      << graded.provenance.details;
  EXPECT_NE(rep.interior_note.find("interior graded"), std::string::npos) << rep.interior_note;
  o.tet.max_volume = 1e-6;  // coarse: the surface's own spacing decides near it
  FemReport bounded_rep;
  const GFModel bounded = precompute_fem(s, fixed, 0.4, o, &bounded_rep);
  EXPECT_EQ(bounded.provenance.details.find("graded"), std::string::npos) << bounded.provenance.details;
  EXPECT_TRUE(bounded_rep.interior_note.empty()) << bounded_rep.interior_note;
}
