// The command-line tools end to end: exit codes and the messages users see.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/io/model_file.h"
#include "tool_run.h"

using namespace deformable_gf;

namespace {

using deformable_gf::test::run;
using deformable_gf::test::ToolRun;

}  // namespace

TEST(Tools, PrecomputeAndInfoOnAMeshFile) {
  write_mesh("/tmp/dgf_tool_nodule.ply", nodule(2).mesh);
  const ToolRun pre = run(std::string(DGF_GF_PRECOMPUTE) +
                      " --mesh /tmp/dgf_tool_nodule.ply --fix-below 0,0,1,-0.015 --poisson 0.3 "
                      "--output /tmp/dgf_tool_model.h5");
  ASSERT_EQ(pre.status, 0) << pre.output;
  EXPECT_NE(pre.output.find("GF columns ["), std::string::npos) << "no progress bar: " << pre.output;
  EXPECT_NE(pre.output.find("peak memory"), std::string::npos);
  const GFModel m = load_model("/tmp/dgf_tool_model.h5");
  EXPECT_EQ(m.num_vertices(), 66);
  EXPECT_EQ(m.poisson_ratio, 0.3);
  for (int v : m.fixed) EXPECT_LE(m.mesh.vertices(2, v) * m.length_scale_m, -0.015 + 1e-12);
  const ToolRun info = run(std::string(DGF_GF_INFO) + " /tmp/dgf_tool_model.h5");
  EXPECT_EQ(info.status, 0) << info.output;
  EXPECT_NE(info.output.find("66 ("), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("float32"), std::string::npos);
}

TEST(Tools, PrecomputeHierarchicalLevelForBothMethods) {
  for (const char* method : {"fem", "bem"}) {
    const ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --method " + method +
                          " --hierarchical-level 1 --quiet --output /tmp/dgf_tool_h1.h5");
    ASSERT_EQ(r.status, 0) << method << ": " << r.output;
    const GFModel m = load_model("/tmp/dgf_tool_h1.h5");
    EXPECT_EQ(m.provenance.method, method);
    ASSERT_FALSE(m.columns.empty());
    for (int v : m.columns) EXPECT_EQ(m.column_level[v], 1) << method << " vertex " << v;
    const ToolRun above = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --method " + method +
                              " --hierarchical-level 3 --output /tmp/dgf_tool_h1.h5");
    EXPECT_EQ(above.status, 1);
    EXPECT_NE(above.output.find("is above the model's finest level 2"), std::string::npos) << above.output;
  }
  std::remove("/tmp/dgf_tool_h1.h5");
}

TEST(Tools, BadInputGetsAClearErrorAndNonZeroExit) {
  TriangleMesh open = nodule(1).mesh;
  open.faces.conservativeResize(3, open.faces.cols() - 2);
  write_mesh("/tmp/dgf_tool_open.obj", open);
  ToolRun r = run(std::string(DGF_GF_PRECOMPUTE) + " --mesh /tmp/dgf_tool_open.obj --fix-bottom 0.2 --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("open mesh"), std::string::npos) << r.output;

  r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 1 --fix-below 0,0,1,-10 --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("selects no vertex"), std::string::npos) << r.output;

  r = run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --poisson abc --output /tmp/x.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("'abc' is not a number"), std::string::npos) << r.output;

  std::ofstream("/tmp/dgf_tool_junk.h5") << "junk";
  r = run(std::string(DGF_GF_INFO) + " /tmp/dgf_tool_junk.h5");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("not an HDF5 file"), std::string::npos) << r.output;
}

#include <sstream>

#include "deformable_gf/precompute/linear_elasticity.h"
#include "fixtures.h"

TEST(Tools, GfSolveAgreesWithTheDirectFemSolve) {
  const auto& f = test::nodule_fixture(3, GFPrecision::Float64);
  const GFModel& m = *f.model;
  save_model(m, "/tmp/dgf_solve_model.h5");
  const double G = 2e4, L = m.length_scale_m;
  std::vector<int> S;
  for (int v : m.free) if (m.mesh.vertices(2, v) > 0.4) S.push_back(v);
  const int loaded = m.free[3];
  int tri = 0;  // a triangle on the lower half, away from S and the support
  for (int t = 0; t < m.mesh.num_faces(); ++t) {
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const int v = m.mesh.faces(k, t);
      ok &= m.free_index()[v] >= 0 && m.mesh.vertices(2, v) < -0.1 && v != loaded;
    }
    if (ok) { tri = t; break; }
  }
  const Eigen::Vector3d w(0.2, 0.3, 0.5), F(0.0, 0.5, -1.0), p_applied(10.0, 0.0, -40.0);
  {
    std::ofstream y("/tmp/dgf_solve.yaml");
    y << "shear_modulus: " << G << "\ndisplacements:\n";
    for (int v : S) y << "  - {vertex: " << v << ", u: [0.0002, 0, -0.001]}\n";
    y << "tractions:\n  - {vertex: " << loaded << ", p: [" << p_applied.x() << ", 0, " << p_applied.z() << "]}\n";
    y << "point_loads:\n  - {triangle: " << tri << ", barycentric: [0.2, 0.3, 0.5], force: [0, 0.5, -1]}\n";
  }
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(m.free_index()[m.mesh.faces(k, tri)] >= 0) << "no free triangle found";
  const ToolRun r = run(std::string(DGF_GF_SOLVE) +
                        " --model /tmp/dgf_solve_model.h5 --constraints /tmp/dgf_solve.yaml --output /tmp/dgf_solve.csv");
  ASSERT_EQ(r.status, 0) << r.output;
  // independent: direct FEM solve with S in the Dirichlet set and the loads as nodal forces
  std::vector<int> dir = m.fixed;
  dir.insert(dir.end(), S.begin(), S.end());
  Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
  for (size_t i = 0; i < S.size(); ++i) vals.col(m.fixed.size() + i) = Eigen::Vector3d(0.0002, 0, -0.001) / L;
  Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, f.setup.tets.nodes.cols());
  forces.col(loaded) += m.areas(loaded) * p_applied / G;
  for (int k = 0; k < 3; ++k) forces.col(m.mesh.faces(k, tri)) += w(k) * F / (G * L * L);
  Eigen::Matrix3Xd reac;
  const Eigen::Matrix3Xd u = solve_dirichlet(f.setup.K, dir, vals, forces, &reac);
  Eigen::Vector3d force = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < S.size(); ++i) force += reac.col(m.fixed.size() + i) * G * L * L;
  // parse the CSV
  std::ifstream in("/tmp/dgf_solve.csv");
  std::string line;
  Eigen::Vector3d csv_force = Eigen::Vector3d::Zero();
  double err = 0, norm = 0;
  int rows = 0;
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    if (line.rfind("# contact_force_N", 0) == 0) {
      std::string tag;
      ls >> tag >> tag >> csv_force.x() >> csv_force.y() >> csv_force.z();
      continue;
    }
    if (line[0] == '#' || line.rfind("vertex", 0) == 0) continue;
    int v;
    std::string kind;
    double x, y, z, ux, uy, uz;
    ls >> v >> kind >> x >> y >> z >> ux >> uy >> uz;
    err += (Eigen::Vector3d(ux, uy, uz) - u.col(v) * L).squaredNorm();
    norm += (u.col(v) * L).squaredNorm();
    ++rows;
  }
  EXPECT_EQ(rows, m.num_vertices());
  EXPECT_LT(std::sqrt(err / norm), 1e-8);
  EXPECT_LT((csv_force - force).norm(), 1e-8 * force.norm());
  // HDF5 output is written too
  EXPECT_EQ(run(std::string(DGF_GF_SOLVE) + " --model /tmp/dgf_solve_model.h5 --constraints /tmp/dgf_solve.yaml "
                "--output /tmp/dgf_solve.h5").status, 0);
  // a malformed file names the entry
  std::ofstream("/tmp/dgf_solve_bad.yaml") << "shear_modulus: 1e4\ndisplacements:\n  - {vertex: 99999, u: [0, 0, 1]}\n";
  const ToolRun bad = run(std::string(DGF_GF_SOLVE) + " --model /tmp/dgf_solve_model.h5 --constraints /tmp/dgf_solve_bad.yaml --output /tmp/x.csv");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.output.find("displacements[0].vertex"), std::string::npos) << bad.output;
  std::ofstream("/tmp/dgf_solve_bad.yaml") << "shear_modulus: 1e4\ndisplacements:\n  - {vertex: " << m.fixed[0] << ", u: [0, 0, 1]}\n";
  const ToolRun fixed = run(std::string(DGF_GF_SOLVE) + " --model /tmp/dgf_solve_model.h5 --constraints /tmp/dgf_solve_bad.yaml --output /tmp/x.csv");
  EXPECT_EQ(fixed.status, 1);
  EXPECT_NE(fixed.output.find("fixed by the support"), std::string::npos) << fixed.output;
}

// The short mode of the peer-baseline benchmark runs in CI, so a broken benchmark is
// caught; its CMA-vs-FEM errors must be those of float32 GF storage, and the fair FEM
// (kept factor + Schur complement) must agree with the naive re-solve.
TEST(Tools, FemBaselineBenchmarkQuickMode) {
  const ToolRun b = run(std::string(DGF_BENCH_FEM_BASELINE) + " --quick");
  ASSERT_EQ(b.status, 0) << b.output;
  const size_t row = b.output.find("| nodule L3 | 258 | dense |");
  ASSERT_NE(row, std::string::npos) << b.output;
  const std::string line = b.output.substr(row, b.output.find('\n', row) - row);
  std::vector<std::string> cells;
  for (size_t a = 1, e; (e = line.find('|', a)) != std::string::npos; a = e + 1) cells.push_back(line.substr(a, e - a));
  ASSERT_GE(cells.size(), 13u) << line;
  EXPECT_LT(std::stod(cells[11]), 1e-5) << line;  // max relative displacement error
  EXPECT_LT(std::stod(cells[12]), 1e-5) << line;  // max relative force error
  EXPECT_GT(std::stod(cells[5]), 1.0) << line;    // the whole step is faster than the fair FEM's frame
  EXPECT_GT(std::stod(cells[9]), std::stod(cells[5])) << line;  // ... and the same BVP alone faster still
  const size_t fair = b.output.find("| fair: kept factor");
  ASSERT_NE(fair, std::string::npos) << b.output;
  const std::string fl = b.output.substr(fair, b.output.find('\n', fair) - fair);
  const size_t slash = fl.rfind(" / ");
  ASSERT_NE(slash, std::string::npos) << fl;
  EXPECT_LT(std::stod(fl.substr(fl.rfind('|', slash - 1) + 1)), 1e-10) << fl;  // u: fair vs naive
  EXPECT_LT(std::stod(fl.substr(slash + 3)), 1e-10) << fl;                      // force
  EXPECT_EQ(run(std::string(DGF_BENCH_FEM_BASELINE) + " --frames 0").status, 2);
}
