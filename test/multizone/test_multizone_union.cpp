// Two cubes bonded at their shared face (thesis 5.1.2, eq. 5.6-5.8) against the FEM of
// their union: exactly when the union's stiffness is the two zones' own tetrahedra with
// the seam nodes merged, and to discretisation tolerance against an independent
// precompute of the union's surface.
#include <gtest/gtest.h>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multizone/multizone_solver.h"
#include "cubes.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

// True on an interior plane x = k s, k = 1 .. zones - 1, where the seams are.
bool on_seam_plane(const CubeRow& t, double x) {
  const double k = std::round(x / kSide);
  return std::abs(x - k * kSide) < 1e-9 && k >= 1 && k < static_cast<double>(t.zones.size());
}

// Free vertices of zone k on its top face (z = s) away from the seam planes.
std::vector<int> top_off_seam(const TwoCubes& t, int k) {
  const GFModel& m = *t.zones[k].model;
  const Eigen::Matrix3Xd xs = zone_surface_m(t.zones[k]).vertices;
  std::vector<int> out;
  for (int v : m.free) {
    const Eigen::Vector3d x = xs.col(v);
    if (std::abs(x.z() - kSide) < 1e-12 && !on_seam_plane(t, x.x())) out.push_back(v);
  }
  return out;
}

// Zone k's top vertices inside a central square patch of half-width `half` [m].
std::vector<int> top_patch(const TwoCubes& t, int k, double half) {
  const Eigen::Matrix3Xd xs = zone_surface_m(t.zones[k]).vertices;
  const Eigen::Vector2d c((k + 0.5) * kSide, 0.5 * kSide);
  std::vector<int> out;
  for (int v : top_off_seam(t, k)) {
    const Eigen::Vector3d x = xs.col(v);
    if ((x.head<2>() - c).cwiseAbs().maxCoeff() <= half + 1e-12) out.push_back(v);
  }
  return out;
}

TEST(MultizoneUnion, SeamFoundOnTheSharedFace) {
  const TwoCubes& t = two_cubes(4);
  // 5 x 5 grid points on the shared face, minus the 5 held on the bottom edge.
  EXPECT_EQ(t.seams[0].vertices_a.size(), 20u);
  for (size_t j = 0; j < t.seams[0].vertices_a.size(); ++j) {
    const Eigen::Vector3d xa = zone_surface_m(t.zones[0]).vertices.col(t.seams[0].vertices_a[j]);
    const Eigen::Vector3d xb = zone_surface_m(t.zones[1]).vertices.col(t.seams[0].vertices_b[j]);
    EXPECT_NEAR(xa.x(), kSide, 1e-12);
    EXPECT_LT((xa - xb).norm(), 1e-12);
  }
  // On the seam's border the two sides' nodal areas differ (each has its own outer faces):
  // Newton's third law then acts on nodal forces, not on tractions, which the exact tests see.
  int differ = 0;
  for (size_t j = 0; j < t.seams[0].vertices_a.size(); ++j)
    differ += std::abs(t.zones[0].model->areas(t.seams[0].vertices_a[j]) - t.zones[1].model->areas(t.seams[0].vertices_b[j])) >
              1e-3 * t.zones[0].model->areas(t.seams[0].vertices_a[j]);
  EXPECT_GT(differ, 0);
}

// Tractions on both zones: the bonded zones are the union's own FEM problem, condensed.
TEST(MultizoneUnion, TractionsEqualTheUnionStiffnessExactly) {
  const TwoCubes& t = two_cubes(4);
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {300, -100, -1000}),
                                       uniform_traction(top_off_seam(t, 1), {-200, 50, -500})};
  const MultizoneSolution sol = solver.solve(loads);
  const UnionSolution ref = union_solve(t, loads, {{}, {}});
  EXPECT_GT(max_norm(ref.u), 1e-5);  // a real deformation: ~0.1 mm on a 2 cm cube
  EXPECT_LT(union_error(t, sol, ref), 1e-9);
}

// Contact on zone 1 (prescribed displacement, the CMA rows) and a traction on zone 0,
// solved with the seam in one system: displacements and contact forces as the union's,
// and the contact force carried to both supports through the seam.
TEST(MultizoneUnion, ContactOnOneZoneTransmitsThroughTheSeam) {
  const TwoCubes& t = two_cubes(4);
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<std::vector<int>> S = {{}, top_patch(t, 1, 0.25 * kSide)};
  ASSERT_EQ(S[1].size(), 9u);
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {0, 80, 0}), ZoneLoad{}};
  loads[1].prescribed = Eigen::Vector3d(2e-5, 0, -1e-4).replicate(1, S[1].size());
  const MultizoneSolution sol = solver.solve(loads);
  const UnionSolution ref = union_solve(t, loads, S);
  EXPECT_LT(union_error(t, sol, ref), 1e-9);
  const Eigen::Index nf = static_cast<Eigen::Index>(t.union_fixed.size());
  const Eigen::Vector3d contact = sol.zones[1].nodal_forces.rowwise().sum();
  EXPECT_LT((sol.zones[1].nodal_forces - ref.reactions.rightCols(S[1].size())).norm(), 1e-9 * contact.norm());

  // Force balance over both supports, the contact and the traction (the seam forces cancel).
  const Eigen::Vector3d support0 = sol.zones[0].support_forces.rowwise().sum();
  const Eigen::Vector3d support1 = sol.zones[1].support_forces.rowwise().sum();
  const Eigen::Vector3d traction = 80.0 * Eigen::Vector3d::UnitY() *
                                   [&] { double a = 0; for (int v : loads[0].traction_ids) a += t.zones[0].model->areas(v);
                                         return a * std::pow(t.zones[0].model->length_scale_m, 2); }();
  EXPECT_LT((support0 + support1 + contact + traction).norm(), 1e-9 * contact.norm());
  EXPECT_LT((support0 + support1 - ref.reactions.leftCols(nf).rowwise().sum()).norm(), 1e-9 * contact.norm());
  // Zone 0 is not touched: its support carries the load it receives through the seam.
  const Eigen::Vector3d seam_on_0 = sol.zones[0].seam_forces.rowwise().sum();
  EXPECT_GT(support0.norm(), 0.05 * contact.norm());
  EXPECT_LT((support0 + seam_on_0 + traction).norm(), 1e-9 * contact.norm());
  EXPECT_LT((support1 + contact + sol.zones[1].seam_forces.rowwise().sum()).norm(), 1e-9 * contact.norm());
}

// Three cubes in a row: the middle one touches two seams and is pressed; the outer ones
// carry tractions. Every zone a seam touches contributes its blocks to the seam system.
TEST(MultizoneUnion, ThreeZonesTwoSeamsEqualTheUnionExactly) {
  const CubeRow& t = cube_row(3, 3);
  ASSERT_EQ(t.seams.size(), 2u);
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<std::vector<int>> S = {{}, top_patch(t, 1, 0.2 * kSide), {}};
  ASSERT_FALSE(S[1].empty());
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {0, 100, -200}), ZoneLoad{},
                                 uniform_traction(top_off_seam(t, 2), {-50, 0, 300})};
  loads[1].prescribed = Eigen::Vector3d(1e-5, 0, -8e-5).replicate(1, S[1].size());
  const MultizoneSolution sol = solver.solve(loads);
  const UnionSolution ref = union_solve(t, loads, S);
  EXPECT_LT(union_error(t, sol, ref), 1e-9);
  const Eigen::Matrix3Xd ref_contact = ref.reactions.rightCols(S[1].size());
  EXPECT_LT((sol.zones[1].nodal_forces - ref_contact).norm(), 1e-9 * ref_contact.norm());
  // The middle zone feels both seams, each with the opposite of what its neighbour feels.
  EXPECT_EQ(sol.zones[1].seam_vertices.size(), t.seams[0].vertices_b.size() + t.seams[1].vertices_a.size());
  for (int s = 0; s < 2; ++s) EXPECT_GT(sol.seam_forces[s].norm(), 0);
}

// Two copies of one model, the second turned about z: the zones' compliances are rotated
// into the object frame before they are added (eq. 5.8 in a common frame).
TEST(MultizoneUnion, ZonesInDifferentFramesEqualTheUnionExactly) {
  const CubeRow& t = turned_pair(4);
  EXPECT_EQ(t.zones[0].model, t.zones[1].model);
  EXPECT_EQ(t.seams[0].vertices_a.size(), 20u);
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<std::vector<int>> S = {{}, top_patch(t, 1, 0.25 * kSide)};
  ASSERT_EQ(S[1].size(), 9u);
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {150, -60, -400}), ZoneLoad{}};
  loads[1].prescribed = Eigen::Vector3d(3e-5, 1e-5, -8e-5).replicate(1, S[1].size());
  const MultizoneSolution sol = solver.solve(loads);
  const UnionSolution ref = union_solve(t, loads, S);
  EXPECT_LT(union_error(t, sol, ref), 1e-9);
  const Eigen::Matrix3Xd ref_contact = ref.reactions.rightCols(S[1].size());
  EXPECT_LT((sol.zones[1].nodal_forces - ref_contact).norm(), 1e-9 * ref_contact.norm());
}

// Continuity (5.6) and Newton's third law (5.7) at every seam vertex, and each zone's
// displacement recomputed independently by its own CMA from the forces reported on it.
TEST(MultizoneSeam, ContinuityAndThirdLawAtEverySeamVertex) {
  const TwoCubes& t = two_cubes(4);
  MultizoneSolver solver(t.zones, t.seams);
  solver.set_constraints({{}, top_patch(t, 1, 0.25 * kSide)});
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {100, 0, -300}), ZoneLoad{}};
  loads[1].prescribed = Eigen::Vector3d(0, 1e-5, -5e-5).replicate(1, 9);
  const MultizoneSolution sol = solver.solve(loads);
  const double scale = std::max(max_norm(sol.zones[0].displacements), max_norm(sol.zones[1].displacements));
  const Eigen::Matrix3Xd& f = sol.seam_forces[0];
  ASSERT_EQ(sol.zones[0].seam_vertices, t.seams[0].vertices_a);
  ASSERT_EQ(sol.zones[1].seam_vertices, t.seams[0].vertices_b);
  for (size_t j = 0; j < t.seams[0].vertices_a.size(); ++j) {
    const Eigen::Vector3d ua = sol.zones[0].displacements.col(t.seams[0].vertices_a[j]);
    const Eigen::Vector3d ub = sol.zones[1].displacements.col(t.seams[0].vertices_b[j]);
    EXPECT_LT((ua - ub).norm(), 1e-12 * scale) << "pair " << j;
    EXPECT_LT((sol.zones[0].seam_forces.col(j) + sol.zones[1].seam_forces.col(j)).norm(), 1e-14 * f.norm()) << "pair " << j;
    EXPECT_EQ(sol.zones[1].seam_forces.col(j), f.col(j));
  }
  EXPECT_GT(f.norm(), 0);
  // Each zone alone under what the solution says acts on it: the seam forces and
  // tractions as tractions f / (a L^2), the constraint forces likewise.
  for (int k = 0; k < 2; ++k) {
    const GFModel& m = *t.zones[k].model;
    const double L = m.length_scale_m;
    std::vector<int> ids = loads[k].traction_ids;
    Eigen::Matrix3Xd p(3, ids.size() + sol.zones[k].seam_vertices.size() + sol.zones[k].constrained.size());
    p.leftCols(ids.size()) = loads[k].tractions;
    auto add = [&](const std::vector<int>& vs, const Eigen::Matrix3Xd& forces) {
      for (size_t i = 0; i < vs.size(); ++i) {
        p.col(ids.size()) = forces.col(i) / (m.areas(vs[i]) * L * L);
        ids.push_back(vs[i]);
      }
    };
    add(sol.zones[k].seam_vertices, sol.zones[k].seam_forces);
    add(sol.zones[k].constrained, sol.zones[k].nodal_forces);
    CapacitanceSolver cma(t.zones[k].model, kG);
    const ContactSolution cs = cma.solve(Eigen::Matrix3Xd(3, 0), ids, p);
    EXPECT_LT(max_norm(cma.displacements(cs) - sol.zones[k].displacements), 1e-12 * scale) << "zone " << k;
    if (k == 1) {  // the constrained vertices sit where they were prescribed
      EXPECT_LT(max_norm(cma.displacements(cs, sol.zones[1].constrained) - loads[1].prescribed), 1e-12 * scale);
    }
  }
}

// A rigid motion of every zone together moves and turns the solution with it.
TEST(MultizoneRigid, RotatingAllZonesRotatesTheSolution) {
  const TwoCubes& t = two_cubes(4);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() << 0.1, -0.2, 0.3;
  const Eigen::Matrix3d R = T.linear();
  std::vector<Zone> moved = t.zones;
  for (Zone& z : moved) z.pose = T;
  const std::vector<std::vector<int>> S = {{}, top_patch(t, 1, 0.25 * kSide)};
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {100, 40, -300}), ZoneLoad{}};
  loads[1].prescribed = Eigen::Vector3d(1e-5, -2e-5, -5e-5).replicate(1, S[1].size());
  MultizoneSolver still(t.zones, t.seams);
  still.set_constraints(S);
  const MultizoneSolution a = still.solve(loads);
  std::vector<ZoneLoad> turned = loads;
  for (ZoneLoad& l : turned) l.tractions = R * l.tractions, l.prescribed = R * l.prescribed;
  MultizoneSolver rotated(moved, {find_seam(moved, 0, 1, 1e-9)});
  rotated.set_constraints(S);
  const MultizoneSolution b = rotated.solve(turned);
  const double scale = max_norm(a.zones[1].displacements);
  const double fscale = a.zones[1].nodal_forces.norm();
  for (int k = 0; k < 2; ++k) {
    EXPECT_LT(max_norm(R * a.zones[k].displacements - b.zones[k].displacements), 1e-10 * scale);
    EXPECT_LT((R * a.zones[k].support_forces - b.zones[k].support_forces).norm(), 1e-10 * fscale);
    EXPECT_LT((R * a.zones[k].seam_forces - b.zones[k].seam_forces).norm(), 1e-10 * fscale);
  }
  EXPECT_LT((R * a.zones[1].nodal_forces - b.zones[1].nodal_forces).norm(), 1e-10 * fscale);
}

// Each cube meshed by TetGen on its own against one precompute of the union's surface
// (a different tetrahedral mesh, not split at the seam): equal to discretisation error.
// Returns the largest displacement difference relative to the largest displacement, and
// the contact force's relative difference.
std::pair<double, double> difference_to_union_precompute(int cells) {
  const TwoCubes& t = two_cubes(cells);
  const TriangleMesh whole = box_surface(Eigen::Vector3d(2 * kSide, kSide, kSide), Eigen::Vector3i(2 * cells, cells, cells));
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // linear, as the zones of two_cubes (cubes.h)
  opt.precision = GFPrecision::Float64;
  auto model = std::make_shared<GFModel>(precompute_fem(whole, bottom_vertices(whole), kNu, opt));
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<std::vector<int>> S = {{}, top_patch(t, 1, 0.25 * kSide)};
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads = {uniform_traction(top_off_seam(t, 0), {0, 0, -500}), ZoneLoad{}};
  loads[1].prescribed = Eigen::Vector3d(0, 0, -1e-4).replicate(1, S[1].size());
  const MultizoneSolution sol = solver.solve(loads);

  // The same loads on the union model, vertex for vertex.
  std::vector<VertexMatch> to_whole;
  for (int k = 0; k < 2; ++k) to_whole.push_back(match_coincident_vertices(zone_surface_m(t.zones[k]), whole, 1e-9));
  auto whole_vertex = [&](int k, int v) {
    const auto& va = to_whole[k].vertices_a;
    const auto it = std::find(va.begin(), va.end(), v);
    return it == va.end() ? -1 : to_whole[k].vertices_b[it - va.begin()];
  };
  std::vector<int> S_whole, T_whole;
  for (int v : S[1]) S_whole.push_back(whole_vertex(1, v));
  for (int v : loads[0].traction_ids) T_whole.push_back(whole_vertex(0, v));
  CapacitanceSolver cma(model, kG);
  cma.set_constraints(S_whole);
  const ContactSolution cs = cma.solve(loads[1].prescribed, T_whole, loads[0].tractions);
  const Eigen::Matrix3Xd u_whole = cma.displacements(cs);

  double err = 0;
  for (int k = 0; k < 2; ++k)
    for (size_t j = 0; j < to_whole[k].vertices_a.size(); ++j)
      err = std::max(err, (sol.zones[k].displacements.col(to_whole[k].vertices_a[j]) -
                           u_whole.col(to_whole[k].vertices_b[j])).norm());
  err /= max_norm(u_whole);
  const double force_err = (sol.zones[1].nodal_forces.rowwise().sum() - cs.force).norm() / cs.force.norm();
  std::printf("%d cells per cube edge: separately meshed zones vs union precompute: displacement %.3g, "
              "contact force %.3g (relative)\n", cells, err, force_err);
  return {err, force_err};
}

TEST(MultizoneUnion, SeparatelyMeshedZonesMatchTheUnionPrecompute) {
  const auto coarse = difference_to_union_precompute(4);
  const auto fine = difference_to_union_precompute(6);
  EXPECT_LT(coarse.first, 0.10);
  EXPECT_LT(coarse.second, 0.03);
  EXPECT_LT(fine.first, coarse.first);
  EXPECT_LT(fine.second, coarse.second);
}

}  // namespace
}  // namespace deformable_gf::test
