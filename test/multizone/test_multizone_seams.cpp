// Seam finding (coincident vertices, non-conforming interfaces) and the refusals of the
// multizone solver.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "deformable_gf/multizone/multizone_solver.h"
#include "cubes.h"
#include "expect_refusal.h"

namespace deformable_gf::test {
namespace {

TEST(SeamMatching, MatchesTheSharedFaceOfTwoCubes) {
  const TriangleMesh a = cube_at(0, 3), b = cube_at(kSide, 3);
  const VertexMatch m = match_coincident_vertices(a, b, 1e-9);
  ASSERT_EQ(m.vertices_a.size(), 16u);  // 4 x 4 grid points of the face x = s
  for (size_t j = 0; j < m.vertices_a.size(); ++j) {
    EXPECT_NEAR(a.vertices(0, m.vertices_a[j]), kSide, 1e-15);
    EXPECT_EQ(a.vertices.col(m.vertices_a[j]), b.vertices.col(m.vertices_b[j]));
  }
}

TEST(SeamMatching, RefusesANonConformingSeamNamingTheVertex) {
  // 3 cells against 2 along the face: the middle grid points of one side lie on the
  // other's triangles with no vertex there.
  const TriangleMesh a = cube_at(0, 3), b = cube_at(kSide, 2);
  try {
    match_coincident_vertices(a, b, 1e-9, "left", "right");
    FAIL() << "accepted a non-conforming seam";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("non-conforming seam: vertex "), std::string::npos) << what;
    EXPECT_NE(what.find(" lies on face "), std::string::npos) << what;
    // The vertex named is on the shared plane and has no partner.
    const int v = std::stoi(what.substr(what.find("vertex ") + 7));
    const bool in_left = what.find("of left") < what.find("of right");
    const TriangleMesh& m = in_left ? a : b;
    EXPECT_NEAR(m.vertices(0, v), kSide, 1e-15);
  }
}

TEST(SeamMatching, RefusesBadToleranceAmbiguityAndNoContact) {
  const TriangleMesh a = cube_at(0, 2), b = cube_at(kSide, 2);
  expect_msg([&] { match_coincident_vertices(a, b, 0); }, "tolerance");
  expect_msg([&] { match_coincident_vertices(a, b, 0.6 * kSide); }, "tolerance too large");
  expect_msg([&] { match_coincident_vertices(a, cube_at(3 * kSide, 2), 1e-9); }, "share no vertex");
}

TEST(SeamMatching, FindSeamLeavesOutPairsHeldOnBothSides) {
  const TwoCubes& t = two_cubes(4);
  for (size_t j = 0; j < t.seams[0].vertices_a.size(); ++j) {
    EXPECT_TRUE(t.zones[0].model->is_free(t.seams[0].vertices_a[j]));
    EXPECT_TRUE(t.zones[1].model->is_free(t.seams[0].vertices_b[j]));
  }
  // Zone 1 held on its face x = s instead: the seam is half held, half free.
  const TriangleMesh right = cube_at(kSide, 2);
  std::vector<int> held;
  for (int v = 0; v < right.num_vertices(); ++v)
    if (std::abs(right.vertices(0, v) - kSide) < 1e-12) held.push_back(v);
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  std::vector<Zone> zones = {t.zones[0], Zone{std::make_shared<GFModel>(precompute_fem(right, held, kNu, opt)), kG, Eigen::Isometry3d::Identity(), ""}};
  const TriangleMesh left = cube_at(0, 2);
  zones[0].model = std::make_shared<GFModel>(precompute_fem(left, bottom_vertices(left), kNu, opt));
  expect_msg([&] { find_seam(zones, 0, 1, 1e-9); }, "is fixed by its support");
}

TEST(MultizoneSolver, RefusesBadZonesAndSeams) {
  const TwoCubes& t = two_cubes(4);
  const Seam& s = t.seams[0];
  expect_msg([&] { MultizoneSolver({}, {}); }, "no zones");
  std::vector<Zone> z = t.zones;
  z[1].shear_modulus_pa = -1;
  expect_msg([&] { MultizoneSolver(z, {s}); }, "zone 'cube 1': shear modulus");
  z = t.zones;
  z[0].pose.linear() *= 1.01;
  expect_msg([&] { MultizoneSolver(z, {s}); }, "not a rigid transform");
  z = t.zones;
  z[1].pose.translation() << 1e-3, 0, 0;  // zone 1 moved apart: the seam no longer closes
  expect_msg([&] { MultizoneSolver(z, {s}); }, "more than the seam tolerance");

  Seam bad = s;
  bad.vertices_b.pop_back();
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "the interface must conform");
  bad = s;
  bad.zone_b = 0;
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "to itself");
  bad = s;
  bad.vertices_a[0] = t.zones[0].model->fixed[0];
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "is fixed by the zone's support");
  bad = s;
  bad.vertices_a[1] = bad.vertices_a[0];
  expect_msg([&] { MultizoneSolver(t.zones, {bad}); }, "is listed twice");
  // The same pairs bonded twice would repeat continuity rows.
  expect_msg([&] { MultizoneSolver(t.zones, {s, s}); }, "seam 1: pair 0 (vertex " + std::to_string(s.vertices_a[0]) +
                                                           " of zone 'cube 0', vertex " + std::to_string(s.vertices_b[0]) +
                                                           " of zone 'cube 1') is already bonded");
}

// Three cubes around the edge x = y = s: where they meet, the third seam closes a loop of
// continuity conditions the other two already impose.
TEST(MultizoneSolver, RefusesALoopOfSeamsAtAVertexWhereThreeZonesMeet) {
  FemOptions opt;
  opt.precision = GFPrecision::Float64;
  std::vector<Zone> zones;
  for (const Eigen::Vector3d& at : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(kSide, 0, 0), Eigen::Vector3d(0, kSide, 0)}) {
    TriangleMesh m = cube_at(0, 2);
    m.vertices.colwise() += at;
    zones.push_back(Zone{std::make_shared<GFModel>(precompute_fem(m, bottom_vertices(m), kNu, opt)), kG,
                         Eigen::Isometry3d::Identity(), ""});
  }
  const std::vector<Seam> seams = {find_seam(zones, 0, 1, 1e-9), find_seam(zones, 0, 2, 1e-9), find_seam(zones, 1, 2, 1e-9)};
  EXPECT_EQ(seams[2].vertices_a.size(), 2u);  // the shared edge above the support
  expect_msg([&] { MultizoneSolver(zones, seams); }, "seam 2: pair 0");
  expect_msg([&] { MultizoneSolver(zones, seams); }, "is already bonded through other seam pairs");
  MultizoneSolver two_seams(zones, {seams[0], seams[1]});  // the loop left open
  EXPECT_EQ(two_seams.seam_unknowns(), 3 * static_cast<Eigen::Index>(seams[0].vertices_a.size() + seams[1].vertices_a.size()));
}

TEST(MultizoneSolver, RefusesBadConstraintsAndLoads) {
  const TwoCubes& t = two_cubes(4);
  MultizoneSolver solver(t.zones, t.seams);
  const int seam_vertex = t.seams[0].vertices_b[0];
  expect_msg([&] { solver.set_constraints({{}}); }, "1 constraint lists for 2 zones");
  expect_msg([&] { solver.set_constraints({{}, {seam_vertex}}); }, "is a seam vertex");
  expect_msg([&] { solver.set_constraints({{t.zones[0].model->fixed[0]}, {}}); }, "fixed by the zone's support");
  // The set in force stays after a refusal.
  const int top = t.zones[1].model->free.back();
  solver.set_constraints({{}, {top}});
  expect_msg([&] { solver.set_constraints({{}, {top, top}}); }, "listed twice");
  EXPECT_EQ(solver.constrained()[1], std::vector<int>{top});

  std::vector<ZoneLoad> loads(2);
  expect_msg([&] { solver.solve(loads); }, "zone 'cube 1' prescribed displacements has 0 columns, expected 1");
  loads[1].prescribed = Eigen::Matrix3Xd::Zero(3, 1);
  loads[1].traction_ids = {top};
  loads[1].tractions = Eigen::Matrix3Xd::Zero(3, 1);
  expect_msg([&] { solver.solve(loads); }, "is constrained");
  loads[1].traction_ids.clear();
  loads[1].tractions.resize(3, 0);
  loads[1].prescribed(0, 0) = std::nan("");
  expect_msg([&] { solver.solve(loads); }, "is not finite");

  // Many loads at once: the sizes, the load and the points are checked.
  const int free0 = t.zones[0].model->free.front(), fixed0 = t.zones[0].model->fixed.front();
  const Eigen::Matrix3Xd f = Eigen::Matrix3Xd::Ones(3, 1);
  expect_msg([&] { solver.responses({0, 1}, {free0}, f, {}); }, "2 load zones and 1 load vertices for 1 forces");
  expect_msg([&] { solver.responses({0}, {fixed0}, f, {}); }, "fixed");
  expect_msg([&] { solver.responses({0}, {free0}, f, {{0, free0, true}}); }, "a force is asked at free vertex");
  expect_msg([&] { solver.responses({0}, {free0}, f, {{2, 0, false}}); }, "is not on an elastic zone");
}

}  // namespace
}  // namespace deformable_gf::test
