// Benchmark: the two FEM column methods (free_dof_solver.h) side by side on the same
// models: column solves against the sparse factor, and the dense inverse of the surface
// block's Schur complement. All GF columns of every free vertex and gravity, bottom 15%
// fixed, nu = 0.4, streamed through a sink in double precision as gf_precompute streams
// them to its checkpoint. Per method: the factorisation (CHOLMOD ordering + numeric),
// the columns (Schur: including the dense inverse), the whole precompute, peak memory;
// then the largest difference between the two methods' columns relative to the largest
// column entry. Each run is a child process (its peak RSS its own) that writes its
// columns to a temporary file; the parent compares them (it runs no BLAS: a child forked
// after BLAS started threads can hang).
//
// usage: bench_fem_columns [--quick]   (--quick: nodule levels 2-3)
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "bench_common.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct MethodRun {
  bool ok = false;
  int tet_nodes = 0, kept = 0;
  long long rows_pp = 0, rows_up = 0, cols = 0;
  double factor = 0, columns = 0, dense = 0, total = 0, peak_mib = 0;
};

// Streams the columns (pp rows, then up rows, column by column) into `path`.
MethodRun run_method(const TriangleMesh& mesh, const std::vector<int>& fixed, FemColumnMethod method,
               const std::string& path) {
  return bench::in_child<MethodRun>([&](MethodRun& r) {
    std::ofstream out(path, std::ios::binary);
    FemOptions opt;
    // linear tets: quadratic ones put midside nodes on the surface, about four times the
    // kept DOFs, where auto takes the solves and a forced Schur inverse does not pay
    opt.element = ElementOrder::Linear;
    opt.column_method = method;
    opt.columns.sink = [&](int, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up) {
      for (Eigen::Index c = 0; c < pp.cols(); ++c) {
        out.write(reinterpret_cast<const char*>(pp.col(c).data()), pp.rows() * sizeof(double));
        out.write(reinterpret_cast<const char*>(up.col(c).data()), up.rows() * sizeof(double));
      }
      r.rows_pp = pp.rows(), r.rows_up = up.rows(), r.cols += pp.cols();
    };
    FemReport rep;
    const auto t0 = Clock::now();
    const GFModel m = precompute_fem(mesh, fixed, 0.4, opt, &rep);
    r.total = std::chrono::duration<double>(Clock::now() - t0).count();
    for (const Eigen::MatrixXd* g : {&m.gravity_pp, &m.gravity_up})
      out.write(reinterpret_cast<const char*>(g->data()), g->size() * sizeof(double));
    r.tet_nodes = rep.tet_nodes;
    r.kept = rep.schur_dofs;
    r.factor = rep.factor_seconds;
    r.columns = rep.solve_seconds;
    r.dense = rep.dense_seconds;
    if (!out.good() || rep.column_method != fem_column_method_name(method)) std::exit(1);
  });
}

// max |a - b| / max |b| over the streamed columns and gravity of the two files
double max_relative_difference(const std::string& a, const std::string& b, const MethodRun& r) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const Eigen::Index n = r.rows_pp + r.rows_up;
  Eigen::VectorXd ca(n), cb(n);
  double diff = 0, scale = 0;
  for (long long c = 0; c < r.cols + 2; ++c) {  // columns, then gravity_pp and gravity_up (3 columns each)
    const Eigen::Index len = c < r.cols ? n : 3 * (c == r.cols ? r.rows_pp : r.rows_up);
    ca.resize(len), cb.resize(len);
    if (!fa.read(reinterpret_cast<char*>(ca.data()), len * sizeof(double)) ||
        !fb.read(reinterpret_cast<char*>(cb.data()), len * sizeof(double)))
      return NAN;
    diff = std::max(diff, (ca - cb).cwiseAbs().maxCoeff());
    scale = std::max(scale, cb.cwiseAbs().maxCoeff());
  }
  return diff / scale;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = bench::parse_args(argc, argv, "bench_fem_columns [--quick]").quick;
  struct Case {
    std::string name;
    TriangleMesh mesh;
  };
  std::vector<Case> cases;
  for (int l = quick ? 2 : 3; l <= (quick ? 3 : 4); ++l) cases.push_back({"nodule L" + std::to_string(l), nodule(l).mesh});
  TriangleMesh ico = icosahedron();
  ico.vertices *= 0.05;
  if (!quick)
    for (int l = 3; l <= 4; ++l) cases.push_back({"icosphere L" + std::to_string(l), loop_subdivide(ico, l).mesh});
  std::printf("| model | vertices | tet nodes | kept DOFs | solves: factor [s] | columns [s] | total [s] | peak [MiB] | "
              "Schur: factor [s] | columns [s] | of which dense inverse [s] | total [s] | peak [MiB] | "
              "columns solves/Schur | total solves/Schur | max rel. difference |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string tmp = "/tmp/bench_fem_columns_" + std::to_string(getpid());
  for (const Case& c : cases) {
    const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
    const MethodRun solves = run_method(c.mesh, fixed, FemColumnMethod::Solves, tmp + "_solves.bin");
    const MethodRun schur = run_method(c.mesh, fixed, FemColumnMethod::Schur, tmp + "_schur.bin");
    const double diff = solves.ok && schur.ok ? max_relative_difference(tmp + "_schur.bin", tmp + "_solves.bin", solves)
                                              : NAN;
    std::remove((tmp + "_solves.bin").c_str());
    std::remove((tmp + "_schur.bin").c_str());
    if (!solves.ok || !schur.ok) {
      std::printf("| %s | failed (%s) |\n", c.name.c_str(), solves.ok ? "schur" : "solves");
      continue;
    }
    std::printf("| %s | %d | %d | %d | %.2f | %.2f | %.2f | %.0f | %.2f | %.2f | %.2f | %.2f | %.0f | %.1f | %.2f | %.1e |\n",
                c.name.c_str(), c.mesh.num_vertices(), schur.tet_nodes, schur.kept, solves.factor, solves.columns,
                solves.total, solves.peak_mib, schur.factor, schur.columns, schur.dense, schur.total, schur.peak_mib,
                solves.columns / schur.columns, solves.total / schur.total, diff);
    std::fflush(stdout);
  }
  return 0;
}
