// Elastic kinematic chains (thesis 5.1.3, eq. 5.9-5.22): cubes stacked along z bonded at
// held seams (their seam faces fixed in each zone's RBVP), against direct FEM solves of
// the union of their tetrahedra; zones turned at a joint; rigid zones (5.1.5) driving an
// elastic one.
#include <gtest/gtest.h>

#include "deformable_gf/cma/capacitance_solver.h"
#include "chain.h"
#include "expect_refusal.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

// Zone k's free vertices on the top face of the chain of `count` zones, inside a central
// square of half-width `half` [m].
std::vector<int> tip_patch(const Chain& t, int k, double half) {
  const Eigen::Matrix3Xd xs = zone_surface_m(t.zones[k]).vertices;
  std::vector<int> out;
  for (int v : t.zones[k].model->free) {
    const Eigen::Vector3d x = xs.col(v);
    if (std::abs(x.z() - (k + 1) * kSide) < 1e-12 && (x.head<2>().array() - 0.5 * kSide).abs().maxCoeff() <= half + 1e-12)
      out.push_back(v);
  }
  return out;
}

// Every zone's free vertices loaded by a traction p_k (different per zone).
std::vector<ZoneLoad> side_loads(const Chain& t) {
  std::vector<ZoneLoad> loads;
  for (int k = 0; k < static_cast<int>(t.zones.size()); ++k)
    loads.push_back(uniform_traction(t.zones[k].model->free, Eigen::Vector3d(100.0 * (k + 1), -60.0 * k, -300.0 + 50 * k)));
  return loads;
}

// Zone `z` alone, solved by its own CMA with its fixed vertices moved as the solution says
// (CapacitanceSolver::set_support_displacement) under the same loads: its displacements,
// constraint forces and support forces (seam forces at held seam vertices) must be the
// solution's. Object frame in, zone frame for the CMA.
void expect_zone_alone(const Zone& z, const ZoneLoad& load, const std::vector<int>& S, const ZoneSolution& zs,
                       double scale, double fscale, const std::string& who) {
  const GFModel& m = *z.model;
  const Eigen::Matrix3d R = z.pose.linear();
  const double L = m.length_scale_m;
  Eigen::Matrix3Xd D(3, m.fixed.size());
  for (size_t i = 0; i < m.fixed.size(); ++i) D.col(i) = R.transpose() * zs.displacements.col(m.fixed[i]);
  CapacitanceSolver cma(z.model, z.shear_modulus_pa);
  cma.set_support_displacement(D);
  if (!S.empty()) cma.set_constraints(S);
  const Eigen::Matrix3Xd prescribed = S.empty() ? Eigen::Matrix3Xd(3, 0) : Eigen::Matrix3Xd(R.transpose() * load.prescribed);
  const ContactSolution cs = cma.solve(prescribed, load.traction_ids, R.transpose() * load.tractions);
  EXPECT_LT(max_norm(R * cma.displacements(cs) - zs.displacements), 1e-10 * scale) << who;
  if (!S.empty()) {
    EXPECT_LT((R * cs.nodal_forces - zs.nodal_forces).norm(), 1e-9 * fscale) << who;
  }
  const Eigen::Matrix3Xd st = cma.support_tractions(cs);
  for (size_t i = 0; i < m.fixed.size(); ++i) {
    const int v = m.fixed[i];
    const Eigen::Vector3d f = R * st.col(i) * (m.areas(v) * L * L);
    const auto it = std::find(zs.seam_vertices.begin(), zs.seam_vertices.end(), v);
    const Eigen::Vector3d mine = it == zs.seam_vertices.end() ? Eigen::Vector3d(zs.support_forces.col(i))
                                                              : Eigen::Vector3d(zs.seam_forces.col(it - zs.seam_vertices.begin()));
    EXPECT_LT((f - mine).norm(), 1e-9 * fscale) << who << " fixed vertex " << v;
  }
}

Eigen::Vector3d traction_force(const Zone& z, const ZoneLoad& l) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  const double L = z.model->length_scale_m;
  for (size_t i = 0; i < l.traction_ids.size(); ++i) f += z.model->areas(l.traction_ids[i]) * L * L * l.tractions.col(i);
  return f;
}

// The union of the zones' tetrahedra with the seam nodes merged is the same FEM problem
// the held seams condense: equal to round-off.
TEST(MultizoneChain, HeldSeamsEqualTheUnionStiffnessExactly) {
  for (int count : {2, 3}) {
    const Chain& t = cube_chain(3, count, false);
    MultizoneSolver solver(t.zones, t.seams);
    size_t pairs = 0;
    for (const Seam& s : t.seams) {
      pairs += s.vertices_a.size();
      EXPECT_EQ(s.kind, SeamKind::Held);
    }
    EXPECT_EQ(pairs, 16u * (count - 1));  // 4 x 4 grid points per seam face
    EXPECT_EQ(solver.seam_unknowns(), 3 * static_cast<Eigen::Index>(pairs));
    EXPECT_EQ(solver.seam_chain(), count == 3);  // block-tridiagonal LU from two seams on
    const std::vector<ZoneLoad> loads = side_loads(t);
    const MultizoneSolution sol = solver.solve(loads);
    const UnionSolution ref = union_solve(t, loads, std::vector<std::vector<int>>(count));
    EXPECT_GT(max_norm(ref.u), 1e-5);
    EXPECT_LT(union_error(t, sol, ref), 1e-9) << count << " zones";
  }
}

// Contact on the tip zone, tractions on the middle one: the contact force reaches the base
// through both held seams; Newton's third law and continuity at every pair; each zone
// recomputed alone by its own CMA from the seam displacements the solution reports.
TEST(MultizoneChain, ContactOnTheTipTransmitsThroughTheHeldSeams) {
  const Chain& t = cube_chain(3, 3, false);
  MultizoneSolver solver(t.zones, t.seams);
  const std::vector<std::vector<int>> S = {{}, {}, tip_patch(t, 2, 0.2 * kSide)};
  ASSERT_EQ(S[2].size(), 4u);
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads(3);
  loads[1] = side_loads(t)[1];
  loads[2].prescribed = Eigen::Vector3d(2e-5, -1e-5, -1e-4).replicate(1, S[2].size());
  const MultizoneSolution sol = solver.solve(loads);
  const UnionSolution ref = union_solve(t, loads, S);
  EXPECT_LT(union_error(t, sol, ref), 1e-9);
  const Eigen::Matrix3Xd ref_contact = ref.reactions.rightCols(S[2].size());
  const double fscale = ref_contact.norm();
  EXPECT_LT((sol.zones[2].nodal_forces - ref_contact).norm(), 1e-9 * fscale);

  const Eigen::Vector3d contact = sol.zones[2].nodal_forces.rowwise().sum();
  const Eigen::Vector3d traction = traction_force(t.zones[1], loads[1]);
  const Eigen::Vector3d base = sol.zones[0].support_forces.rowwise().sum();
  EXPECT_LT((base + contact + traction).norm(), 1e-9 * fscale);
  const Eigen::Index nf = static_cast<Eigen::Index>(t.union_fixed.size());
  EXPECT_LT((base - ref.reactions.leftCols(nf).rowwise().sum()).norm(), 1e-9 * fscale);
  for (int k = 1; k < 3; ++k) EXPECT_EQ(sol.zones[k].support_forces.norm(), 0) << "no own support";
  // Per zone: own support + seams + contact + tractions = 0.
  EXPECT_LT((base + sol.zones[0].seam_force).norm(), 1e-9 * fscale);
  EXPECT_LT((sol.zones[1].seam_force + traction).norm(), 1e-9 * fscale);
  EXPECT_LT((sol.zones[2].seam_force + contact).norm(), 1e-9 * fscale);
  EXPECT_GT(sol.zones[0].seam_force.norm(), 0.5 * contact.norm());

  double third = 0, cont = 0, scale = 0;
  for (const ZoneSolution& z : sol.zones) scale = std::max(scale, max_norm(z.displacements));
  for (size_t s = 0; s < t.seams.size(); ++s) {
    const Seam& sm = t.seams[s];
    const ZoneSolution &a = sol.zones[sm.zone_a], &b = sol.zones[sm.zone_b];
    const size_t off_a = sm.zone_a == 0 ? 0 : t.seams[s - 1].vertices_a.size();  // zone a's earlier seam
    for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
      ASSERT_EQ(a.seam_vertices[off_a + j], sm.vertices_a[j]);
      ASSERT_EQ(b.seam_vertices[j], sm.vertices_b[j]);
      third = std::max(third, (a.seam_forces.col(off_a + j) + b.seam_forces.col(j)).norm());
      EXPECT_EQ(sol.seam_forces[s].col(j), b.seam_forces.col(j));
      cont = std::max(cont, (a.displacements.col(sm.vertices_a[j]) - b.displacements.col(sm.vertices_b[j])).norm());
    }
  }
  std::printf("held seams: Newton's third law residual %.3g N (seam force %.3g N), continuity %.3g m\n", third,
              sol.seam_forces[0].norm(), cont);
  EXPECT_LT(third, 1e-12 * sol.seam_forces[0].norm());
  EXPECT_LT(cont, 1e-15 * scale);
  for (int k = 0; k < 3; ++k)
    expect_zone_alone(t.zones[k], loads[k], S[k], sol.zones[k], scale, fscale, zone_label(t.zones[k], k));
}

// Turning every zone together (set_zone_poses, no refactorisation: relative orientations
// unchanged) turns the solution with it, as does a solver built on the turned chain.
TEST(MultizoneChain, RotatingEveryZoneRotatesTheSolutionWithoutRefactoring) {
  const Chain& t = cube_chain(3, 3, false);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix();
  T.translation() << 0.2, 0.1, -0.3;
  const Eigen::Matrix3d R = T.linear();
  const std::vector<std::vector<int>> S = {{}, {}, tip_patch(t, 2, 0.2 * kSide)};
  std::vector<ZoneLoad> loads(3);
  loads[1] = side_loads(t)[1];
  loads[2].prescribed = Eigen::Vector3d(1e-5, 3e-5, -8e-5).replicate(1, S[2].size());
  std::vector<ZoneLoad> turned = loads;
  for (ZoneLoad& l : turned) l.tractions = R * l.tractions, l.prescribed = R * l.prescribed;

  MultizoneSolver solver(t.zones, t.seams);
  solver.set_constraints(S);
  const MultizoneSolution a = solver.solve(loads);
  EXPECT_FALSE(solver.set_zone_poses(std::vector<Eigen::Isometry3d>(3, T)));
  EXPECT_EQ(solver.refactorisations(), 0);
  const MultizoneSolution b = solver.solve(turned);
  std::vector<Zone> moved = t.zones;
  for (Zone& z : moved) z.pose = T;
  MultizoneSolver built(moved, {find_held_seam(moved, 0, 1, 1e-9), find_held_seam(moved, 1, 2, 1e-9)});
  built.set_constraints(S);
  const MultizoneSolution c = built.solve(turned);
  const double scale = max_norm(a.zones[2].displacements), fscale = a.zones[2].nodal_forces.norm();
  for (const MultizoneSolution* x : {&b, &c})
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(max_norm(R * a.zones[k].displacements - x->zones[k].displacements), 1e-10 * scale) << k;
      EXPECT_LT((R * a.zones[k].support_forces - x->zones[k].support_forces).norm(), 1e-10 * fscale) << k;
      EXPECT_LT((R * a.zones[k].seam_forces - x->zones[k].seam_forces).norm(), 1e-10 * fscale) << k;
      EXPECT_LT((R * a.zones[k].nodal_forces - x->zones[k].nodal_forces).norm(), 1e-10 * fscale) << k;
    }
}


// Zone 1 turned by `theta` about the y axis through the centre of the seam (the joint),
// zone 0 held at the base, zone 1 at its tip by its own link: pure kinematic bending.
Eigen::Isometry3d joint_turn(double theta) {
  const Eigen::Vector3d c(0.5 * kSide, 0.5 * kSide, kSide);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.translation() = c - T.linear() * c;
  return T;
}

// Largest distance between the chain's deformed positions (pose x + u) and the union's
// (x + u), over every zone's surface vertices.
double position_difference(const Chain& t, const MultizoneSolution& sol, const std::vector<Eigen::Isometry3d>& poses,
                           const Eigen::Matrix3Xd& union_u) {
  double err = 0;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix3Xd x = zone_surface_m(t.zones[k]).vertices;
    for (int v = 0; v < x.cols(); ++v) {
      const int n = t.node_map[k][v];
      err = std::max(err, (poses[k] * Eigen::Vector3d(x.col(v)) + sol.zones[k].displacements.col(v) -
                           (t.union_tets.nodes.col(n) + union_u.col(n))).norm());
    }
  }
  return err;
}

// The chain's own model of the bent configuration solved directly: zone k's tetrahedra
// placed by its pose, the seam nodes shared with zone 1's displacement offset by the gap
// G its turn opens, (K_0 + K_1^placed) U = K_1^placed G, u_1 = U - G; contact vertices
// displaced as prescribed. Returns the largest difference to the chain's displacements,
// relative to the largest displacement.
double bent_fem_error(const Chain& t, const std::vector<Eigen::Isometry3d>& poses, const MultizoneSolution& sol,
                      std::vector<ZoneLoad> loads, const std::vector<std::vector<int>>& S) {
  const int N = static_cast<int>(t.union_tets.nodes.cols());
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::SparseMatrix<double> K1(3 * N, 3 * N);
  for (int k = 0; k < 2; ++k) {
    TetMesh placed = t.setup[k].tets;
    placed.nodes = poses[k] * (placed.nodes * t.setup[k].length_scale_m);
    const Eigen::SparseMatrix<double> Kk = assemble_stiffness(placed, kG, kNu);
    std::vector<Eigen::Triplet<double>> tk;
    for (int c = 0; c < Kk.outerSize(); ++c)
      for (Eigen::SparseMatrix<double>::InnerIterator it(Kk, c); it; ++it)
        tk.emplace_back(3 * t.node_map[k][it.row() / 3] + it.row() % 3, 3 * t.node_map[k][it.col() / 3] + it.col() % 3,
                        it.value());
    trip.insert(trip.end(), tk.begin(), tk.end());
    if (k == 1) K1.setFromTriplets(tk.begin(), tk.end());
  }
  Eigen::SparseMatrix<double> K(3 * N, 3 * N);
  K.setFromTriplets(trip.begin(), trip.end());
  Eigen::Matrix3Xd G = Eigen::Matrix3Xd::Zero(3, N);  // the gap at zone 1's seam nodes
  for (int v : t.seams[0].vertices_b) {
    const Eigen::Vector3d x = t.setup[1].length_scale_m * t.setup[1].tets.nodes.col(v);
    G.col(t.node_map[1][v]) = poses[1] * x - x;
  }
  const Eigen::VectorXd KG = K1 * Eigen::Map<const Eigen::VectorXd>(G.data(), G.size());
  const Eigen::Matrix3Xd extra = Eigen::Map<const Eigen::Matrix3Xd>(KG.data(), 3, N);
  for (int k = 0; k < 2; ++k)  // U = u_k + G at a constrained vertex
    for (size_t i = 0; i < S[k].size(); ++i) loads[k].prescribed.col(i) += G.col(t.node_map[k][S[k][i]]);
  const UnionSolution bent = union_solve(t, loads, S, nullptr, &K, &extra);
  double err = 0;
  for (int k = 0; k < 2; ++k)
    for (int v = 0; v < t.zones[k].model->num_vertices(); ++v) {
      const int n = t.node_map[k][v];
      const Eigen::Vector3d u = bent.u.col(n) - (k == 1 ? Eigen::Vector3d(G.col(n)) : Eigen::Vector3d::Zero());
      err = std::max(err, (sol.zones[k].displacements.col(v) - u).norm());
    }
  return err / max_norm(bent.u);
}

// The bent chain against two direct FEM solves of the bent configuration (no GFs):
// (a) the chain's own model of it: zone 0's tetrahedra in place, zone 1's turned with its
//     link, the seam nodes shared with zone 1's displacement offset by the gap its turn
//     opens (5.13/5.15): (K_0 + K_1^turned) U = K_1^turned G, u_1 = U - G. Exact (1e-9),
//     at any angle.
// (b) the union's linear FEM in its rest configuration, the tip link displaced by the
//     rigid motion (T - I) x. Linear (Cauchy) strain is not invariant under rotation
//     (5.1.3): the rigid motion carries the spurious strain (cos theta - 1) ~ theta^2 / 2,
//     so the two differ by O(theta^2 s) in position against O(theta s) of motion: relative
//     difference below theta / 2 (0.19 theta seen), quadrupling when theta doubles.
TEST(MultizoneChain, TurnedJointMatchesTheFemOfTheBentConfiguration) {
  const Chain& t = cube_chain(3, 2, true);
  MultizoneSolver solver(t.zones, t.seams);
  double previous = 0;
  for (double theta : {0.02, 0.04}) {
    const std::vector<Eigen::Isometry3d> poses = {Eigen::Isometry3d::Identity(), joint_turn(theta)};
    EXPECT_TRUE(solver.set_zone_poses(poses));
    const MultizoneSolution sol = solver.solve({});

    const double exact = bent_fem_error(t, poses, sol, std::vector<ZoneLoad>(2), {{}, {}});
    EXPECT_LT(exact, 1e-9) << "theta " << theta;

    // (b) the linear union, the tip link moved rigidly.
    Eigen::Matrix3Xd link(3, t.union_fixed.size());
    for (size_t i = 0; i < t.union_fixed.size(); ++i) {
      const Eigen::Vector3d x = t.union_tets.nodes.col(t.union_fixed[i]);
      link.col(i) = x.z() > 1.5 * kSide ? Eigen::Vector3d(poses[1] * x - x) : Eigen::Vector3d::Zero();
    }
    const UnionSolution linear = union_solve(t, std::vector<ZoneLoad>(2), {{}, {}}, &link);
    const double diff = position_difference(t, sol, poses, linear.u);
    const double rel = diff / max_norm(linear.u);
    std::printf("joint turned %.3f rad: chain vs its bent FEM %.3g; vs the union's linear FEM %.3g m (%.3g relative)\n",
                theta, exact, diff, rel);
    EXPECT_LT(rel, 0.5 * theta);
    // Continuity of positions (5.13) and Newton's third law (5.14) across the turned seam.
    const Seam& sm = t.seams[0];
    const double fs = sol.seam_forces[0].norm();
    EXPECT_GT(fs, 0);
    for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
      const Eigen::Vector3d xa = zone_surface_m(t.zones[0]).vertices.col(sm.vertices_a[j]);
      const Eigen::Vector3d xb = zone_surface_m(t.zones[1]).vertices.col(sm.vertices_b[j]);
      EXPECT_LT((poses[0] * xa + sol.zones[0].displacements.col(sm.vertices_a[j]) -
                 (poses[1] * xb + sol.zones[1].displacements.col(sm.vertices_b[j]))).norm(), 1e-15) << "pair " << j;
      EXPECT_LT((sol.zones[0].seam_forces.col(j) + sol.zones[1].seam_forces.col(j)).norm(), 1e-12 * fs) << "pair " << j;
    }
    if (previous > 0) {
      EXPECT_GT(diff / previous, 3.5);
      EXPECT_LT(diff / previous, 4.5);
    }
    previous = diff;
  }
  EXPECT_EQ(solver.refactorisations(), 2);
  // Back to the reference: no gap, no load, no deformation.
  EXPECT_TRUE(solver.set_zone_poses({Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()}));
  EXPECT_EQ(solver.refactorisations(), 3);
  EXPECT_LT(max_norm(solver.solve({}).zones[1].displacements), 1e-18);

  // Contact on zone 1's side x = s set first: turning the joint re-forms its Schur
  // complement with the seam system; still the bent FEM's, now with the contact.
  std::vector<int> side;
  const Eigen::Matrix3Xd x1 = zone_surface_m(t.zones[1]).vertices;
  for (int v : t.zones[1].model->free)
    if (std::abs(x1(0, v) - kSide) < 1e-12 && std::abs(x1(1, v) - 0.5 * kSide) < 0.2 * kSide) side.push_back(v);
  ASSERT_FALSE(side.empty());
  const std::vector<std::vector<int>> S = {{}, side};
  solver.set_constraints(S);
  std::vector<ZoneLoad> loads(2);
  loads[1].prescribed = Eigen::Vector3d(-4e-5, 1e-5, 0).replicate(1, side.size());
  loads[0] = uniform_traction(t.zones[0].model->free, {50, 0, -100});
  const std::vector<Eigen::Isometry3d> poses = {Eigen::Isometry3d::Identity(), joint_turn(0.03)};
  EXPECT_TRUE(solver.set_zone_poses(poses));
  const MultizoneSolution sol = solver.solve(loads);
  EXPECT_LT(bent_fem_error(t, poses, sol, loads, S), 1e-9);
  EXPECT_GT(sol.zones[1].nodal_forces.norm(), 0);
}

// The same bent finger with a traction seam (the seam faces free in each zone's RBVP, no
// fixed-vertex columns): the gap enters the continuity rows (u_b - u_a = -g); equal to the
// same bent FEM, and to the straight union when the joint is back in place.
TEST(MultizoneChain, TractionSeamTurnedJointMatchesTheBentFem) {
  const Chain& t = cube_chain(3, 2, true, SeamKind::Traction);
  ASSERT_EQ(t.seams[0].kind, SeamKind::Traction);
  EXPECT_EQ(t.seams[0].vertices_a.size(), 16u);
  MultizoneSolver solver(t.zones, t.seams);
  std::vector<int> sides;  // zone 0's free vertices off the seam face z = s
  for (int v : t.zones[0].model->free)
    if (zone_surface_m(t.zones[0]).vertices(2, v) < kSide - 1e-12) sides.push_back(v);
  std::vector<ZoneLoad> loads = {uniform_traction(sides, {0, 80, -150}), ZoneLoad{}};
  const MultizoneSolution straight = solver.solve(loads);
  EXPECT_LT(union_error(t, straight, union_solve(t, loads, {{}, {}})), 1e-9);
  const std::vector<Eigen::Isometry3d> poses = {Eigen::Isometry3d::Identity(), joint_turn(0.03)};
  EXPECT_TRUE(solver.set_zone_poses(poses));
  EXPECT_LT(bent_fem_error(t, poses, solver.solve(loads), loads, {{}, {}}), 1e-9);
}

// Two rigid links (5.1.5) holding an elastic pad at its bottom and top faces; the top link
// moved: the pad is its own CMA solve with those support displacements, and each link
// carries the opposite of the pad's support forces there, as force and torque.
TEST(MultizoneRigid, RigidLinksDriveAnElasticZone) {
  const Chain& c = cube_chain(3, 3, false);
  const auto [zones, seams] = pad_between_links(c);
  const Zone& pad = zones[1];  // held at z = s and z = 2 s, nothing else
  const Eigen::Matrix3Xd xs = zone_surface_m(pad).vertices;
  MultizoneSolver solver(zones, seams);
  EXPECT_EQ(solver.seam_unknowns(), 0);  // rigid seams are prescribed motions
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d top(0.5 * kSide, 0.5 * kSide, 2 * kSide);
  T.linear() = Eigen::AngleAxisd(0.03, Eigen::Vector3d(1, 0.5, 0).normalized()).toRotationMatrix();
  T.translation() = top - T.linear() * top + Eigen::Vector3d(1e-4, 0, -5e-5);
  EXPECT_FALSE(solver.set_zone_poses({Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity(), T}));
  std::vector<ZoneLoad> loads(3);
  loads[1] = uniform_traction(pad.model->free, {200, -100, 50});
  const MultizoneSolution sol = solver.solve(loads);

  // The pad alone: support displacement zero at the lower link, T x - x at the upper.
  const GFModel& m = *pad.model;
  Eigen::Matrix3Xd D = Eigen::Matrix3Xd::Zero(3, m.fixed.size());
  for (size_t i = 0; i < m.fixed.size(); ++i) {
    const Eigen::Vector3d x = xs.col(m.fixed[i]);
    if (x.z() > 1.5 * kSide) D.col(i) = T * x - x;
  }
  EXPECT_LT(max_norm(D - [&] { Eigen::Matrix3Xd d(3, m.fixed.size());
                               for (size_t i = 0; i < m.fixed.size(); ++i) d.col(i) = sol.zones[1].displacements.col(m.fixed[i]);
                               return d; }()), 1e-15);
  const double scale = max_norm(sol.zones[1].displacements);
  const double fscale = sol.zones[2].seam_forces.norm();
  EXPECT_GT(scale, 1e-4);
  expect_zone_alone(pad, loads[1], {}, sol.zones[1], scale, fscale, "pad");
  // Each link: the opposite of the pad's seam forces, resultant and moment about its origin.
  for (int i : {0, 2}) {
    const int s = i == 0 ? 0 : 1;
    const Seam& sm = seams[s];
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), tq = Eigen::Vector3d::Zero();
    const std::vector<int>& pad_side = i == 0 ? sm.vertices_b : sm.vertices_a;
    const size_t off = i == 0 ? 0 : seams[0].vertices_a.size();
    for (size_t j = 0; j < pad_side.size(); ++j) {
      const Eigen::Vector3d on_link = -sol.zones[1].seam_forces.col(off + j);
      f += on_link;
      tq += (solver.zones()[i].pose * Eigen::Vector3d(xs.col(pad_side[j])) - solver.zones()[i].pose.translation()).cross(on_link);
    }
    EXPECT_LT((sol.zones[i].seam_force - f).norm(), 1e-12 * fscale) << zones[i].name;
    EXPECT_LT((sol.zones[i].seam_torque - tq).norm(), 1e-12 * fscale * kSide) << zones[i].name;
  }
  // The links together carry the tractions.
  EXPECT_LT((sol.zones[0].seam_force + sol.zones[2].seam_force - traction_force(pad, loads[1])).norm(), 1e-9 * fscale);
  EXPECT_EQ(solver.refactorisations(), 0);  // a rigid zone's orientation never enters the system
}

// The block-tridiagonal LU against a dense LU of the same nonsymmetric block-tridiagonal
// matrix (blocks of different sizes, zero outside the three block diagonals).
TEST(SeamFactor, BlockTridiagonalLuEqualsDenseLu) {
  const std::vector<Eigen::Index> sizes = {6, 9, 3, 12};
  const Eigen::Index n = 30;
  std::srand(7);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  for (size_t i = 0, oi = 0; i < sizes.size(); oi += sizes[i], ++i)
    for (size_t j = (i ? i - 1 : 0), oj = (i ? oi - sizes[i - 1] : 0); j < std::min(sizes.size(), i + 2); oj += sizes[j], ++j)
      A.block(oi, oj, sizes[i], sizes[j]) = Eigen::MatrixXd::Random(sizes[i], sizes[j]) + (i == j ? 8.0 : 0.0) *
                                            Eigen::MatrixXd::Identity(sizes[i], sizes[j]);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Random(n, 5);
  SeamFactor chain, dense;
  chain.compute(A, sizes, true);
  dense.compute(A, sizes, false);
  EXPECT_TRUE(chain.tridiagonal());
  EXPECT_FALSE(dense.tridiagonal());
  const Eigen::MatrixXd X = Eigen::PartialPivLU<Eigen::MatrixXd>(A).solve(B);
  EXPECT_LT((chain.solve(B) - X).norm(), 1e-12 * X.norm());
  EXPECT_LT((A * chain.solve(B) - B).norm(), 1e-12 * B.norm());
  EXPECT_LT((dense.solve(B) - X).norm(), 1e-14 * X.norm());
  EXPECT_GT(chain.rcond(), 0);
}

TEST(MultizoneChain, RefusesBadHeldSeamsRigidZonesAndPoses) {
  const Chain& t = cube_chain(3, 2, false);
  const Seam& s = t.seams[0];
  // Zones without fixed-vertex columns (the traction-seam cubes).
  const TwoCubes& plain = two_cubes(4);
  Seam on_plain{0, 1, {plain.zones[0].model->fixed[0]}, {plain.zones[1].model->fixed[0]}, SeamKind::Held};
  expect_msg([&] { MultizoneSolver(plain.zones, {on_plain}); }, "zone 'cube 0' has no fixed-vertex columns");
  expect_msg([&] { find_held_seam(plain.zones, 0, 1, 1e-9); }, "is free in");
  Seam bad = s;
  bad.vertices_a[0] = t.zones[0].model->free[0];
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "seam 0 side a (zone 'segment 0'): vertex " +
                                                         std::to_string(bad.vertices_a[0]) + " is free in the zone's RBVP");
  expect_msg([&] { MultizoneSolver(t.zones, {s, s}); }, "seam 1 side a (zone 'segment 0'): vertex " +
                                                          std::to_string(s.vertices_a[0]) + " is already on another held seam");
  bad = s;
  bad.vertices_b[2] = bad.vertices_b[1];
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "of side b is listed twice");
  std::vector<Zone> z = t.zones;
  z[1].pose.translation() << 0, 0, 1e-3;
  expect_msg([&] { MultizoneSolver(z, {s}); }, "more than the seam tolerance");

  // Rigid zones.
  Zone link;
  link.name = "link";
  link.rigid_points = zone_surface_m(t.zones[0]).vertices.leftCols(3);
  std::vector<Zone> with_link = {t.zones[0], t.zones[1], link};
  Seam traction_rigid{2, 1, {0}, {0}, SeamKind::Traction};
  expect_msg([&] { MultizoneSolver(with_link, {traction_rigid}); }, "a traction seam cannot join rigid zone 'link'");
  std::vector<Zone> two_links = {link, link, t.zones[0]};
  expect_msg([&] { MultizoneSolver(two_links, {Seam{0, 1, {0}, {0}, SeamKind::Held}}); }, "joins two rigid zones");
  expect_msg([&] { MultizoneSolver({link}, {}); }, "every zone is rigid");
  Seam out{2, 0, {7}, {t.zones[0].model->fixed[0]}, SeamKind::Held};
  expect_msg([&] { MultizoneSolver(with_link, {out}); }, "seam 0 side a (zone 'link'): vertex 7 is out of range [0, 3)");
  Zone both = link;
  both.model = t.zones[0].model;
  expect_msg([&] { MultizoneSolver({t.zones[0], both}, {}); }, "has both a model and rigid points");
  // A rigid link at zone 0's base: no constraints, no loads on it.
  Zone base;
  base.name = "base";
  const std::vector<int>& own = t.own_support[0];
  base.rigid_points.resize(3, own.size());
  for (size_t j = 0; j < own.size(); ++j) base.rigid_points.col(j) = zone_surface_m(t.zones[0]).vertices.col(own[j]);
  std::vector<Zone> based = {t.zones[0], t.zones[1], base};
  MultizoneSolver solver(based, {s, find_held_seam(based, 2, 0, 1e-9)});
  expect_msg([&] { solver.set_constraints({{}, {}, {0}}); }, "zone 'base' constraints: a rigid zone takes no constraints");
  std::vector<ZoneLoad> loads(3);
  loads[2].traction_ids = {0};
  loads[2].tractions = Eigen::Matrix3Xd::Zero(3, 1);
  expect_msg([&] { solver.solve(loads); }, "zone 'base' is rigid: it takes no loads");

  // Poses: wrong count, not rigid; the previous poses stay.
  expect_msg([&] { solver.set_zone_poses({Eigen::Isometry3d::Identity()}); }, "1 zone poses for 3 zones");
  std::vector<Eigen::Isometry3d> poses(3, Eigen::Isometry3d::Identity());
  poses[1].linear() *= 1.01;
  expect_msg([&] { solver.set_zone_poses(poses); }, "zone 'segment 1': pose is not a rigid transform");
  EXPECT_TRUE(solver.zones()[1].pose.isApprox(Eigen::Isometry3d::Identity()));
  EXPECT_EQ(solver.refactorisations(), 0);
}

// Two cubes held only at the seam between them: the pair floats, the seam system is singular.
TEST(MultizoneChain, RefusesAFloatingChain) {
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  opt.fixed_columns = true;
  std::vector<Zone> zones;
  for (int k = 0; k < 2; ++k) {
    TriangleMesh m = box_surface(Eigen::Vector3d::Constant(kSide), Eigen::Vector3i::Constant(2));
    m.vertices.row(2).array() += k * kSide;
    zones.push_back(Zone{std::make_shared<GFModel>(precompute_fem(m, plane_z(m, kSide), kNu, opt)), kG,
                         Eigen::Isometry3d::Identity(), ""});
  }
  try {
    MultizoneSolver(zones, {find_held_seam(zones, 0, 1, 1e-9)});
    FAIL() << "accepted a floating chain";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the seam system is numerically singular"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace deformable_gf::test
