// The multizone object as one GF model (union_model.h) driven by the ordinary CMA, against
// direct FEM solves of the union of the zones' tetrahedra (exact: the same stiffness) and,
// for a turned chain, against the multizone solver's own constrained solve.
#include <gtest/gtest.h>

#include "chain.h"
#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/triangle_mesh.h"
#include "deformable_gf/multizone/seam_matching.h"
#include "deformable_gf/multizone/union_model.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

// Union vertices on the plane z = c within `half` of (cx, cy) in x and y [m].
std::vector<int> union_patch(const UnionModel& u, double c, double cx, double cy, double half) {
  const GFModel& m = *u.model;
  std::vector<int> out;
  for (int i : m.free) {
    const Eigen::Vector3d x = m.length_scale_m * m.mesh.vertices.col(i);
    if (std::abs(x.z() - c) < 1e-9 && std::abs(x.x() - cx) <= half + 1e-9 && std::abs(x.y() - cy) <= half + 1e-9)
      out.push_back(i);
  }
  return out;
}

// The union's constraints as the zones' (each union vertex on its first source), with the
// position of each union constraint among the reference's constraint reactions.
struct ZoneConstraints {
  std::vector<std::vector<int>> S;
  std::vector<ZoneLoad> loads;
  std::vector<Eigen::Index> reaction_col;
};
ZoneConstraints on_zones(const UnionModel& u, int zones, const std::vector<int>& S, const Eigen::Matrix3Xd& U,
                         Eigen::Index first_col) {
  ZoneConstraints z;
  z.S.resize(zones);
  z.loads.resize(zones);
  std::vector<std::vector<Eigen::Vector3d>> vals(zones);
  std::vector<std::pair<int, int>> at;
  for (size_t i = 0; i < S.size(); ++i) {
    const auto [k, v] = u.sources[S[i]][0];
    at.push_back({k, static_cast<int>(z.S[k].size())});
    z.S[k].push_back(v);
    vals[k].push_back(U.col(i));
  }
  std::vector<Eigen::Index> offset(zones + 1, first_col);
  for (int k = 0; k < zones; ++k) {
    offset[k + 1] = offset[k] + static_cast<Eigen::Index>(z.S[k].size());
    z.loads[k].prescribed.resize(3, vals[k].size());
    for (size_t i = 0; i < vals[k].size(); ++i) z.loads[k].prescribed.col(i) = vals[k][i];
  }
  for (const auto& [k, i] : at) z.reaction_col.push_back(offset[k] + i);
  return z;
}

// Two cubes bonded at their shared face are one 2 x 1 x 1 box: the seam caps and the
// seam's interior vertices are gone, and the CMA on the union's GFs, pressed on a patch
// across the seam, is the direct FEM solve of the union's tetrahedra.
TEST(UnionModel, TwoCubesPressedAcrossTheSeamEqualTheUnionFem) {
  const TwoCubes& t = two_cubes(4);
  const MultizoneSolver solver(t.zones, t.seams);
  const UnionModel u = build_union_model(solver, kG);
  const GFModel& m = *u.model;
  EXPECT_EQ(check_closed_manifold(m.mesh), "");
  EXPECT_EQ(m.num_vertices(), 2 * (8 * 4 + 8 * 4 + 4 * 4) + 2);  // the box surface with 8 x 4 x 4 cells
  EXPECT_TRUE(m.reciprocal());
  EXPECT_EQ(u.base_displacement.norm(), 0);  // zones at their reference poses

  const std::vector<int> S = union_patch(u, kSide, kSide, 0.5 * kSide, 0.25 * kSide);
  int merged = 0;
  for (int i : S) merged += u.sources[i].size() == 2;
  ASSERT_EQ(S.size(), 9u);
  ASSERT_EQ(merged, 3);  // the patch's middle row is on the seam
  const Eigen::Matrix3Xd U = Eigen::Vector3d(2e-5, -1e-5, -1e-4).replicate(1, S.size());
  CapacitanceSolver cma(u.model, kG);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(U);
  const Eigen::Matrix3Xd disp = cma.displacements(sol);

  const Eigen::Index nf = static_cast<Eigen::Index>(t.union_fixed.size());
  const ZoneConstraints zc = on_zones(u, 2, S, U, nf);
  const UnionSolution ref = union_solve(t, zc.loads, zc.S);
  double err = 0;
  for (int i = 0; i < m.num_vertices(); ++i) {
    const auto [k, v] = u.sources[i][0];
    err = std::max(err, (disp.col(i) - ref.u.col(t.node_map[k][v])).norm());
  }
  EXPECT_LT(err, 1e-9 * max_norm(ref.u));
  double ferr = 0, fscale = 0;
  for (size_t i = 0; i < S.size(); ++i) {
    ferr = std::max(ferr, (sol.nodal_forces.col(i) - ref.reactions.col(zc.reaction_col[i])).norm());
    fscale = std::max(fscale, ref.reactions.col(zc.reaction_col[i]).norm());
  }
  EXPECT_LT(ferr, 1e-9 * fscale);
  // The supports carry the press: their reactions as the union's, balancing the contact.
  const Eigen::Matrix3Xd p = cma.support_tractions(sol);
  Eigen::Vector3d support = Eigen::Vector3d::Zero();
  const double L = m.length_scale_m;
  for (size_t f = 0; f < m.fixed.size(); ++f) support += L * L * m.areas(m.fixed[f]) * p.col(f);  // p [Pa]
  EXPECT_LT((support - ref.reactions.leftCols(nf).rowwise().sum()).norm(), 1e-9 * sol.force.norm());
  EXPECT_LT((support + sol.force).norm(), 1e-9 * sol.force.norm());

  // Maxwell-Betti holds for the bonded object: Xi D_a^-1 is symmetric.
  std::vector<Eigen::Index> all(3 * m.free.size());
  for (size_t c = 0; c < all.size(); ++c) all[c] = static_cast<Eigen::Index>(c);
  Eigen::MatrixXd M = m.xi_pp.gather(all, all);
  for (size_t c = 0; c < all.size(); ++c) M.col(c) /= m.areas(m.free[c / 3]);
  EXPECT_LT((M - M.transpose()).norm(), 1e-10 * M.norm());
}

// A force at a seam vertex acts on the bonded pair: put on either zone's side it gives the
// same solution, the union FEM's for that nodal force.
TEST(UnionModel, AForceAtASeamVertexActsOnTheBondedPair) {
  const TwoCubes& t = two_cubes(4);
  const MultizoneSolver solver(t.zones, t.seams);
  const Seam& sm = t.seams[0];
  size_t j = 0;  // a pair on the top rim of the seam face
  while (std::abs(zone_surface_m(t.zones[0]).vertices(2, sm.vertices_a[j]) - kSide) > 1e-12) ++j;
  const Eigen::Vector3d force(0.3, -0.2, -1.0);  // [N]
  MultizoneSolution sol[2];
  for (int side = 0; side < 2; ++side) {
    const int k = side == 0 ? sm.zone_a : sm.zone_b, v = side == 0 ? sm.vertices_a[j] : sm.vertices_b[j];
    const GFModel& m = *t.zones[k].model;
    std::vector<ZoneLoad> loads(2);
    loads[k] = uniform_traction({v}, force / (m.areas(v) * m.length_scale_m * m.length_scale_m));
    sol[side] = solver.solve(loads);
  }
  const TwoCubes& tc = t;
  const int N = static_cast<int>(tc.union_tets.nodes.cols());
  Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Zero(3, N);
  f.col(tc.node_map[sm.zone_a][sm.vertices_a[j]]) = force;
  const UnionSolution ref = union_solve(tc, std::vector<ZoneLoad>(2), {{}, {}}, nullptr, nullptr, &f);
  EXPECT_LT(union_error(tc, sol[0], ref), 1e-9);
  EXPECT_LT(union_error(tc, sol[1], ref), 1e-9);
}

// A chain with its joint turned: the union is taken in the bent configuration (the gaps'
// deformation in its rest surface), its held seam vertices have no column, and a press on
// the tip by the CMA on the union equals the multizone solver's own constrained solve
// (its Schur complement of the seam system) less the bend.
TEST(UnionModel, TurnedChainPressedOnTheTipEqualsTheMultizoneSolve) {
  const Chain& t = cube_chain(3, 2, false);
  MultizoneSolver solver(t.zones, t.seams);
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d joint(0.5 * kSide, 0.5 * kSide, kSide);
  turn.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
  turn.translation() = joint - turn.linear() * joint;
  solver.set_zone_poses({Eigen::Isometry3d::Identity(), turn});
  const UnionModel u = build_union_model(solver, kG);
  const GFModel& m = *u.model;
  EXPECT_EQ(check_closed_manifold(m.mesh), "");
  EXPECT_GT(u.base_displacement.colwise().norm().maxCoeff(), 1e-5);  // the turn bends the chain
  EXPECT_FALSE(m.columns.empty());  // the held seam's rim vertices carry no column
  for (int v : t.seams[0].vertices_a) {
    const int i = u.union_vertex[0][v];
    if (i >= 0) EXPECT_TRUE(m.is_free(i) && !m.has_column(i)) << "seam vertex " << v;
  }
  // The rest surface is the posed zones plus the bend.
  const MultizoneSolution bent = solver.solve({});
  for (int i = 0; i < m.num_vertices(); ++i)
    for (const auto& [k, v] : u.sources[i]) {
      const Eigen::Vector3d x = t.zones[k].model->length_scale_m * t.zones[k].model->mesh.vertices.col(v);
      const Eigen::Vector3d posed = solver.zones()[k].pose * x + bent.zones[k].displacements.col(v);
      EXPECT_LT((posed - m.length_scale_m * m.mesh.vertices.col(i)).norm(), 1e-12) << "union vertex " << i;
    }

  // The tip face of zone 1, wherever the turn put it: its vertices' union ids.
  std::vector<int> S, tip;
  for (int v : plane_z(t.zones[1].model->mesh, 2 * kSide / t.zones[1].model->length_scale_m))
    if (t.zones[1].model->is_free(v) &&
        (t.zones[1].model->length_scale_m * t.zones[1].model->mesh.vertices.col(v).head<2>().array() - 0.5 * kSide)
                .abs()
                .maxCoeff() <= 0.2 * kSide + 1e-12)
      tip.push_back(v), S.push_back(u.union_vertex[1][v]);
  ASSERT_EQ(S.size(), 4u);
  const Eigen::Matrix3Xd U = Eigen::Vector3d(1e-5, 2e-5, -1e-4).replicate(1, S.size());
  CapacitanceSolver cma(u.model, kG);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(U);
  const Eigen::Matrix3Xd disp = cma.displacements(sol);

  MultizoneSolver direct = solver;
  direct.set_constraints({{}, tip});
  std::vector<ZoneLoad> loads(2);
  loads[1].prescribed.resize(3, tip.size());
  for (size_t i = 0; i < tip.size(); ++i) loads[1].prescribed.col(i) = U.col(i) + bent.zones[1].displacements.col(tip[i]);
  const MultizoneSolution ref = direct.solve(loads);
  double err = 0, scale = 0;
  for (int i = 0; i < m.num_vertices(); ++i) {
    const auto [k, v] = u.sources[i][0];
    const Eigen::Vector3d r = ref.zones[k].displacements.col(v) - bent.zones[k].displacements.col(v);
    err = std::max(err, (disp.col(i) - r).norm());
    scale = std::max(scale, r.norm());
  }
  EXPECT_GT(scale, 5e-5);
  EXPECT_LT(err, 1e-9 * scale);
  EXPECT_LT((sol.nodal_forces - ref.zones[1].nodal_forces).norm(), 1e-9 * ref.zones[1].nodal_forces.norm());

  // The union's contact forces as multizone loads give the same seam forces.
  const MultizoneSolution back = solver.solve(union_loads(u, solver, S, sol.nodal_forces));
  EXPECT_LT((back.seam_forces[0] - ref.seam_forces[0]).norm(), 1e-9 * ref.seam_forces[0].norm());
}

// Rigid links (5.1.5) holding a pad, the upper one moved: the union is the pad in the
// configuration the links put it in, its link-held faces fixed; a press on a side face by
// the CMA on the union equals the multizone constrained solve less that configuration's
// deformation, and the union's support reactions at each link's face are the forces the
// pad exerts on that link through the seam (less the configuration's own).
TEST(UnionModel, PadBetweenRigidLinksEqualsTheMultizoneSolve) {
  const Chain& c = cube_chain(3, 3, false);
  const auto [zones, seams] = pad_between_links(c);
  MultizoneSolver solver(zones, seams);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d top(0.5 * kSide, 0.5 * kSide, 2 * kSide);
  T.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = top - T.linear() * top;
  solver.set_zone_poses({Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), T});
  const UnionModel u = build_union_model(solver, kG);
  const GFModel& m = *u.model;
  EXPECT_EQ(m.num_vertices(), zones[1].model->num_vertices());  // nothing merged: the links have no surface
  EXPECT_EQ(m.fixed.size(), zones[1].model->fixed.size());      // the faces the links hold
  EXPECT_GT(u.base_displacement.colwise().norm().maxCoeff(), 1e-5);

  // The side face y = s pushed in at its middle row.
  std::vector<int> S, side;
  for (int i : m.free) {
    const Eigen::Vector3d x = m.length_scale_m * m.mesh.vertices.col(i) - u.base_displacement.col(i);
    if (std::abs(x.y() - kSide) < 1e-9 && std::abs(x.z() - 1.5 * kSide) < 0.2 * kSide && m.has_column(i))
      S.push_back(i), side.push_back(u.sources[i][0].second);
  }
  ASSERT_FALSE(S.empty());
  const Eigen::Matrix3Xd U = Eigen::Vector3d(0, -1e-4, 0).replicate(1, S.size());
  CapacitanceSolver cma(u.model, kG);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(U);
  const MultizoneSolution bent = solver.solve({});
  MultizoneSolver direct = solver;
  direct.set_constraints({{}, side, {}});
  std::vector<ZoneLoad> loads(3);
  loads[1].prescribed.resize(3, side.size());
  for (size_t i = 0; i < side.size(); ++i) loads[1].prescribed.col(i) = U.col(i) + bent.zones[1].displacements.col(side[i]);
  const MultizoneSolution ref = direct.solve(loads);
  const Eigen::Matrix3Xd disp = cma.displacements(sol);
  double err = 0, scale = 0;
  for (int i = 0; i < m.num_vertices(); ++i) {
    const int v = u.sources[i][0].second;
    const Eigen::Vector3d r = ref.zones[1].displacements.col(v) - bent.zones[1].displacements.col(v);
    err = std::max(err, (disp.col(i) - r).norm());
    scale = std::max(scale, r.norm());
  }
  EXPECT_LT(err, 1e-9 * scale);
  EXPECT_LT((sol.nodal_forces - ref.zones[1].nodal_forces).norm(), 1e-9 * sol.nodal_forces.norm());
  const Eigen::Matrix3Xd p = cma.support_tractions(sol);
  const double L = m.length_scale_m;
  for (int link : {0, 2}) {
    Eigen::Vector3d on_link = Eigen::Vector3d::Zero();  // from the union: minus the reaction on the pad
    for (size_t f = 0; f < m.fixed.size(); ++f) {
      const Eigen::Vector3d x = L * m.mesh.vertices.col(m.fixed[f]) - u.base_displacement.col(m.fixed[f]);
      if ((link == 0) == (x.z() < 1.5 * kSide)) on_link -= L * L * m.areas(m.fixed[f]) * p.col(f);
    }
    const Eigen::Vector3d want = ref.zones[link].seam_force - bent.zones[link].seam_force;
    EXPECT_LT((on_link - want).norm(), 1e-9 * sol.force.norm()) << zones[link].name;
  }
}

// Surface-only seam unknowns (surface_only_seam): two cubes bonded at the rim of their
// shared face only. The union is still the closed box (the caps are inside, their interior
// unbonded), the CMA on it equals the multizone solver's constrained solve with that seam
// exactly, and against the fully bonded cubes the press is softer but within a bound.
TEST(UnionModel, SurfaceOnlySeamBondsTheRim) {
  const TwoCubes& t = two_cubes(4);
  const Seam rim = surface_only_seam(t.zones, t.seams[0]);
  EXPECT_EQ(rim.vertices_a.size(), 4u * 4 - 5);  // the face's 16 boundary vertices but the 5 on the support
  EXPECT_THROW(surface_only_seam(t.zones, Seam{0, 1, {}, {}, SeamKind::Held}), std::invalid_argument);
  const MultizoneSolver full(t.zones, t.seams), solver(t.zones, {rim});
  EXPECT_LT(solver.seam_unknowns(), full.seam_unknowns());
  const UnionModel u = build_union_model(solver, kG), uf = build_union_model(full, kG);
  EXPECT_EQ(check_closed_manifold(u.model->mesh), "");
  EXPECT_EQ(u.model->num_vertices(), uf.model->num_vertices());

  // beside the seam, on zone 1 (the multizone solver constrains no seam vertex)
  const std::vector<int> S = union_patch(u, kSide, 1.3 * kSide, 0.5 * kSide, 0.25 * kSide);
  ASSERT_EQ(S.size(), 6u);
  const Eigen::Matrix3Xd U = Eigen::Vector3d(0, 0, -1e-4).replicate(1, S.size());
  CapacitanceSolver cma(u.model, kG), cma_full(uf.model, kG);
  cma.set_constraints(S);
  cma_full.set_constraints(S);  // the same vertex ids: both unions are built in the same order
  const ContactSolution sol = cma.solve(U), sol_full = cma_full.solve(U);
  // The reference: the constraints on the zones' vertices, solved by the multizone solver.
  MultizoneSolver direct = solver;
  const ZoneConstraints zc = on_zones(u, 2, S, U, 0);
  direct.set_constraints(zc.S);
  const MultizoneSolution ref = direct.solve(zc.loads);
  Eigen::Vector3d ref_force = Eigen::Vector3d::Zero();
  for (const ZoneSolution& z : ref.zones) ref_force += z.nodal_forces.rowwise().sum();
  EXPECT_LT((sol.force - ref_force).norm(), 1e-9 * ref_force.norm());
  const double softer = sol.force.z() / sol_full.force.z();
  std::printf("surface-only seam: %zu of %zu pairs, press force %.4g of the fully bonded one\n", rim.vertices_a.size(),
              t.seams[0].vertices_a.size(), softer);
  EXPECT_LT(softer, 1.0);   // less bond, a softer object
  EXPECT_GT(softer, 0.5);   // the press is beside the seam: the rim carries most of it
}

TEST(UnionModel, RefusesABadModulusAndBadLoads) {
  const TwoCubes& t = two_cubes(4);
  const MultizoneSolver solver(t.zones, t.seams);
  EXPECT_THROW(build_union_model(solver, 0), std::invalid_argument);
  EXPECT_THROW(build_union_model(solver, std::nan("")), std::invalid_argument);
  const UnionModel u = build_union_model(solver, kG);
  EXPECT_THROW(union_loads(u, solver, {u.model->fixed[0]}, Eigen::Matrix3Xd::Zero(3, 1)), std::invalid_argument);
  EXPECT_THROW(union_loads(u, solver, {u.model->free[0]}, Eigen::Matrix3Xd::Zero(3, 2)), std::invalid_argument);
  EXPECT_THROW(union_loads(u, solver, {u.model->num_vertices()}, Eigen::Matrix3Xd::Zero(3, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace deformable_gf::test
