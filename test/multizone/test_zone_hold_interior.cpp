// Zones precomputed with the support's volume held (precompute_zones with
// FemOptions::hold_interior, gf_zones --hold-interior): a bar held on its end block
// x <= s/2, cut at 0.9 s with a held seam. The zone on the block holds its tetrahedral
// nodes inside it, their reactions carried by its support vertices, not by its seam.
// Checked against a direct solve of that zone's stiffness with the held nodes (found here
// from the node positions) eliminated, by the stiffer bar, and by the warning for a
// region that holds no node.
#include <gtest/gtest.h>

#include <Eigen/SparseCholesky>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "../core/tool_run.h"
#include "cut_bar.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/multizone/multizone_solver.h"
#include "deformable_gf/multizone/zone_file.h"
#include "union_solve.h"

namespace deformable_gf::test {
namespace {

namespace fs = std::filesystem;

constexpr double kBlock = 0.01;  // [m] the support: the end block x <= kBlock = s/2

struct HeldBlockBar {
  ZoneCut cut = cut_by_planes(bar_surface(5), {cut_plane_at(kCutX)});
  RegionVolume volume;
  ZoneProblems problems;
  std::vector<Zone> zones;
  std::vector<FemSetup> setups;
  std::vector<FemReport> reports;
  HeldBlockBar(bool hold, double block) : volume(below_plane_volume(Eigen::Vector3d::UnitX(), block)) {
    problems = zone_problems(cut, select_below_plane(cut.surface, Eigen::Vector3d::UnitX(), block), SeamKind::Held);
    FemOptions opt;
    opt.element = ElementOrder::Linear;  // the direct solves hold the block's linear-tet nodes
    opt.precision = GFPrecision::Float64;
    if (hold) opt.hold_interior = volume;
    zones = precompute_zones(cut, problems, SeamKind::Held, kNu, opt, {}, &setups, &reports);
    for (Zone& z : zones) z.shear_modulus_pa = kG;
  }
};

const HeldBlockBar& held_block(bool hold) {
  static const HeldBlockBar with(true, kBlock), without(false, kBlock);
  return hold ? with : without;
}

// Interior (non-surface) nodes of a zone's volume mesh inside x <= x0 [m].
std::vector<int> interior_nodes_below(const FemSetup& s, double x0) {
  std::vector<int> out;
  for (Eigen::Index a = s.tets.num_surface_nodes; a < s.tets.nodes.cols(); ++a)
    if (s.length_scale_m * s.tets.nodes(0, a) <= x0) out.push_back(static_cast<int>(a));
  return out;
}

// The free vertex of model `m` nearest to `x` [unit coordinates].
int free_nearest(const GFModel& m, const Eigen::Vector3d& x) {
  int best = 0;
  for (size_t i = 1; i < m.free.size(); ++i)
    if ((m.mesh.vertices.col(m.free[i]) - x).norm() < (m.mesh.vertices.col(m.free[best]) - x).norm())
      best = static_cast<int>(i);
  return best;
}

// Worst relative differences, over loads at a few free vertices, of the GF columns (free
// rows) and of the seam vertices' support tractions from a direct solve of zone 0's
// stiffness with its fixed vertices and `interior` nodes held.
std::pair<double, double> direct_solve_difference(const GFModel& m, const FemSetup& s, const std::vector<int>& interior,
                                                  const std::vector<int>& support) {
  const Eigen::Index N = s.tets.nodes.cols();
  std::vector<char> held(N, 0);
  for (int v : m.fixed) held[v] = 1;
  for (int a : interior) held[a] = 1;
  std::vector<int> free_of(3 * N, -1);
  int nf = 0;
  for (Eigen::Index q = 0; q < 3 * N; ++q)
    if (!held[q / 3]) free_of[q] = nf++;
  std::vector<Eigen::Triplet<double>> t;
  for (int c = 0; c < s.K.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(s.K, c); it; ++it)
      if (free_of[it.row()] >= 0 && free_of[it.col()] >= 0) t.emplace_back(free_of[it.row()], free_of[it.col()], it.value());
  Eigen::SparseMatrix<double> Kff(nf, nf);
  Kff.setFromTriplets(t.begin(), t.end());
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Kff);
  EXPECT_EQ(ldlt.info(), Eigen::Success);
  const Eigen::MatrixXd xi = m.xi_pp.to_double(), up = m.xi_up.to_double();
  const double L = s.length_scale_m;
  double worst_gf = 0, worst_seam = 0;
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(0.8, 0.5, 0.0), Eigen::Vector3d(0.6, 0.5, 1.0)})
    for (int k = 0; k < 3; ++k) {
      const int j = free_nearest(m, x * kSide / L);
      Eigen::VectorXd f = Eigen::VectorXd::Zero(nf);
      f(free_of[3 * m.free[j] + k]) = m.areas(m.free[j]);  // linear tets: the lumped hat load
      const Eigen::VectorXd uf = ldlt.solve(f);
      Eigen::VectorXd u = Eigen::VectorXd::Zero(3 * N);
      for (Eigen::Index q = 0; q < 3 * N; ++q)
        if (free_of[q] >= 0) u(q) = uf(free_of[q]);
      const Eigen::VectorXd r = s.K * u;  // nodal reactions at the held nodes (no load there)
      double gf = 0, gf_scale = 0, seam = 0, seam_scale = 0;
      for (size_t i = 0; i < m.free.size(); ++i)
        for (int d = 0; d < 3; ++d) {
          gf = std::max(gf, std::abs(xi(3 * i + d, 3 * j + k) - u(3 * m.free[i] + d)));
          gf_scale = std::max(gf_scale, std::abs(u(3 * m.free[i] + d)));
        }
      for (size_t i = 0; i < m.fixed.size(); ++i) {
        const int v = m.fixed[i];
        for (int d = 0; d < 3; ++d) seam_scale = std::max(seam_scale, std::abs(up(3 * i + d, 3 * j + k)));
        if (std::binary_search(support.begin(), support.end(), v)) continue;  // the seam's vertices only
        for (int d = 0; d < 3; ++d) seam = std::max(seam, std::abs(up(3 * i + d, 3 * j + k) - r(3 * v + d) / m.areas(v)));
      }
      worst_gf = std::max(worst_gf, gf / gf_scale);
      worst_seam = std::max(worst_seam, seam / seam_scale);
    }
  return {worst_gf, worst_seam};
}

TEST(ZoneHoldInterior, TheSupportedZoneEqualsADirectSolveWithItsBlockHeld) {
  const HeldBlockBar& b = held_block(true);
  ASSERT_EQ(b.zones.size(), 2u);
  ASSERT_FALSE(b.problems.support[0].empty());
  ASSERT_TRUE(b.problems.support[1].empty());  // the far zone hangs on the seam
  const std::vector<int> interior = interior_nodes_below(b.setups[0], kBlock);
  ASSERT_GT(interior.size(), 0u) << "TetGen put no interior node into the held block";
  EXPECT_EQ(b.reports[0].held_interior_nodes, static_cast<int>(interior.size()));
  EXPECT_TRUE(b.reports[0].warnings.empty());
  EXPECT_EQ(b.reports[1].held_interior_nodes, 0);  // no support of its own: nothing held inside
  EXPECT_TRUE(b.reports[1].warnings.empty());
  EXPECT_NE(b.zones[0].model->provenance.details.find(held_interior_details(b.volume)), std::string::npos);

  const auto [gf, seam] = direct_solve_difference(*b.zones[0].model, b.setups[0], interior, b.problems.support[0]);
  EXPECT_LT(gf, 1e-9);
  EXPECT_LT(seam, 1e-9);  // the seam carries only its own reactions

  // The control: the same zone with the block's reactions spread over all its fixed
  // vertices, the seam's among them, puts support reactions on the seam.
  FemOptions opt;
  opt.element = ElementOrder::Linear;  // the direct solves hold the block's linear-tet nodes
  opt.precision = GFPrecision::Float64;
  opt.fixed_columns = true;
  opt.hold_interior = b.volume;
  FemSetup setup;
  const GFModel all = precompute_fem(b.cut.zones[0], b.problems.fixed[0], kNu, opt, nullptr, &setup);
  const auto [gf_all, seam_all] = direct_solve_difference(all, setup, interior, b.problems.support[0]);
  EXPECT_LT(gf_all, 1e-9);  // the same held nodes
  EXPECT_GT(seam_all, 1e-3);
}

TEST(ZoneHoldInterior, TheBarIsStifferWithItsBlockHeld) {
  const HeldBlockBar &with = held_block(true), &without = held_block(false);
  ASSERT_EQ(with.setups[0].tets.tets.cols(), without.setups[0].tets.tets.cols());  // the same volume meshes
  EXPECT_EQ(without.reports[0].held_interior_nodes, 0);
  // just beyond the block: the compliance of each direction
  const GFModel &a = *with.zones[0].model, &b = *without.zones[0].model;
  const int j = free_nearest(a, Eigen::Vector3d(0.6, 0.5, 0.0) * kSide / with.setups[0].length_scale_m);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(a.xi_pp.to_double()(3 * j + k, 3 * j + k), 0.99 * b.xi_pp.to_double()(3 * j + k, 3 * j + k));
    EXPECT_GT(a.xi_pp.to_double()(3 * j + k, 3 * j + k), 0);
  }
  // the bonded bar under a load on its far end: it moves less
  std::vector<int> far;
  for (int v : vertices_at_x(with.cut.zones[1], 2 * kSide)) far.push_back(v);
  const std::vector<ZoneLoad> loads = {ZoneLoad{}, uniform_traction(far, {300, 200, -1000})};
  const MultizoneSolution sa = MultizoneSolver(with.zones, with.problems.seams).solve(loads);
  const MultizoneSolution sb = MultizoneSolver(without.zones, without.problems.seams).solve(loads);
  EXPECT_LT(max_norm(sa.zones[1].displacements), 0.99 * max_norm(sb.zones[1].displacements));
}

TEST(ZoneHoldInterior, ARegionThatHoldsNoNodeWarns) {
  const HeldBlockBar b(true, 1e-9);  // the end face x = 0 alone
  ASSERT_TRUE(interior_nodes_below(b.setups[0], 1e-9).empty());
  EXPECT_EQ(b.reports[0].held_interior_nodes, 0);
  ASSERT_EQ(b.reports[0].warnings.size(), 1u);
  EXPECT_EQ(b.reports[0].warnings[0], held_interior_warning(b.volume, 0));
  EXPECT_NE(b.reports[0].warnings[0].find(b.volume.describe()), std::string::npos);
  EXPECT_NE(b.reports[0].warnings[0].find("only its surface vertices are held"), std::string::npos);
  EXPECT_TRUE(b.reports[1].warnings.empty());
}

// gf_zones --hold-interior: the library's zones, the one on the block recording its
// volume, the hanging one not, and no warning; a thin region is warned about; --fix-vertices has no volume.
TEST(ZoneHoldInterior, TheToolHoldsTheInterior) {
  const fs::path dir = fs::temp_directory_path() / ("dgf_gf_zones_hold_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string off = (dir / "bar.off").string();
  write_off(off, bar_surface(5));
  char plane[64];  // kCutX to the last digit: the cap's triangulation changes with the last bit
  std::snprintf(plane, sizeof(plane), "%.17g,0,0,1,0,0", kCutX);
  const std::string common = std::string(DGF_GF_ZONES) + " --mesh " + off +
                             " --quiet --poisson 0.3 --element linear --precision float64 --shear-modulus 1e4 --seam held --plane " +
                             plane + " --hold-interior ";
  const ToolRun r = run(common + "--fix-below 1,0,0,0.01 --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
  const ZoneFile f = read_zone_file((dir / "out" / "zones.yaml").string());
  ASSERT_EQ(f.zones.size(), 2u);
  EXPECT_NE(f.zones[0].model->provenance.details.find(held_interior_details(held_block(true).volume)), std::string::npos);
  EXPECT_EQ(f.zones[1].model->provenance.details.find("interior nodes held"), std::string::npos);
  const Eigen::MatrixXd lib = held_block(true).zones[0].model->xi_pp.to_double();
  EXPECT_LT((f.zones[0].model->xi_pp.to_double() - lib).cwiseAbs().maxCoeff(), 1e-12 * lib.cwiseAbs().maxCoeff());

  const ToolRun thin = run(common + "--fix-below 1,0,0,1e-9 --out " + (dir / "thin").string());
  EXPECT_EQ(thin.status, 0) << thin.output;
  EXPECT_NE(thin.output.find("warning: zone0: no tetrahedral node lies inside the held region"), std::string::npos)
      << thin.output;
  EXPECT_NE(thin.output.find("only its surface vertices are held"), std::string::npos) << thin.output;

  std::ofstream(dir / "ids.txt") << "0 1 2 3\n";
  const ToolRun ids = run(common + "--fix-vertices " + (dir / "ids.txt").string() + " --out " + (dir / "ids").string());
  EXPECT_EQ(ids.status, 1) << ids.output;
  EXPECT_NE(ids.output.find("--fix-vertices lists surface vertices only"), std::string::npos) << ids.output;
  EXPECT_FALSE(fs::exists(dir / "ids" / "zones.yaml"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace deformable_gf::test
