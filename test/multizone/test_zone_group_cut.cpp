// Zones cut along vertex-group boundaries (cut_zones, gf_zones --group): a flat boundary
// gives the plane cut's zones, a curved one closed zones whose lifted cap is shared
// vertex for vertex, and the bonded zones equal the FEM of their own tetrahedra merged.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <unistd.h>

#include "../core/tool_run.h"
#include "cut_bar.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/multizone/zone_file.h"
#include "expect_refusal.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

namespace fs = std::filesystem;

std::vector<int> vertices_where(const TriangleMesh& m, const std::function<bool(const Eigen::Vector3d&)>& in) {
  std::vector<int> out;
  for (int v = 0; v < m.num_vertices(); ++v)
    if (in(m.vertices.col(v))) out.push_back(v);
  return out;
}

// The bar's far part beyond a boundary curved across y and tilted along z: between the
// grid lines x = 0.75 s and 1.25 s, so that its ring steps between them.
bool beyond_curve(const Eigen::Vector3d& p) {
  const double y = p.y() / kSide, z = p.z() / kSide;
  return p.x() > kSide * (0.85 + 0.3 * y * (1 - y) + 0.15 * z);
}

// The zone farther along x (its centroid's).
int far_zone(const ZoneCut& cut) {
  return cut.zones[0].vertices.row(0).mean() > cut.zones[1].vertices.row(0).mean() ? 0 : 1;
}

void expect_conforming(const ZoneCut& cut, const TriangleMesh& input) {
  ASSERT_EQ(cut.zones.size(), 2u);
  ASSERT_EQ(cut.seams.size(), 1u);
  EXPECT_EQ(cut.surface.vertices.leftCols(input.num_vertices()), input.vertices);
  EXPECT_TRUE(check_closed_manifold(cut.surface).empty());
  for (int z = 0; z < 2; ++z) EXPECT_TRUE(check_closed_manifold(cut.zones[z]).empty()) << "zone " << z;
  // The zones fill the input: the cap closes each, with opposite orientations.
  const double whole = enclosed_volume(input);
  EXPECT_NEAR(enclosed_volume(cut.zones[0]) + enclosed_volume(cut.zones[1]), whole, 1e-12 * whole);
  const Seam& s = cut.seams[0];
  for (size_t j = 0; j < s.vertices_a.size(); ++j)
    EXPECT_EQ(cut.zones[0].vertices.col(s.vertices_a[j]), cut.zones[1].vertices.col(s.vertices_b[j])) << "pair " << j;
  // The seam matcher (which refuses T-junctions and unmatched vertices) finds the same pairs.
  const VertexMatch m = match_coincident_vertices(cut.zones[0], cut.zones[1], 1e-9 * kSide);
  EXPECT_EQ(m.vertices_a, s.vertices_a);
  EXPECT_EQ(m.vertices_b, s.vertices_b);
}

// On the 4-cell bar every edge that crosses x = 0.9 s runs from x = 0.75 s to 1 s, so
// the group's ring is the plane x = 0.875 s: the zones are the plane cut's.
TEST(ZoneGroupCut, AFlatBoundaryCutsAsItsPlane) {
  const TriangleMesh bar = bar_surface(4);
  const ZoneCut cut = cut_zones(bar, {}, {vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() > kCutX; })});
  expect_conforming(cut, bar);
  const double x0 = 0.875 * kSide, area = kSide * kSide;
  const int far = far_zone(cut);
  EXPECT_NEAR(enclosed_volume(cut.zones[1 - far]), x0 * area, 1e-12 * x0 * area);
  for (int v : cut.seams[0].vertices_a) EXPECT_NEAR(cut.zones[0].vertices(0, v), x0, 1e-12 * kSide);
  const ZoneCut plane = cut_by_planes(bar, {cut_plane_at(x0)});
  EXPECT_EQ(cut.surface.num_vertices(), plane.surface.num_vertices());
  EXPECT_NEAR(enclosed_volume(cut.zones[far]), enclosed_volume(plane.zones[far_zone(plane)]), 1e-12 * x0 * area);
}

// A curved boundary: the cap is lifted off its fitted plane, its interior between the
// ring's lowest and highest points (harmonic heights), and shared by both zones.
TEST(ZoneGroupCut, ACurvedBoundaryGivesClosedZonesSharingTheLiftedCap) {
  const TriangleMesh bar = bar_surface(4);
  const ZoneCut cut = cut_zones(bar, {}, {vertices_where(bar, beyond_curve)});
  expect_conforming(cut, bar);
  const Seam& s = cut.seams[0];
  double ring_lo = 1e9, ring_hi = -1e9, cap_lo = 1e9, cap_hi = -1e9;
  int interior = 0;
  for (int v : s.vertices_a) {
    const double x = cut.zones[0].vertices(0, v);
    if (cut.surface_vertex[0][v] >= 0) ring_lo = std::min(ring_lo, x), ring_hi = std::max(ring_hi, x);
    else cap_lo = std::min(cap_lo, x), cap_hi = std::max(cap_hi, x), ++interior;
  }
  EXPECT_NEAR(ring_lo, 0.875 * kSide, 1e-12);
  EXPECT_NEAR(ring_hi, 1.125 * kSide, 1e-12);
  ASSERT_GE(interior, 4);
  EXPECT_GT(cap_hi - cap_lo, 0.05 * kSide);  // lifted, not flat
  EXPECT_GE(cap_lo, ring_lo);
  EXPECT_LE(cap_hi, ring_hi);
}

// Traction seam, the bar held on its bottom: the multizone solve of the curved cut's
// zones against a direct solve of their tetrahedra merged at every coincident vertex
// (exact), and against one FEM precompute of the uncut surface (discretisation: the same
// 8 % bound as the plane cut's zones, ZoneCut.BondedZonesMatchTheUncutPrecompute).
TEST(ZoneGroupCut, BondedCurvedCutZonesEqualTheUnionOfTheirTetrahedra) {
  CubeRow t;
  const TriangleMesh bar = bar_surface(3);
  const ZoneCut cut = cut_zones(bar, {}, {vertices_where(bar, beyond_curve)});
  const std::vector<int> support = bottom_vertices(cut.surface);
  const ZoneProblems problems = zone_problems(cut, support, SeamKind::Traction);
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the union reference assembles the zones' linear tets
  opt.precision = GFPrecision::Float64;
  t.zones = precompute_zones(cut, problems, SeamKind::Traction, kNu, opt, {}, &t.setup);
  for (Zone& z : t.zones) z.shear_modulus_pa = kG;
  t.seams = problems.seams;
  merge_union(t);

  const int far = far_zone(cut);
  std::vector<int> end;
  for (int v : vertices_at_x(cut.zones[far], 2 * kSide))
    if (cut.zones[far].vertices(2, v) > 1e-12) end.push_back(v);
  std::vector<ZoneLoad> loads(2);
  loads[far] = uniform_traction(end, {300, 200, -1000});
  const MultizoneSolution sol = MultizoneSolver(t.zones, t.seams).solve(loads);
  EXPECT_LT(union_error(t, sol, union_solve(t, loads, {{}, {}})), 1e-9);

  const auto whole = std::make_shared<GFModel>(precompute_fem(cut.surface, support, kNu, opt));
  std::vector<int> end_whole;
  for (int v : end) end_whole.push_back(cut.surface_vertex[far][v]);
  CapacitanceSolver cma(whole, kG);
  const Eigen::Matrix3Xd u = cma.displacements(cma.solve(Eigen::Matrix3Xd(3, 0), end_whole, loads[far].tractions));
  double err = 0;
  for (int k = 0; k < 2; ++k)
    for (size_t v = 0; v < cut.surface_vertex[k].size(); ++v)
      if (cut.surface_vertex[k][v] >= 0)
        err = std::max(err, (sol.zones[k].displacements.col(v) - u.col(cut.surface_vertex[k][v])).norm());
  err /= max_norm(u);
  std::printf("curved group cut, traction seam: zones vs uncut precompute: displacement %.3g (relative)\n", err);
  EXPECT_LT(err, 0.08);
}

TEST(ZoneGroupCut, Refusals) {
  const TriangleMesh bar = bar_surface(4);
  const auto far = vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() > kCutX; });
  expect_msg([&] { cut_zones(bar, {}, {far, {far[0]}}); }, "is in group 0 and in group 1: groups must not overlap");
  expect_msg([&] { cut_zones(bar, {}, {{bar.num_vertices()}}); }, "group 0: vertex");
  expect_msg([&] { cut_zones(bar, {}, {far, {}}); }, "group 1 is empty");
  std::vector<int> all(bar.num_vertices());
  std::iota(all.begin(), all.end(), 0);
  expect_msg([&] { cut_zones(bar, {}, {all}); }, "group 0 holds every vertex");
  expect_msg([&] { cut_zones(bar, {}, {}); }, "no cutting plane and no vertex group");
  // Two groups side by side beyond the cut: three labels meet where their boundaries do.
  const auto low = vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() > kCutX && p.y() < 0.4 * kSide; });
  const auto high = vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() > kCutX && p.y() >= 0.4 * kSide; });
  expect_msg([&] { cut_zones(bar, {}, {low, high}); }, "meet at face");
  // A group's boundary and a plane's cut that cross.
  expect_msg([&] { cut_zones(bar, {CutPlane{Eigen::Vector3d(0, 0.45 * kSide, 0), Eigen::Vector3d::UnitY()}}, {far}); },
             "cross-sections that meet inside the solid are not supported");
  // One vertex in the middle of a flat face: a patch of the surface, its ring in the face.
  const auto one = vertices_where(bar, [](const Eigen::Vector3d& p) {
    return std::abs(p.z() - kSide) < 1e-12 && std::abs(p.x() - kSide) < 1e-12 && std::abs(p.y() - 0.5 * kSide) < 1e-12;
  });
  ASSERT_EQ(one.size(), 1u);
  expect_msg([&] { cut_zones(bar, {}, {one}); }, "does not cut through the solid");
  // One group in two parts, at both ends: no one cap spans both rings.
  const auto ends = vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() > kCutX || p.x() < 0.3 * kSide; });
  expect_msg([&] { cut_zones(bar, {}, {ends}); }, "a group in separate parts: give each part its own group");
  // Each its own group: two cuts, three zones.
  const auto near_end = vertices_where(bar, [](const Eigen::Vector3d& p) { return p.x() < 0.3 * kSide; });
  EXPECT_EQ(cut_zones(bar, {}, {far, near_end}).zones.size(), 3u);
  // A boundary that is no graph over its fitted plane: the ring of the far part and of a
  // strip down one side reaching back seen along the mean normal crosses itself, or its
  // lifted cap passes through the surface.
  const auto zigzag = vertices_where(bar, [](const Eigen::Vector3d& p) {
    return p.x() > kCutX || (p.x() > 0.2 * kSide && p.y() < 1e-12) || (p.x() > 0.2 * kSide && p.y() > kSide - 1e-12);
  });
  expect_msg([&] { cut_zones(bar, {}, {zigzag}); }, "too far from flat for one cap");
}

// The far part and the layer under the top face reaching back from it: the ring runs up
// the sides, back along them and across the top, and its cap bends through a right angle
// (a graph over the fitted plane, which lies across the bend).
TEST(ZoneGroupCut, ABentBoundaryGivesClosedZones) {
  const TriangleMesh bar = bar_surface(4);
  const auto hook = vertices_where(bar, [](const Eigen::Vector3d& p) {
    return p.x() > kCutX || (p.x() > 0.4 * kSide && p.z() > kSide - 1e-12);
  });
  const ZoneCut cut = cut_zones(bar, {}, {hook});
  expect_conforming(cut, bar);
}

// gf_zones --group end to end: the written zones are the library's cut, and a group file
// that names a vertex the mesh does not have is refused naming the file.
TEST(ZoneGroupCut, ToolCutsAlongAGroupFile) {
  const fs::path dir = fs::temp_directory_path() / ("dgf_gf_zones_group_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const TriangleMesh bar = bar_surface(3);
  const std::string off = (dir / "bar.off").string(), group = (dir / "tip.txt").string(), bad = (dir / "bad.txt").string();
  write_off(off, bar);
  {
    std::ofstream g(group);
    g << "# the bar beyond the curved boundary\n";
    for (int v : vertices_where(bar, beyond_curve)) g << v << "\n";
    std::ofstream(bad) << bar.num_vertices() + 5 << "\n";
  }
  const std::string common = std::string(DGF_GF_ZONES) + " --mesh " + off + " --quiet --poisson 0.3 --precision float64 "
                             "--fix-below 0,0,1,1e-9 ";
  const ToolRun r = run(common + "--group " + group + " --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const ZoneFile f = read_zone_file((dir / "out" / "zones.yaml").string(), {kG});
  const ZoneCut cut = cut_zones(bar, {}, {vertices_where(bar, beyond_curve)});
  ASSERT_EQ(f.zones.size(), 2u);
  ASSERT_EQ(f.seams.size(), 1u);
  // The seam without its pairs on the support (the support's in both zones).
  const ZoneProblems problems = zone_problems(cut, bottom_vertices(cut.surface), SeamKind::Traction);
  EXPECT_EQ(f.seams[0].vertices_a, problems.seams[0].vertices_a);
  EXPECT_EQ(f.seams[0].vertices_b, problems.seams[0].vertices_b);
  for (int k = 0; k < 2; ++k)
    EXPECT_LT((zone_surface_m(f.zones[k]).vertices - cut.zones[k].vertices).cwiseAbs().maxCoeff(), 1e-12);
  const ToolRun refused = run(common + "--group " + bad + " --out " + (dir / "b").string());
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.output.find("--group " + bad + " (group 0)"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "zones.yaml"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace deformable_gf::test
