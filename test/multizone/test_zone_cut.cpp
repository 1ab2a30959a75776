// Zones cut from one mesh (zonecut/plane_cut.h, zone_precompute.h, gf_zones): closed
// zones whose caps coincide vertex for vertex, the bonded zones against one FEM
// precompute of the uncut surface, and the refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <unistd.h>

#include "../core/tool_run.h"
#include "cut_bar.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/multizone/multizone_solver.h"
#include "deformable_gf/multizone/zone_file.h"
#include "expect_refusal.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

namespace fs = std::filesystem;

TEST(ZoneCut, CapsCoincideAndEverySeamVertexIsPaired) {
  const TriangleMesh bar = bar_surface(4);
  const ZoneCut cut = cut_by_planes(bar, {cut_plane_at(kCutX)});
  ASSERT_EQ(cut.zones.size(), 2u);
  ASSERT_EQ(cut.seams.size(), 1u);
  const Seam& s = cut.seams[0];
  // The input's vertices keep their ids; the ring adds one vertex per crossed edge.
  EXPECT_EQ(cut.surface.vertices.leftCols(bar.num_vertices()), bar.vertices);
  EXPECT_TRUE(check_closed_manifold(cut.surface).empty());
  EXPECT_NEAR(enclosed_volume(cut.surface), enclosed_volume(bar), 1e-12 * enclosed_volume(bar));
  for (int z = 0; z < 2; ++z) EXPECT_TRUE(check_closed_manifold(cut.zones[z]).empty()) << "zone " << z;
  // The zones fill the bar: their volumes are the two parts' (each cap closes its zone).
  const double area = kSide * kSide;
  EXPECT_NEAR(enclosed_volume(cut.zones[0]), kCutX * area, 1e-12 * kCutX * area);
  EXPECT_NEAR(enclosed_volume(cut.zones[1]), (2 * kSide - kCutX) * area, 1e-12 * kCutX * area);

  // Every vertex on the cut plane is a seam vertex, paired with one at exactly the same point.
  for (int z = 0; z < 2; ++z) {
    const std::vector<int> on_plane = vertices_at_x(cut.zones[z], kCutX);
    const std::vector<int>& mine = z == 0 ? s.vertices_a : s.vertices_b;
    EXPECT_EQ(std::set<int>(on_plane.begin(), on_plane.end()), std::set<int>(mine.begin(), mine.end())) << "zone " << z;
  }
  int interior = 0;
  for (size_t j = 0; j < s.vertices_a.size(); ++j) {
    const Eigen::Vector3d a = cut.zones[0].vertices.col(s.vertices_a[j]), b = cut.zones[1].vertices.col(s.vertices_b[j]);
    EXPECT_EQ(a, b) << "pair " << j;
    const bool inside = a.y() > 1e-12 && a.y() < kSide - 1e-12 && a.z() > 1e-12 && a.z() < kSide - 1e-12;
    interior += inside;
    EXPECT_EQ(cut.surface_vertex[0][s.vertices_a[j]] < 0, inside) << "pair " << j;
  }
  // A cap with interior points (about (s / h)^2 of them for edge length h ~ s / 4.6).
  EXPECT_GE(interior, 4);
  // The seam matcher, which refuses T-junctions and unmatched vertices on the other
  // surface, finds exactly these pairs: the interface is conforming.
  const VertexMatch m = match_coincident_vertices(cut.zones[0], cut.zones[1], 1e-9 * kSide);
  EXPECT_EQ(m.vertices_a, s.vertices_a);
  EXPECT_EQ(m.vertices_b, s.vertices_b);
}

// A cut along a grid line of the surface: its ring is input vertices only, none added
// at the default cap spacing.
TEST(ZoneCut, CutAlongExistingVertices) {
  const TriangleMesh bar = bar_surface(4);
  const ZoneCut cut = cut_by_planes(bar, {cut_plane_at(kSide)});
  ASSERT_EQ(cut.zones.size(), 2u);
  EXPECT_EQ(cut.surface.num_vertices(), bar.num_vertices());
  for (int z = 0; z < 2; ++z) EXPECT_TRUE(check_closed_manifold(cut.zones[z]).empty()) << "zone " << z;
  const VertexMatch m = match_coincident_vertices(cut.zones[0], cut.zones[1], 1e-9 * kSide);
  EXPECT_EQ(m.vertices_a, cut.seams[0].vertices_a);
  EXPECT_EQ(vertices_at_x(cut.zones[0], kSide).size(), cut.seams[0].vertices_a.size());

  // A cap finer than the surface: the mesher splits the ring's edges, and the surface
  // faces on them are split at the same points, on both sides.
  PlaneCutOptions fine;
  fine.cap_spacing = 0.25 * kSide / 3;
  const ZoneCut split = cut_by_planes(bar, {cut_plane_at(kSide)}, fine);
  EXPECT_GT(split.surface.num_vertices(), bar.num_vertices());
  EXPECT_TRUE(check_closed_manifold(split.surface).empty());
  EXPECT_NEAR(enclosed_volume(split.surface), enclosed_volume(bar), 1e-12 * enclosed_volume(bar));
  for (int z = 0; z < 2; ++z) EXPECT_TRUE(check_closed_manifold(split.zones[z]).empty()) << "zone " << z;
  const VertexMatch f = match_coincident_vertices(split.zones[0], split.zones[1], 1e-9 * kSide);
  EXPECT_EQ(f.vertices_a, split.seams[0].vertices_a);
  EXPECT_EQ(f.vertices_b, split.seams[0].vertices_b);
  EXPECT_GT(split.seams[0].vertices_a.size(), 2 * cut.seams[0].vertices_a.size());
}

// Two parallel planes: three zones in a row, each cap shared by its two neighbours.
TEST(ZoneCut, TwoPlanesMakeThreeZones) {
  const TriangleMesh u = box_surface(Eigen::Vector3d(3 * kSide, kSide, 2 * kSide), Eigen::Vector3i(6, 2, 4));
  const ZoneCut cut = cut_by_planes(u, {cut_plane_at(1.1 * kSide), cut_plane_at(2.05 * kSide)});
  ASSERT_EQ(cut.zones.size(), 3u);
  ASSERT_EQ(cut.seams.size(), 2u);
  for (const TriangleMesh& z : cut.zones) EXPECT_TRUE(check_closed_manifold(z).empty());
  double volume = 0;
  for (const TriangleMesh& z : cut.zones) volume += enclosed_volume(z);
  EXPECT_NEAR(volume, enclosed_volume(u), 1e-12 * volume);
  for (const Seam& s : cut.seams) {
    const VertexMatch m = match_coincident_vertices(cut.zones[s.zone_a], cut.zones[s.zone_b], 1e-9 * kSide);
    EXPECT_EQ(m.vertices_a, s.vertices_a);
  }
}

// One mesh of the surfaces a and b (their vertices and faces side by side).
TriangleMesh joined(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m = a;
  m.vertices.conservativeResize(3, a.num_vertices() + b.num_vertices());
  m.vertices.rightCols(b.num_vertices()) = b.vertices;
  m.faces.conservativeResize(3, a.num_faces() + b.num_faces());
  m.faces.rightCols(b.num_faces()) = b.faces.array() + a.num_vertices();
  return m;
}

// Two separate bars cut by one plane: its cross-section has two loops, each bonding its
// own pair of zones.
TEST(ZoneCut, OnePlaneThroughTwoBodies) {
  TriangleMesh second = bar_surface(3);
  second.vertices.row(1).array() += 2 * kSide;
  const ZoneCut cut = cut_by_planes(joined(bar_surface(3), second), {cut_plane_at(kCutX)});
  ASSERT_EQ(cut.zones.size(), 4u);
  ASSERT_EQ(cut.seams.size(), 2u);
  for (const Seam& s : cut.seams) {
    EXPECT_TRUE(check_closed_manifold(cut.zones[s.zone_a]).empty());
    const VertexMatch m = match_coincident_vertices(cut.zones[s.zone_a], cut.zones[s.zone_b], 1e-9 * kSide);
    EXPECT_EQ(m.vertices_a, s.vertices_a);
    // Both zones of a seam on one body: their points on the same side of y = 1.5 s.
    EXPECT_EQ(cut.zones[s.zone_a].vertices(1, s.vertices_a[0]) > 1.5 * kSide,
              cut.zones[s.zone_b].vertices(1, s.vertices_b[0]) > 1.5 * kSide);
  }
  EXPECT_NE(cut.seams[0].zone_a, cut.seams[1].zone_a);
}

// A hollow bar (an inward cavity inside it): the cross-section is an annulus, a loop with
// a hole, and each zone is the outer and inner walls of its side joined by that cap.
TEST(ZoneCut, HollowBarCutThroughItsCavity) {
  const TriangleMesh outer = bar_surface(4);
  TriangleMesh inner = box_surface(Eigen::Vector3d(1.2 * kSide, 0.5 * kSide, 0.5 * kSide), Eigen::Vector3i(5, 2, 2));
  inner.vertices.colwise() += Eigen::Vector3d(0.4 * kSide, 0.25 * kSide, 0.25 * kSide);
  inner.faces.row(1).swap(inner.faces.row(2));  // inward: a cavity
  const TriangleMesh hollow = joined(outer, inner);
  const ZoneCut cut = cut_by_planes(hollow, {cut_plane_at(kCutX)});
  ASSERT_EQ(cut.zones.size(), 2u);
  ASSERT_EQ(cut.seams.size(), 1u);
  const double cavity = 0.25 * kSide * kSide;  // the cavity's cross-section
  for (int z = 0; z < 2; ++z) EXPECT_TRUE(check_closed_manifold(cut.zones[z]).empty()) << "zone " << z;
  const double v0 = kCutX * kSide * kSide - (kCutX - 0.4 * kSide) * cavity;
  EXPECT_NEAR(enclosed_volume(cut.zones[0]), v0, 1e-12 * v0);
  EXPECT_NEAR(enclosed_volume(cut.zones[1]), enclosed_volume(hollow) - v0, 1e-12 * v0);
  const VertexMatch m = match_coincident_vertices(cut.zones[0], cut.zones[1], 1e-9 * kSide);
  EXPECT_EQ(m.vertices_a, cut.seams[0].vertices_a);
  EXPECT_EQ(m.vertices_b, cut.seams[0].vertices_b);
  // No cap triangle over the cavity: the cap's points all lie in the annulus.
  for (int v : cut.seams[0].vertices_a) {
    const Eigen::Vector3d x = cut.zones[0].vertices.col(v);
    const bool in_cavity = (x.tail<2>().array() > 0.25 * kSide + 1e-12).all() && (x.tail<2>().array() < 0.75 * kSide - 1e-12).all();
    EXPECT_FALSE(in_cavity) << x.transpose();
  }
}

// A curved surface cut by two oblique planes: the nodule (a subdivided octahedron) in
// three zones, every cap shared whole, the zones' volumes adding up to the nodule's. The
// second plane passes where faces lie almost parallel to it, wholly within the snapping
// distance: they are split, not snapped into the plane (which would refuse them).
TEST(ZoneCut, NoduleCutByObliquePlanes) {
  const TriangleMesh n = nodule(3).mesh;
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 0.4, -0.3).normalized();
  const ZoneCut cut = cut_by_planes(n, {CutPlane{-0.013 * dir, dir}, CutPlane{0.021 * dir, dir}});
  ASSERT_EQ(cut.zones.size(), 3u);
  ASSERT_EQ(cut.seams.size(), 2u);
  double volume = 0;
  for (size_t z = 0; z < 3; ++z) {
    EXPECT_TRUE(check_closed_manifold(cut.zones[z]).empty()) << "zone " << z;
    volume += enclosed_volume(cut.zones[z]);
  }
  EXPECT_NEAR(volume, enclosed_volume(cut.surface), 1e-12 * volume);
  for (const Seam& s : cut.seams) {
    const VertexMatch m = match_coincident_vertices(cut.zones[s.zone_a], cut.zones[s.zone_b], 1e-12);
    EXPECT_EQ(m.vertices_a, s.vertices_a);
    EXPECT_EQ(m.vertices_b, s.vertices_b);
  }
}

TEST(ZoneCut, Refusals) {
  const TriangleMesh bar = bar_surface(3);
  expect_msg([&] { cut_by_planes(bar, {cut_plane_at(3 * kSide)}); }, "plane 0 does not cut the mesh");
  expect_msg([&] { cut_by_planes(bar, {cut_plane_at(kCutX), cut_plane_at(-kSide)}); }, "plane 1 does not cut the mesh");
  expect_msg([&] { cut_by_planes(bar, {CutPlane{Eigen::Vector3d(kCutX, 0, 0), Eigen::Vector3d::Zero()}}); },
             "plane 0: its point and normal must be finite");
  expect_msg([&] { cut_by_planes(bar, {cut_plane_at(0)}); }, "plane 0 contains face");
  expect_msg([&] {
    cut_by_planes(bar, {cut_plane_at(kCutX), CutPlane{Eigen::Vector3d(0, 0.45 * kSide, 0), Eigen::Vector3d::UnitY()}});
  }, "the cuts of plane 0 and plane 1 meet");
  TriangleMesh open = bar;
  open.faces.conservativeResize(3, open.faces.cols() - 1);
  expect_msg([&] { cut_by_planes(open, {cut_plane_at(kCutX)}); }, "not a closed manifold surface");

  // Supports: with traction seams the far zone has none of its own; with held seams it
  // hangs on the seam; with no support at all, nothing holds either zone.
  const ZoneCut cut = cut_by_planes(bar, {cut_plane_at(kCutX)});
  const std::vector<int> end = vertices_at_x(cut.surface, 0);
  expect_msg([&] { zone_problems(cut, end, SeamKind::Traction); }, "zone1 has no support");
  const ZoneProblems held = zone_problems(cut, end, SeamKind::Held);
  EXPECT_EQ(held.fixed[1].size(), held.seams[0].vertices_b.size());
  expect_msg([&] { zone_problems(cut, {}, SeamKind::Held); }, "zone0, zone1 (bonded by held seams) have none of their own");
  expect_msg([&] { zone_problems(cut, {0, 3}, SeamKind::Traction); }, "zone0: its support does not hold it");
  expect_msg([&] { zone_problems(cut, {cut.surface.num_vertices()}, SeamKind::Traction); }, "outside the cut surface");
}

// The bonded zones, held on the bottom, under a uniform traction on the far end against
// one FEM precompute of the uncut surface (the same surface vertices, a tetrahedral mesh
// not split at the cut). Returns the largest displacement difference relative to the
// largest displacement, and the relative difference of the loaded end's mean
// displacement (the bar's compliance under the load).
// With `bem` both the zones (precompute_zones_bem) and the uncut surface are BEM models.
std::pair<double, double> bar_difference(int cells, SeamKind kind, bool bem = false) {
  const CutBar& b = cut_bar(cells, kind);
  std::shared_ptr<GFModel> whole;
  std::vector<Zone> zones = b.zones;
  if (bem) {
    BemOptions opt;
    opt.precision = GFPrecision::Float64;
    whole = std::make_shared<GFModel>(precompute_bem(b.cut.surface, b.support, kNu, opt));
    zones = precompute_zones_bem(b.cut, b.problems, kind, kNu, opt);
    for (Zone& z : zones) z.shear_modulus_pa = kG;
  } else {
    FemOptions opt;
    opt.element = ElementOrder::Linear;  // linear, as the cut zones (cut_bar.h)
    opt.precision = GFPrecision::Float64;
    whole = std::make_shared<GFModel>(precompute_fem(b.cut.surface, b.support, kNu, opt));
  }
  MultizoneSolver solver(zones, b.problems.seams);
  std::vector<int> far;  // the far end off the support
  for (int v : vertices_at_x(b.cut.zones[1], 2 * kSide))
    if (kind == SeamKind::Held || b.cut.zones[1].vertices(2, v) > 1e-12) far.push_back(v);
  std::vector<ZoneLoad> loads(2);
  loads[1] = uniform_traction(far, {300, 200, -1000});
  const MultizoneSolution sol = solver.solve(loads);

  std::vector<int> far_whole;
  for (int v : far) far_whole.push_back(b.cut.surface_vertex[1][v]);
  CapacitanceSolver cma(whole, kG);
  const Eigen::Matrix3Xd u = cma.displacements(cma.solve(Eigen::Matrix3Xd(3, 0), far_whole, loads[1].tractions));
  double err = 0;
  Eigen::Vector3d mean_zone = Eigen::Vector3d::Zero(), mean_whole = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2; ++k)
    for (size_t v = 0; v < b.cut.surface_vertex[k].size(); ++v)
      if (b.cut.surface_vertex[k][v] >= 0)
        err = std::max(err, (sol.zones[k].displacements.col(v) - u.col(b.cut.surface_vertex[k][v])).norm());
  for (size_t i = 0; i < far.size(); ++i) {
    mean_zone += sol.zones[1].displacements.col(far[i]);
    mean_whole += u.col(far_whole[i]);
  }
  err /= max_norm(u);
  const double end_err = (mean_zone - mean_whole).norm() / mean_whole.norm();
  std::printf("%s %s seam, %d cells per bar side: cut zones vs uncut precompute: displacement %.3g, loaded end %.3g "
              "(relative)\n", bem ? "BEM" : "FEM", kind == SeamKind::Held ? "held" : "traction", cells, err, end_err);
  return {err, end_err};
}

// The far end's vertices off the support and a uniform traction on them.
std::vector<ZoneLoad> far_end_load(const CutBar& b) {
  std::vector<int> far;
  for (int v : vertices_at_x(b.cut.zones[1], 2 * kSide))
    if (b.cut.zones[1].vertices(2, v) > 1e-12) far.push_back(v);
  return {ZoneLoad{}, uniform_traction(far, {300, 200, -1000})};
}

// The cut zones bonded by their traction seam are exactly the FEM problem of their own
// tetrahedra merged at every coincident vertex: a seam that paired only the cap's ring,
// or missed any cap vertex, would leave those nodes unbonded.
TEST(ZoneCut, BondedZonesEqualTheUnionOfTheirTetrahedra) {
  const CutBar& b = cut_bar(3, SeamKind::Traction);
  const std::vector<ZoneLoad> loads = far_end_load(b);
  const MultizoneSolution sol = MultizoneSolver(b.zones, b.problems.seams).solve(loads);
  const UnionSolution ref = union_solve(b.as_union, loads, {{}, {}});
  EXPECT_LT(union_error(b.as_union, sol, ref), 1e-9);

  // The control: bonding the ring alone (the cap's interior vertices unpaired) is far off.
  Seam ring;
  ring.zone_a = 0;
  ring.zone_b = 1;
  const Seam& s = b.problems.seams[0];
  for (size_t j = 0; j < s.vertices_a.size(); ++j)
    if (b.cut.surface_vertex[0][s.vertices_a[j]] >= 0) {
      ring.vertices_a.push_back(s.vertices_a[j]);
      ring.vertices_b.push_back(s.vertices_b[j]);
    }
  ASSERT_LT(ring.vertices_a.size(), s.vertices_a.size());
  const MultizoneSolution loose = MultizoneSolver(b.zones, {ring}).solve(loads);
  const double loose_error = union_error(b.as_union, loose, ref);
  std::printf("ring-only seam against the union: %.3g (relative)\n", loose_error);
  EXPECT_GT(loose_error, 0.05);
}

// Linear tetrahedra on two different meshes of the same bar (the zones' conforming at
// the cap, the uncut one not split there): both converge to the continuum solution, so
// their difference is discretisation error. At 3 and 5 cells per side it is measured at
// 1-4.5 % of the largest displacement (the largest near the support's edges, where the
// stress is singular) and 0.4-2.6 % of the loaded end's mean displacement (largest for
// the bending cantilever of the held seam, where linear tetrahedra lock); at these
// coarse resolutions it need not shrink with the refinement (TetGen's interior changes
// with it), so the bounds are fixed: 8 % and 5 %, about twice the largest measured. A
// seam missing its cap's interior loosens the cut (the control above).
TEST(ZoneCut, BondedZonesMatchTheUncutPrecompute) {
  for (int cells : {3, 5})
    for (SeamKind kind : {SeamKind::Traction, SeamKind::Held}) {
      const auto [disp, end] = bar_difference(cells, kind);
      EXPECT_LT(disp, 0.08) << cells << " cells";
      EXPECT_LT(end, 0.05) << cells << " cells";
    }
}

// BEM zones (precompute_zones_bem) of the same bar against one BEM precompute of the
// uncut surface: the zones' surfaces add the cap, discretised on both sides, so the
// difference is the BEM's own discretisation error at the interface, measured at 0.6 and
// 1.2 % of the largest displacement (traction, held) and 0.2 and 1.1 % at the loaded end
// on 3 cells per side; the bound is 3 %, about 2.5 times the largest.
TEST(ZoneCut, BemZonesMatchTheUncutBemPrecompute) {
  for (SeamKind kind : {SeamKind::Traction, SeamKind::Held}) {
    const auto [disp, end] = bar_difference(3, kind, true);
    EXPECT_LT(disp, 0.03);
    EXPECT_LT(end, 0.03);
  }
}

// gf_zones end to end: its zone file reads back to the library's zones and seams.
TEST(ZoneCut, ToolWritesZonesThatReadBack) {
  const fs::path dir = fs::temp_directory_path() / ("dgf_gf_zones_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string off = (dir / "bar.off").string();
  write_off(off, bar_surface(3));
  const std::string tool = DGF_GF_ZONES;
  const std::string common = tool + " --mesh " + off + " --quiet --poisson 0.3 --precision float64 ";
  const ToolRun ok = run(common + "--plane 0.018,0,0,1,0,0 --fix-below -1,0,0,-0.0 --fix-below 1,0,0,1e-9 --out " +
                         (dir / "out").string());
  EXPECT_EQ(ok.status, 1) << ok.output;  // the option given twice
  // linear tets, as cut_bar.h's library zones
  const ToolRun r = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 0,0,1,1e-9 --shear-modulus 1e4 --element linear --out " +
                        (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const ZoneFile f = read_zone_file((dir / "out" / "zones.yaml").string());
  const CutBar& b = cut_bar(3, SeamKind::Traction);
  ASSERT_EQ(f.zones.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(f.entries[k].name, "zone" + std::to_string(k));
    EXPECT_EQ(f.zones[k].shear_modulus_pa, 1e4);
    EXPECT_EQ(f.zones[k].model->fixed, b.zones[k].model->fixed);
    EXPECT_LT((zone_surface_m(f.zones[k]).vertices - zone_surface_m(b.zones[k]).vertices).cwiseAbs().maxCoeff(), 1e-12);
  }
  ASSERT_EQ(f.seams.size(), 1u);
  EXPECT_EQ(f.seams[0].vertices_a, b.problems.seams[0].vertices_a);
  EXPECT_EQ(f.seams[0].vertices_b, b.problems.seams[0].vertices_b);
  EXPECT_EQ(f.seams[0].kind, SeamKind::Traction);
  // The zones read from the file bond as the library's: the same solution.
  const std::vector<ZoneLoad> loads = far_end_load(b);
  const MultizoneSolution from_file = MultizoneSolver(f.zones, f.seams).solve(loads);
  const MultizoneSolution from_library = MultizoneSolver(b.zones, b.problems.seams).solve(loads);  // kG = 1e4
  for (int k = 0; k < 2; ++k)
    EXPECT_LT(max_norm(from_file.zones[k].displacements - from_library.zones[k].displacements),
              1e-9 * max_norm(from_library.zones[1].displacements));

  // Refusals before any work: a zone without support, a plane missing the mesh, a bad seam kind.
  const ToolRun nosup = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 1,0,0,0.001 --out " + (dir / "b").string());
  EXPECT_EQ(nosup.status, 1);
  EXPECT_NE(nosup.output.find("zone1 has no support"), std::string::npos) << nosup.output;
  const ToolRun miss = run(common + "--plane 0.5,0,0,1,0,0 --fix-below 0,0,1,1e-9 --out " + (dir / "b").string());
  EXPECT_NE(miss.output.find("plane 0 does not cut the mesh"), std::string::npos) << miss.output;
  const ToolRun kind = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 0,0,1,1e-9 --seam glued --out " + (dir / "b").string());
  EXPECT_NE(kind.output.find("--seam must be traction or held"), std::string::npos) << kind.output;
  const ToolRun method = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 0,0,1,1e-9 --method fdm --out " + (dir / "b").string());
  EXPECT_NE(method.output.find("--method must be fem or bem, got 'fdm'"), std::string::npos) << method.output;
  const ToolRun bem_tets = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 0,0,1,1e-9 --method bem --max-volume 1e-8 --out " +
                               (dir / "b").string());
  EXPECT_NE(bem_tets.output.find("--max-volume is for the FEM precompute"), std::string::npos) << bem_tets.output;
  EXPECT_FALSE(fs::exists(dir / "b" / "zones.yaml"));
  // BEM zones end to end: written, read back, their models made by the BEM.
  const ToolRun bem = run(common + "--plane 0.018,0,0,1,0,0 --fix-below 0,0,1,1e-9 --method bem --out " + (dir / "bem").string());
  ASSERT_EQ(bem.status, 0) << bem.output;
  const ZoneFile fb = read_zone_file((dir / "bem" / "zones.yaml").string(), {1e4});
  ASSERT_EQ(fb.zones.size(), 2u);
  for (const Zone& z : fb.zones) EXPECT_EQ(z.model->provenance.method, "bem");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace deformable_gf::test
