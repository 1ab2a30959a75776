// FemOptions::hold_interior / gf_precompute --hold-interior: the tetrahedral nodes inside
// the held region's volume are held too. Checked against a direct solve of the same
// stiffness with those nodes eliminated (the held set found here from the node
// positions), by force and moment balance of the support reactions, by the stiffer
// base, by rigid support motions through the fixed-vertex columns, and through the tool
// (refusal without a volume, no resume or merge across the option).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <filesystem>
#include <fstream>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "fixtures.h"
#include "tool_run.h"

using namespace deformable_gf;
namespace fs = std::filesystem;

namespace {

constexpr double kBase = 0.3;  // the held slab z <= kBase of the unit cube

struct HeldCube {
  TriangleMesh surface = box_surface(Eigen::Vector3d::Ones(), Eigen::Vector3i(4, 4, 4));
  std::vector<int> fixed = select_below_plane(surface, Eigen::Vector3d::UnitZ(), kBase);
  GFModel model;
  FemSetup setup;
  FemReport report;
  HeldCube(bool hold, ElementOrder element = ElementOrder::Linear) {
    FemOptions opt;
    opt.precision = GFPrecision::Float64;
    opt.element = element;
    opt.fixed_columns = true;
    if (hold) opt.hold_interior = below_plane_volume(Eigen::Vector3d::UnitZ(), kBase);
    model = precompute_fem(surface, fixed, 0.3, opt, &report, &setup);
  }
};

const HeldCube& held_cube() {
  static const HeldCube c(true);
  return c;
}

// the free vertex nearest to (0, 0.5, z): on the x = 0 side
int side_vertex(const GFModel& m, double z) {
  int best = -1;
  double d = 1e30;
  for (size_t i = 0; i < m.free.size(); ++i) {
    const double e = (m.mesh.vertices.col(m.free[i]) - Eigen::Vector3d(0, 0.5, z)).norm();
    if (e < d) d = e, best = static_cast<int>(i);
  }
  return best;
}

}  // namespace

TEST(FemHoldInterior, ColumnsEqualADirectSolveWithTheInteriorNodesHeld) {
  const HeldCube& c = held_cube();
  const GFModel& m = c.model;
  const TetMesh& tm = c.setup.tets;
  ASSERT_EQ(m.length_scale_m, 1.0);  // unit cube: unit coordinates are metres
  // the held nodes, found from the positions: the fixed vertices and every other node in the slab
  std::vector<char> held(tm.nodes.cols(), 0);
  for (int v : m.fixed) held[v] = 1;
  int interior = 0;
  for (Eigen::Index a = tm.num_surface_nodes; a < tm.nodes.cols(); ++a)
    if (tm.nodes(2, a) <= kBase) held[a] = 1, ++interior;
  ASSERT_GT(interior, 0) << "TetGen put no interior node into the held slab";
  EXPECT_EQ(c.report.held_interior_nodes, interior);
  // K_ff with the held DOFs eliminated (zero displacement there), factorised afresh
  std::vector<int> free_of(3 * tm.nodes.cols(), -1);
  int nf = 0;
  for (Eigen::Index q = 0; q < 3 * tm.nodes.cols(); ++q)
    if (!held[q / 3]) free_of[q] = nf++;
  std::vector<Eigen::Triplet<double>> t;
  for (int col = 0; col < c.setup.K.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(c.setup.K, col); it; ++it)
      if (free_of[it.row()] >= 0 && free_of[it.col()] >= 0) t.emplace_back(free_of[it.row()], free_of[it.col()], it.value());
  Eigen::SparseMatrix<double> Kff(nf, nf);
  Kff.setFromTriplets(t.begin(), t.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Kff);
  ASSERT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::MatrixXd xi = m.xi_pp.to_double();
  for (const double z : {0.5, 1.0})
    for (int k = 0; k < 3; ++k) {
      const int j = side_vertex(m, z);
      Eigen::VectorXd f = Eigen::VectorXd::Zero(nf);
      f(free_of[3 * m.free[j] + k]) = m.areas(m.free[j]);  // linear tets: the lumped hat load
      const Eigen::VectorXd u = ldlt.solve(f);
      double worst = 0, scale = 0;
      for (size_t i = 0; i < m.free.size(); ++i)
        for (int d = 0; d < 3; ++d) {
          const double ui = u(free_of[3 * m.free[i] + d]);
          worst = std::max(worst, std::abs(xi(3 * i + d, 3 * j + k) - ui));
          scale = std::max(scale, std::abs(ui));
        }
      EXPECT_LT(worst, 1e-10 * scale) << "column of free vertex " << j << ", direction " << k;
    }
}

TEST(FemHoldInterior, SupportReactionsBalanceForceAndMoment) {
  const GFModel& m = held_cube().model;
  EXPECT_LT(test::worst_support_imbalance(m), 1e-9);
  // moment about the origin: the reactions at the fixed vertices and the unit load a_j e_k at x_j
  const Eigen::MatrixXd up = m.xi_up.to_double();
  double worst = 0;
  for (Eigen::Index col = 0; col < up.cols(); ++col) {
    const int j = m.free[col / 3];
    Eigen::Vector3d load = Eigen::Vector3d::Zero();
    load(col % 3) = m.areas(j);
    Eigen::Vector3d moment = m.mesh.vertices.col(j).cross(load);
    for (size_t i = 0; i < m.fixed.size(); ++i)
      moment += m.mesh.vertices.col(m.fixed[i]).cross(m.areas(m.fixed[i]) * Eigen::Vector3d(up.col(col).segment<3>(3 * i)));
    worst = std::max(worst, moment.norm() / m.areas(j));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(FemHoldInterior, TheHeldBaseIsStifferThanItsSurface) {
  const HeldCube& with = held_cube();
  const HeldCube without(false);
  ASSERT_EQ(without.setup.tets.tets.cols(), with.setup.tets.tets.cols());  // the same volume mesh
  EXPECT_EQ(without.report.held_interior_nodes, 0);
  const int j = side_vertex(with.model, 0.5);  // just above the slab
  for (int k = 0; k < 3; ++k) {
    const double a = with.model.xi_pp.to_double()(3 * j + k, 3 * j + k),
                 b = without.model.xi_pp.to_double()(3 * j + k, 3 * j + k);
    EXPECT_LT(a, 0.99 * b) << "direction " << k;
    EXPECT_GT(a, 0);
  }
}

TEST(FemHoldInterior, RigidSupportMotionsMoveTheObjectRigidly) {
  // the held interior nodes follow the fixed vertices affinely: a rigid support motion
  // moves every free vertex with it and needs no support force
  const GFModel& m = held_cube().model;
  const Eigen::MatrixXd pu = m.xi_pu.to_double(), uu = m.xi_uu.to_double();
  const Eigen::Vector3d omega(0.3, -0.2, 0.5), shift(0.1, 0.2, -0.4);
  Eigen::VectorXd uf(3 * m.fixed.size());
  for (size_t i = 0; i < m.fixed.size(); ++i) uf.segment<3>(3 * i) = shift + omega.cross(Eigen::Vector3d(m.mesh.vertices.col(m.fixed[i])));
  const Eigen::VectorXd u = pu * uf, p = uu * uf;
  for (size_t i = 0; i < m.free.size(); ++i)
    EXPECT_LT((u.segment<3>(3 * i) - shift - omega.cross(Eigen::Vector3d(m.mesh.vertices.col(m.free[i])))).norm(), 1e-9);
  EXPECT_LT(p.cwiseAbs().maxCoeff(), 1e-8 * uu.cwiseAbs().maxCoeff());
}

TEST(FemHoldInterior, QuadraticTetsBalanceTheirReactions) {
  const HeldCube q(true, ElementOrder::Quadratic);
  EXPECT_GT(q.report.held_interior_nodes, 0);
  EXPECT_LT(test::worst_support_imbalance(q.model), 1e-9);
  const HeldCube without(false, ElementOrder::Quadratic);
  const int j = side_vertex(q.model, 0.5);
  EXPECT_LT(q.model.xi_pp.to_double()(3 * j, 3 * j), 0.99 * without.model.xi_pp.to_double()(3 * j, 3 * j));
}

TEST(FemHoldInterior, AVolumeThatHoldsNoNodeIsWarnedAbout) {
  const RegionVolume thin = below_plane_volume(Eigen::Vector3d::UnitZ(), 1e-9), slab = below_plane_volume(Eigen::Vector3d::UnitZ(), kBase);
  const std::string w = held_interior_warning(thin, 0);
  EXPECT_NE(w.find(thin.describe()), std::string::npos) << w;
  EXPECT_NE(w.find("only its surface vertices are held"), std::string::npos) << w;
  EXPECT_EQ(held_interior_warning(thin, 1), "");
  // the bottom face of the cube: no interior node at z <= 1e-9 (counted from the nodes)
  const TriangleMesh surface = box_surface(Eigen::Vector3d::Ones(), Eigen::Vector3i(4, 4, 4));
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // quadratic tets have midside nodes on the bottom face itself
  opt.hold_interior = thin;
  FemReport report;
  FemSetup setup;
  precompute_fem(surface, select_below_plane(surface, Eigen::Vector3d::UnitZ(), 1e-9), 0.3, opt, &report, &setup);
  int inside = 0;
  for (Eigen::Index a = setup.tets.num_surface_nodes; a < setup.tets.nodes.cols(); ++a) inside += setup.tets.nodes(2, a) <= 1e-9;
  ASSERT_EQ(inside, 0);
  EXPECT_EQ(report.held_interior_nodes, 0);
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_EQ(report.warnings[0], held_interior_warning(thin, 0));
  // a volume that holds nodes: no warning
  EXPECT_GT(held_cube().report.held_interior_nodes, 0);
  EXPECT_TRUE(held_cube().report.warnings.empty());
  EXPECT_EQ(held_interior_warning(slab, held_cube().report.held_interior_nodes), "");
}

TEST(FemHoldInterior, TheSpreadVerticesMustBeFixed) {
  const HeldCube& c = held_cube();
  FemOptions opt;
  opt.hold_interior = below_plane_volume(Eigen::Vector3d::UnitZ(), kBase);
  opt.hold_interior_on = {c.model.free[0]};
  try {
    precompute_fem(c.surface, c.fixed, 0.3, opt);
    FAIL() << "a free vertex to spread over was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vertex " + std::to_string(c.model.free[0]) + " is not a fixed vertex"),
              std::string::npos) << e.what();
  }
}

TEST(FemHoldInterior, TheToolRefusesAListOfVerticesAndMixingAcrossTheOption) {
  const std::string d = "/tmp/dgf_hold_interior";
  fs::remove_all(d);
  fs::create_directories(d);
  const std::string pre = std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --quiet";
  {
    std::ofstream(d + "/ids.txt") << "0 1 2 3 4 5\n";
    const test::ToolRun r = test::run(pre + " --fix-vertices " + d + "/ids.txt --hold-interior --output " + d + "/v.h5");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("--fix-vertices lists surface vertices only"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d + "/v.h5"));
  }
  const std::string s0 = d + "/s0.h5", s1 = d + "/s1.h5";
  const test::ToolRun a = test::run(pre + " --hold-interior --shard 0/2 --output " + s0);
  ASSERT_EQ(a.status, 0) << a.output;
  // resuming the partial shard without the option (or with it, the same problem)
  const test::ToolRun b = test::run(pre + " --shard 0/2 --output " + s0);
  EXPECT_EQ(b.status, 1) << b.output;
  EXPECT_NE(b.output.find("different held interior"), std::string::npos) << b.output;
  EXPECT_EQ(test::run(pre + " --hold-interior --shard 0/2 --output " + s0).status, 0);
  // merging shards made with and without it
  ASSERT_EQ(test::run(pre + " --shard 1/2 --output " + s1).status, 0);
  const test::ToolRun m = test::run(std::string(DGF_GF_MERGE) + " " + d + "/m.h5 " + s0 + " " + s1);
  EXPECT_EQ(m.status, 1) << m.output;
  EXPECT_NE(m.output.find("different held interior"), std::string::npos) << m.output;
  EXPECT_FALSE(fs::exists(d + "/m.h5"));
  // and with it on both, the merge goes through
  const std::string s1h = d + "/s1h.h5";
  ASSERT_EQ(test::run(pre + " --hold-interior --shard 1/2 --output " + s1h).status, 0);
  const test::ToolRun ok = test::run(std::string(DGF_GF_MERGE) + " " + d + "/m.h5 " + s0 + " " + s1h);
  EXPECT_EQ(ok.status, 0) << ok.output;
  fs::remove_all(d);
}

TEST(FemHoldInterior, TheToolWarnsOfARegionThatHoldsNoNode) {
  const std::string d = "/tmp/dgf_hold_interior_thin";
  fs::remove_all(d);
  fs::create_directories(d);
  write_off(d + "/cube.off", box_surface(Eigen::Vector3d::Ones(), Eigen::Vector3i(3, 3, 3)));
  const test::ToolRun r = test::run(std::string(DGF_GF_PRECOMPUTE) + " --mesh " + d +
                                    "/cube.off --fix-below 0,0,1,1e-9 --hold-interior --quiet --output " + d + "/m.h5");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("gf_precompute: warning: no tetrahedral node lies inside the held region"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("only its surface vertices are held"), std::string::npos) << r.output;
  fs::remove_all(d);
}
