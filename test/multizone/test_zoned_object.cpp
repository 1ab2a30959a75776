// A zone file as the Simulation's object (simulation/zoned_object.h): the seam wrench of a
// press against the multizone solver's own constrained solve, and a sphere tool pressing
// two bonded cubes through the Simulation: physics of the force and of the seam; with FEM
// and with BEM zones. Then what the node relies on: the zones' frames read through a
// lookup, and the seams' and carriers' names and wrenches in one order.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "cubes.h"
#include "deformable_gf/precompute/bem_precompute.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/simulation/zoned_object.h"

namespace deformable_gf::test {
namespace {

namespace fs = std::filesystem;

// The two cubes written as a zone file (models beside it, explicit seam pairs): the FEM
// models of cubes.h, or with `bem` each cube by the BEM (the node's other precompute);
// each zone riding on its frame of `frames`.
std::string two_cube_zone_file(bool bem, const std::vector<std::string>& frames = {"", ""}) {
  const fs::path dir = fs::temp_directory_path() / ("dgf_zoned_" + std::to_string(::getpid()) + (bem ? "_bem" : ""));
  const std::string path = (dir / ("zones_" + frames[0] + "_" + frames[1] + ".yaml")).string();
  if (fs::exists(path)) return path;
  const TwoCubes& t = two_cubes(4);
  std::vector<Zone> zones = t.zones;
  std::vector<Seam> seams = t.seams;
  if (bem) {
    BemOptions opt;
    opt.precision = GFPrecision::Float64;
    for (int k = 0; k < 2; ++k) {
      const TriangleMesh surface = cube_at(k * kSide, 4);
      zones[k].model = std::make_shared<GFModel>(precompute_bem(surface, bottom_vertices(surface), kNu, opt));
    }
    seams = {find_seam(zones, 0, 1, 1e-9)};
  }
  fs::create_directories(dir);
  std::vector<ZoneFileEntry> entries(2);
  for (int k = 0; k < 2; ++k) {
    entries[k].name = "cube" + std::to_string(k);
    entries[k].model = "cube" + std::to_string(k) + ".h5";
    entries[k].frame = frames[k];
    entries[k].shear_modulus_pa = kG;
    save_model(*zones[k].model, (dir / entries[k].model).string());
  }
  write_zone_file(path, entries, seams);
  return path;
}

std::string value(const Diagnostics& d, const std::string& key) {
  for (const auto& [k, v] : d.values)
    if (k == key) return v;
  return "(missing)";
}

class ZonedObjectOf : public ::testing::TestWithParam<bool> {};  // BEM zones?

// Union vertices on the top face (z = s) within `half` of (cx, s/2) in x and y.
std::vector<int> top(const UnionModel& u, double cx, double half) {
  const GFModel& m = *u.model;
  std::vector<int> out;
  for (int i : m.free) {
    const Eigen::Vector3d x = m.length_scale_m * m.mesh.vertices.col(i);
    if (std::abs(x.z() - kSide) < 1e-9 && std::abs(x.x() - cx) <= half + 1e-9 && std::abs(x.y() - 0.5 * kSide) <= half + 1e-9)
      out.push_back(i);
  }
  return out;
}

TEST_P(ZonedObjectOf, SeamWrenchEqualsTheMultizoneConstrainedSolve) {
  const bool bem = GetParam();
  ZonedObject obj(two_cube_zone_file(bem), 0);
  EXPECT_THROW(obj.make_union(kG), std::logic_error);
  EXPECT_THROW(obj.set_frame_poses({Eigen::Isometry3d::Identity()}), std::invalid_argument);
  EXPECT_TRUE(obj.set_frame_poses(std::vector<Eigen::Isometry3d>(2, Eigen::Isometry3d::Identity())));
  EXPECT_FALSE(obj.set_frame_poses(std::vector<Eigen::Isometry3d>(2, Eigen::Isometry3d::Identity())));
  const std::shared_ptr<const UnionModel> u = obj.make_union(kG);
  // A press on zone 1 only, off the seam.
  const std::vector<int> S = top(*u, 1.5 * kSide, 0.25 * kSide);
  ASSERT_EQ(S.size(), 9u);
  const Eigen::Matrix3Xd U = Eigen::Vector3d(0, 0, -1e-4).replicate(1, S.size());
  CapacitanceSolver cma(u->model, kG);
  cma.set_constraints(S);
  const ContactSolution sol = cma.solve(U);
  const ZonedObject::Wrenches all = obj.wrenches(*u, sol);
  const std::vector<SeamWrench>& w = all.seams;
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].zone_a, 0);
  EXPECT_EQ(w[0].zone_b, 1);

  MultizoneSolver direct = obj.solver();
  std::vector<int> S1;
  for (int i : S) S1.push_back(u->sources[i][0].second);
  direct.set_constraints({{}, S1});
  std::vector<ZoneLoad> loads(2);
  loads[1].prescribed = U;
  const MultizoneSolution ref = direct.solve(loads);
  const Eigen::Vector3d f = ref.seam_forces[0].rowwise().sum();
  EXPECT_LT((w[0].wrench.force - f).norm(), 1e-9 * f.norm());
  // Pressed down on zone 1, the seam holds zone 1 up (zone 0's support shares the load)...
  EXPECT_GT(w[0].wrench.force.z(), 0.05 * sol.force.norm());
  // ...and zone 1 is in balance: its support, the seam, the press.
  // (BEM reactions balance the loads only to its discretisation error: measured 1.0 % of
  // the press here, bounded at 3 %; the FEM's balance to round-off.)
  const double balance = bem ? 0.03 : 1e-9;
  const Eigen::Vector3d support1 = ref.zones[1].support_forces.rowwise().sum();
  EXPECT_LT((support1 + w[0].wrench.force + sol.force).norm(), balance * sol.force.norm());
  // What each zone's support receives, against the direct solve; together, the press.
  ASSERT_EQ(all.zones.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d f = -ref.zones[k].support_forces.rowwise().sum();
    EXPECT_LT((all.zones[k].force - f).norm(), 1e-9 * sol.force.norm()) << "zone " << k;
  }
  EXPECT_LT((all.zones[0].force + all.zones[1].force - sol.force).norm(), balance * sol.force.norm());
  EXPECT_GT(all.zones[0].force.norm(), 0.05 * sol.force.norm());  // the untouched zone's support shares it
  // Torque of zone 1's support reaction about its origin, from the direct solve's forces.
  Eigen::Vector3d tq = Eigen::Vector3d::Zero();
  const GFModel& m1 = *obj.solver().zones()[1].model;
  for (size_t i = 0; i < m1.fixed.size(); ++i)
    tq += (m1.length_scale_m * m1.mesh.vertices.col(m1.fixed[i])).cross(Eigen::Vector3d(-ref.zones[1].support_forces.col(i)));
  EXPECT_LT((all.zones[1].torque - tq).norm(), 1e-9 * sol.force.norm() * kSide);
}

// A sphere pressed ever deeper across the seam through the Simulation on the union: the
// object pushes the tool out (+z), more with depth, and the seam carries a growing share.
TEST_P(ZonedObjectOf, SpherePressedAcrossTheSeamThroughTheSimulation) {
  ZonedObject obj(two_cube_zone_file(GetParam()), 0);
  obj.set_frame_poses(std::vector<Eigen::Isometry3d>(2, Eigen::Isometry3d::Identity()));
  SimulationConfig config;
  config.shear_modulus = kG;
  SimulationTool tool;
  tool.name = "ball";
  tool.parts.push_back({RigidTool::sphere(0.006), Eigen::Isometry3d::Identity(), "ball"});
  config.tools = {tool};
  Simulation sim(config);
  const std::shared_ptr<const UnionModel> u = obj.make_union(config.shear_modulus);
  sim.load_model(u->model, "zones.yaml");
  double last = 0, last_seam = -1;
  for (int i = 1; i <= 4; ++i) {
    const double depth = 2e-4 * i;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translation() << kSide + 0.001, 0.5 * kSide, kSide + 0.006 - depth;  // centred near the seam
    sim.set_tool_pose(0, pose, i);
    const StepResult r = sim.step(i);
    ASSERT_TRUE(r.solved);
    const Eigen::Vector3d f = r.tool_force_object[0];
    EXPECT_GT(f.z(), 0) << "depth " << depth;                    // pushes the tool out
    EXPECT_LT(f.head<2>().norm(), 0.2 * f.z()) << "depth " << depth;  // mostly normal
    EXPECT_GT(f.z(), last) << "depth " << depth;                 // stiffer with depth
    last = f.z();
    const std::vector<SeamWrench> w = obj.wrenches(*u, sim.solution()).seams;
    EXPECT_LT(w[0].wrench.force.norm(), f.norm()) << "the seam carries part of the press";
    EXPECT_GT(std::abs(w[0].wrench.force.z()), last_seam);
    last_seam = std::abs(w[0].wrench.force.z());
  }
}

INSTANTIATE_TEST_SUITE_P(FemAndBem, ZonedObjectOf, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "bem" : "fem"; });

// The zones' frames read through a lookup (a transform tree): only the frames outside the
// object frame are asked for; a frame without a pose is counted and changes nothing.
TEST(ZonedObject, FramePosesComeFromALookupAndAMissingOneChangesNothing) {
  ZonedObject obj(two_cube_zone_file(false, {"object", "link1"}), 0);
  EXPECT_EQ(obj.frames_to_look_up("object"), std::vector<std::string>{"link1"});
  EXPECT_EQ(obj.frames_to_look_up("world"), (std::vector<std::string>{"object", "link1"}));
  SimulationConfig config;
  config.shear_modulus = kG;
  Simulation sim(config);
  std::vector<std::string> asked;
  bool known = false;
  const ZonedObject::FrameLookup lookup = [&](const std::string& frame) -> std::optional<Eigen::Isometry3d> {
    asked.push_back(frame);
    if (!known) return std::nullopt;
    return Eigen::Isometry3d::Identity();
  };
  EXPECT_FALSE(obj.update(sim, "object", lookup, "zones.yaml"));
  EXPECT_EQ(asked, std::vector<std::string>{"link1"});
  EXPECT_FALSE(obj.bonded());
  EXPECT_FALSE(sim.has_model());
  Diagnostics d;
  obj.diagnostics(d);
  EXPECT_EQ(value(d, "zone frame lookups failed"), "1");
  ASSERT_FALSE(d.problems.empty());
  EXPECT_EQ(d.problems.front(), "the zones are not bonded: their frames have no transform yet");

  known = true;
  EXPECT_TRUE(obj.update(sim, "object", lookup, "zones.yaml"));
  ASSERT_TRUE(obj.current());
  EXPECT_TRUE(sim.has_model());
  EXPECT_EQ(sim.model().num_vertices(), obj.current()->model->num_vertices());
  EXPECT_EQ(sim.model_path(), "zones.yaml");
  EXPECT_FALSE(obj.update(sim, "object", lookup, "zones.yaml"));  // nothing moved: the same union
  EXPECT_EQ(obj.unions_made(), 1);
  known = false;
  const std::shared_ptr<const UnionModel> u = obj.current();
  EXPECT_FALSE(obj.update(sim, "object", lookup, "zones.yaml"));
  EXPECT_EQ(obj.current(), u);  // the last union stays
  d = Diagnostics();
  obj.diagnostics(d);
  EXPECT_EQ(value(d, "zone frame lookups failed"), "2");
  EXPECT_TRUE(d.problems.empty());
}

// What the node publishes per seam and per zone carrier: names in topic order, and the
// wrenches in the same order, seams' then zones'.
TEST(ZonedObject, CarrierNamesAndWrenchesComeInOneOrder) {
  ZonedObject obj(two_cube_zone_file(false), 0);
  const auto all = [](const std::string&) { return true; };
  const auto no_ones = [](const std::string& name) { return name.find('1') == std::string::npos; };
  EXPECT_EQ(obj.carrier_names(all), (std::vector<std::string>{"seam/cube0_cube1", "zone/cube0", "zone/cube1"}));
  EXPECT_EQ(obj.carrier_names(no_ones), (std::vector<std::string>{"seam/0", "zone/cube0", "zone/1"}));

  SimulationConfig config;
  config.shear_modulus = kG;
  Simulation sim(config);
  EXPECT_THROW(obj.carrier_wrenches(sim.solution()), std::logic_error);  // no union yet
  ASSERT_TRUE(obj.update(sim, std::vector<Eigen::Isometry3d>(2, Eigen::Isometry3d::Identity()), "zones.yaml"));
  const std::vector<int> S = top(*obj.current(), 1.5 * kSide, 0.25 * kSide);  // a press on zone 1, off the seam
  sim.set_prescribed_contacts(S, Eigen::Vector3d(0, 0, -1e-4).replicate(1, S.size()));
  const ContactSolution& sol = sim.solution();
  const std::vector<Wrench> w = obj.carrier_wrenches(sol);
  const ZonedObject::Wrenches parts = obj.wrenches(*obj.current(), sol);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].force, parts.seams[0].wrench.force);
  EXPECT_EQ(w[0].torque, parts.seams[0].wrench.torque);
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(w[1 + k].force, parts.zones[k].force) << "zone " << k;
    EXPECT_EQ(w[1 + k].torque, parts.zones[k].torque) << "zone " << k;
  }
  // the two zones' supports take the press between them
  EXPECT_LT((w[1].force + w[2].force - sol.force).norm(), 1e-9 * sol.force.norm());
}

}  // namespace
}  // namespace deformable_gf::test
