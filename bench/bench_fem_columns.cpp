// Benchmark: the FEM column methods (free_dof_solver.h) side by side on the same models
// and volume meshes, for linear and quadratic tets: column solves against the sparse
// factor, the dense inverse of the surface block's Schur complement, and products of
// forward solves on their elimination-tree reach (their reads' solutions kept in double,
// and in float as for a float32 model, gf_precompute's default). All GF columns of every
// free vertex and gravity, bottom 15% fixed, nu = 0.4, streamed through a sink as
// gf_precompute streams them to its checkpoint. Per method: the factorisation (CHOLMOD
// ordering + numeric), the columns (Schur: including the dense inverse; forward:
// including the reads' forward solves), the whole precompute, peak memory, the dense
// store, and the largest difference to the column solves relative to the largest column
// entry. Each run is a child process (its peak RSS its own) that writes its columns to a
// temporary file; the parent compares them (it runs no BLAS: a child forked after BLAS
// started threads can hang).
//
// With --mesh, one large model instead: every column by the forward method with float
// reads, and the column solves of a sample of column vertices (the middle of the list)
// to compare with, as all of them would take an hour.
//
// usage: bench_fem_columns [--quick]   (--quick: nodule levels 2-3)
//        bench_fem_columns --mesh FILE [--scale S] [--axis x|y|z] [--fix-bottom F]
//                          [--element linear|quadratic] [--sample-vertices N]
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
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct MethodRun {
  bool ok = false;
  int tet_nodes = 0, kept = 0, reads = 0;
  long long rows_pp = 0, rows_up = 0, cols = 0;
  double factor = 0, columns = 0, dense = 0, dense_mib = 0, total = 0, peak_mib = 0;
};

// Which column vertices a run computes ([first, last) of the column list; last -1: to the
// end) and which of them it writes ([keep_first, keep_last)).
struct Share {
  int first = 0, last = -1, keep_first = 0, keep_last = -1;
};

// Streams the kept columns (pp rows, then up rows, column by column) into `path`.
// `precision`: the model's, which forward's reads follow (the sink gets doubles).
MethodRun run_method(const TriangleMesh& mesh, const std::vector<int>& fixed, ElementOrder element,
                     FemColumnMethod method, GFPrecision precision, const std::string& path, const Share& share = {}) {
  return bench::in_child<MethodRun>([&](MethodRun& r) {
    std::ofstream out(path, std::ios::binary);
    FemOptions opt;
    opt.element = element;
    opt.column_method = method;
    opt.precision = precision;
    opt.columns.first = share.first;
    opt.columns.last = share.last;
    opt.columns.sink = [&](int first, const Eigen::MatrixXd& pp, const Eigen::MatrixXd& up) {
      for (Eigen::Index c = 0; c < pp.cols(); ++c) {
        const long long vertex = first + c / 3;
        if (vertex < share.keep_first || (share.keep_last >= 0 && vertex >= share.keep_last)) continue;
        out.write(reinterpret_cast<const char*>(pp.col(c).data()), pp.rows() * sizeof(double));
        out.write(reinterpret_cast<const char*>(up.col(c).data()), up.rows() * sizeof(double));
        ++r.cols;
      }
      r.rows_pp = pp.rows(), r.rows_up = up.rows();
    };
    FemReport rep;
    const auto t0 = Clock::now();
    const GFModel m = precompute_fem(mesh, fixed, 0.4, opt, &rep);
    r.total = std::chrono::duration<double>(Clock::now() - t0).count();
    for (const Eigen::MatrixXd* g : {&m.gravity_pp, &m.gravity_up})
      out.write(reinterpret_cast<const char*>(g->data()), g->size() * sizeof(double));
    r.tet_nodes = rep.tet_nodes;
    r.kept = rep.kept_dofs;
    r.reads = rep.reads;
    r.dense_mib = rep.dense_bytes / (1 << 20);
    r.factor = rep.factor_seconds;
    r.columns = rep.solve_seconds;
    r.dense = rep.dense_seconds;
    if (!out.good() || rep.column_method != fem_column_method_name(method)) std::exit(1);
  });
}

// max |a - b| / max |b| over the streamed columns and gravity of the two files
// (gravity: if `gravity`)
double max_relative_difference(const std::string& a, const std::string& b, const MethodRun& r, bool gravity = true) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  const Eigen::Index n = r.rows_pp + r.rows_up;
  Eigen::VectorXd ca(n), cb(n);
  double diff = 0, scale = 0;
  for (long long c = 0; c < r.cols + (gravity ? 2 : 0); ++c) {  // columns, then gravity_pp and gravity_up (3 columns each)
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

// One large model (--mesh): every column by forward with float reads, a sample by solves.
int large_model(const TriangleMesh& mesh, const std::string& name, const std::vector<int>& fixed, ElementOrder element,
                int sample) {
  const std::string tmp = "/tmp/bench_fem_columns_" + std::to_string(getpid());
  const int n = static_cast<int>(mesh.num_vertices() - fixed.size());
  Share share;
  share.keep_first = std::max(0, n / 2 - sample / 2);
  share.keep_last = std::min(n, share.keep_first + sample);
  std::printf("Every GF column of %s by the forward method with its reads' forward solutions in float (a float32 "
              "model, gf_precompute's default), and the column solves of column vertices %d to %d (the middle of "
              "the list) to compare with (max rel. difference over those columns, to their largest entry).\n\n",
              name.c_str(), share.keep_first, share.keep_last - 1);
  std::printf("| model | element | vertices | tet nodes | kept DOFs | reads | method | factor [s] | columns [s] | "
              "columns / factor | total [s] | peak [MiB] | dense store [MiB] | max rel. difference to solves |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const MethodRun fwd =
      run_method(mesh, fixed, element, FemColumnMethod::Forward, GFPrecision::Float32, tmp + "_forward.bin", share);
  Share part = share;
  part.first = share.keep_first;
  part.last = share.keep_last;
  const MethodRun ref =
      fwd.ok ? run_method(mesh, fixed, element, FemColumnMethod::Solves, GFPrecision::Float64, tmp + "_solves.bin", part)
             : MethodRun{};
  const double diff = fwd.ok && ref.ok && fwd.cols == ref.cols
                          ? max_relative_difference(tmp + "_forward.bin", tmp + "_solves.bin", ref, false)
                          : NAN;
  std::remove((tmp + "_forward.bin").c_str());
  std::remove((tmp + "_solves.bin").c_str());
  char diff_text[32] = "-";
  if (!std::isnan(diff)) std::snprintf(diff_text, sizeof diff_text, "%.1e", diff);
  const std::pair<const char*, const MethodRun*> rows[] = {{"forward (float reads), every column", &fwd},
                                                           {"solves, the sample", &ref}};
  for (const auto& [method, r] : rows) {
    if (!r->ok) {
      std::printf("| %s | %s | failed (%s) |\n", name.c_str(), element_order_name(element), method);
      continue;
    }
    std::printf("| %s | %s | %d | %d | %d | %d | %s | %.2f | %.2f | %.1f | %.2f | %.0f | %.0f | %s |\n", name.c_str(),
                element_order_name(element), mesh.num_vertices(), r->tet_nodes, r->kept, r->reads, method, r->factor,
                r->columns, r->columns / r->factor, r->total, r->peak_mib, r->dense_mib, r == &fwd ? diff_text : "");
  }
  return fwd.ok && ref.ok && diff < 1e-5 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string mesh_path, axis = "z";
  double scale = 1, fix_bottom = 0.15;
  ElementOrder element = ElementOrder::Quadratic;
  int sample = 16;
  const char* usage =
      "bench_fem_columns [--quick] | --mesh FILE [--scale S] [--axis x|y|z] [--fix-bottom F] "
      "[--element linear|quadratic] [--sample-vertices N]";
  const bool quick = bench::parse_args(argc, argv, usage, [&](int i) {
                       const std::string a = argv[i];
                       if (i + 1 >= argc) return -1;
                       if (a == "--mesh") mesh_path = argv[i + 1];
                       else if (a == "--scale") scale = std::stod(argv[i + 1]);
                       else if (a == "--axis") axis = argv[i + 1];
                       else if (a == "--fix-bottom") fix_bottom = std::stod(argv[i + 1]);
                       else if (a == "--element") element = parse_element_order(argv[i + 1]);
                       else if (a == "--sample-vertices") sample = std::stoi(argv[i + 1]);
                       else return -1;
                       return 1;
                     }).quick;
  if (!mesh_path.empty()) {
    if (axis.size() != 1 || axis.find_first_of("xyz") != 0 || !(fix_bottom > 0 && fix_bottom < 1) || sample < 1) {
      std::fprintf(stderr, "bench_fem_columns: bad --axis, --fix-bottom or --sample-vertices\nusage: %s\n", usage);
      return 2;
    }
    const TriangleMesh mesh = read_mesh(mesh_path, scale);
    const std::vector<int> fixed = select_bottom_fraction(mesh, axis[0] - 'x', fix_bottom);
    return large_model(mesh, mesh_path.substr(mesh_path.find_last_of('/') + 1), fixed, element, sample);
  }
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
              "than %.0f GiB. Double precision, except the reads' forward solutions of the last forward row, in "
              "float as for a float32 model. Dense store: Schur's dense inverse, forward's stored forward "
              "solutions (float: with the double chunk they are formed in).\n\n", kSchurLimitGiB);
  std::printf("| model | element | vertices | tet nodes | kept DOFs | method | factor [s] | columns [s] | "
              "columns / factor | total [s] | peak [MiB] | dense store [MiB] | columns: solves / method | "
              "max rel. difference to solves |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  const std::string tmp = "/tmp/bench_fem_columns_" + std::to_string(getpid());
  struct Method {
    FemColumnMethod method;
    GFPrecision precision;
    const char* name;
  };
  const Method methods[] = {{FemColumnMethod::Solves, GFPrecision::Float64, "solves"},
                            {FemColumnMethod::Schur, GFPrecision::Float64, "schur"},
                            {FemColumnMethod::Forward, GFPrecision::Float64, "forward"},
                            {FemColumnMethod::Forward, GFPrecision::Float32, "forward (float reads)"}};
  for (const Case& c : cases)
    for (ElementOrder element : {ElementOrder::Linear, ElementOrder::Quadratic}) {
      const std::vector<int> fixed = select_bottom_fraction(c.mesh, 2, 0.15);
      const MethodRun solves =
          run_method(c.mesh, fixed, element, FemColumnMethod::Solves, GFPrecision::Float64, tmp + "_solves.bin");
      for (const Method& m : methods) {
        if (!solves.ok) {
          std::printf("| %s | %s | failed (solves) |\n", c.name.c_str(), element_order_name(element));
          break;
        }
        if (m.method == FemColumnMethod::Schur && schur_dense_bytes(solves.kept) > kSchurLimitGiB * (1 << 30)) continue;
        const bool ref = m.method == FemColumnMethod::Solves;
        const std::string path = tmp + "_other.bin";
        const MethodRun r = ref ? solves : run_method(c.mesh, fixed, element, m.method, m.precision, path);
        if (!r.ok) {
          std::printf("| %s | %s | failed (%s) |\n", c.name.c_str(), element_order_name(element), m.name);
          continue;
        }
        const double diff = ref ? 0 : max_relative_difference(path, tmp + "_solves.bin", solves);
        if (!ref) std::remove(path.c_str());
        std::printf("| %s | %s | %d | %d | %d | %s | %.2f | %.2f | %.1f | %.2f | %.0f | %.0f | %.1f | %.1e |\n",
                    c.name.c_str(), element_order_name(element), c.mesh.num_vertices(), r.tet_nodes, r.kept, m.name,
                    r.factor, r.columns, r.columns / r.factor, r.total, r.peak_mib, r.dense_mib,
                    solves.columns / r.columns, diff);
        std::fflush(stdout);
      }
      std::remove((tmp + "_solves.bin").c_str());
    }
  return 0;
}
