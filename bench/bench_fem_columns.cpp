// Benchmark: the FEM column methods (free_dof_solver.h) side by side on the same models
// and volume meshes, for linear and quadratic tets: column solves against the sparse
// factor, the dense inverse of the surface block's Schur complement, and products of
// forward solves on their elimination-tree reach. All GF columns of every free vertex
// and gravity, bottom 15% fixed, nu = 0.4, streamed through a sink in double precision
// as gf_precompute streams them to its checkpoint. Per method: the factorisation
// (CHOLMOD ordering + numeric), the columns (Schur: including the dense inverse;
// forward: including the reads' forward solves), the whole precompute, peak memory, and
// the largest difference to the column solves relative to the largest column entry.
// Each run is a child process (its peak RSS its own) that writes its columns to a
// temporary file; the parent compares them (it runs no BLAS: a child forked after BLAS
// started threads can hang).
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
MethodRun run_method(const TriangleMesh& mesh, const std::vector<int>& fixed, ElementOrder element,
                     FemColumnMethod method, const std::string& path) {
  return bench::in_child<MethodRun>([&](MethodRun& r) {
    std::ofstream out(path, std::ios::binary);
    FemOptions opt;
    opt.element = element;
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
    r.kept = rep.kept_dofs;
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

constexpr double kSchurLimitGiB = 8;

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
  std::printf("Columns: everything after the factorisation (Schur: with the dense inverse of the surface block; "
              "forward: with the reads' forward solves). Schur is left out where its dense inverse would need more "
              "than %.0f GiB.\n\n", kSchurLimitGiB);
  std::printf("| model | element | vertices | tet nodes | kept DOFs | method | factor [s] | columns [s] | "
              "columns / factor | total [s] | peak [MiB] | columns: solves / method | max rel. difference to solves |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string tmp = "/tmp/bench_fem_columns_" + std::to_string(getpid());
  for (const Case& c : cases)
    for (ElementOrder element : {ElementOrder::Linear, ElementOrder::Quadratic}) {
      const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
      const MethodRun solves = run_method(c.mesh, fixed, element, FemColumnMethod::Solves, tmp + "_solves.bin");
      for (FemColumnMethod method : {FemColumnMethod::Solves, FemColumnMethod::Schur, FemColumnMethod::Forward}) {
        const char* name = fem_column_method_name(method);
        if (!solves.ok) {
          std::printf("| %s | %s | failed (solves) |\n", c.name.c_str(), element_order_name(element));
          break;
        }
        if (method == FemColumnMethod::Schur && schur_dense_bytes(solves.kept) > kSchurLimitGiB * (1 << 30)) continue;
        const std::string path = tmp + "_" + name + ".bin";
        const MethodRun r = method == FemColumnMethod::Solves ? solves : run_method(c.mesh, fixed, element, method, path);
        if (!r.ok) {
          std::printf("| %s | %s | failed (%s) |\n", c.name.c_str(), element_order_name(element), name);
          continue;
        }
        const double diff = method == FemColumnMethod::Solves ? 0 : max_relative_difference(path, tmp + "_solves.bin", solves);
        if (method != FemColumnMethod::Solves) std::remove(path.c_str());
        std::printf("| %s | %s | %d | %d | %d | %s | %.2f | %.2f | %.1f | %.2f | %.0f | %.1f | %.1e |\n", c.name.c_str(),
                    element_order_name(element), c.mesh.num_vertices(), r.tet_nodes, r.kept, name, r.factor, r.columns,
                    r.columns / r.factor, r.total, r.peak_mib, solves.columns / r.columns, diff);
        std::fflush(stdout);
      }
      std::remove((tmp + "_solves.bin").c_str());
    }
  return 0;
}
