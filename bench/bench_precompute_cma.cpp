// Benchmark: FEM precompute time and peak memory, and CMA time (factor, force, full
// deformation) for s = 1, 10, 100 constrained vertices, each against the error and
// run time of a fresh direct FEM solve of the same contact problem (the baseline the
// GFs replace). All numbers are measured in this run; times are medians [p25, p75]. The
// precompute uses the default options: its column method is what `auto` picks, named per
// row (bench_fem_columns compares the two methods).
//
// usage: bench_precompute_cma [--quick]   (--quick: nodule and a 642-vertex sphere only)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/linear_elasticity.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

struct Case {
  std::string name;
  TriangleMesh mesh;
  std::vector<int> fixed;
  double nu;
};

struct Stats {
  double median, p25, p75;
};

Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[static_cast<size_t>(f * (v.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

std::string fmt_us(const Stats& s) {
  char b[96];
  std::snprintf(b, sizeof b, "%.1f [%.1f, %.1f]", s.median * 1e6, s.p25 * 1e6, s.p75 * 1e6);
  return b;
}

Stats time_it(int reps, const std::function<void()>& f, const std::function<void()>& setup = [] {}) {
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    setup();
    const auto t0 = Clock::now();
    f();
    t.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  return stats(t);
}

// Precompute in a child process so that its peak RSS is this model's alone.
bool precompute_in_child(const Case& c, const std::string& path, std::string& line) {
  int fd[2];
  if (pipe(fd) != 0) return false;
  std::fflush(stdout);  // else the child inherits the buffered table header and may print it again
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    FemReport rep;
    const auto t0 = Clock::now();
    FemOptions linear;  // the direct FEM solve below assembles linear tets (prepare_fem, TetOptions{})
    linear.element = ElementOrder::Linear;
    const GFModel m = precompute_fem(c.mesh, c.fixed, c.nu, linear, &rep);
    const double total = std::chrono::duration<double>(Clock::now() - t0).count();
    save_model(m, path);
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    char b[512];
    const int n = std::snprintf(b, sizeof b, "| %s | %d | %zu | %d / %d | %s | %.2f | %.2f | %.2f | %.0f |",
                                c.name.c_str(), m.num_vertices(), m.free.size(), rep.tet_nodes, rep.tets,
                                rep.column_method.c_str(), rep.factor_seconds, rep.solve_seconds, total, ru.ru_maxrss / 1024.0);
    if (write(fd[1], b, n) != n) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  char b[512] = {0};
  const ssize_t n = read(fd[0], b, sizeof b - 1);
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  line.assign(b, n > 0 ? n : 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

std::vector<int> patch(const GFModel& m, int s) {
  // the s free vertices nearest the top point: one contact patch
  int top = m.free[0];
  for (int v : m.free) if (m.mesh.vertices(2, v) > m.mesh.vertices(2, top)) top = v;
  std::vector<int> ids = m.free;
  std::sort(ids.begin(), ids.end(), [&](int a, int b) {
    return (m.mesh.vertices.col(a) - m.mesh.vertices.col(top)).norm() <
           (m.mesh.vertices.col(b) - m.mesh.vertices.col(top)).norm();
  });
  ids.resize(s);
  return ids;
}

}  // namespace

int main(int argc, char** argv) {
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  std::vector<Case> cases;
  {
    const TriangleMesh n = nodule(3).mesh;
    cases.push_back({"nodule (default, L=3)", n, nodule_fixed_vertices(n), 0.4});
    TriangleMesh ico = icosahedron();
    ico.vertices *= 0.05;
    const TriangleMesh s3 = loop_subdivide(ico, 3).mesh;
    cases.push_back({"Loop sphere L=3", s3, select_bottom_fraction(s3, 2, 0.15), 0.4});
    if (!quick) {
      const TriangleMesh b = read_mesh(std::string(DGF_SOURCE_DIR) + "/test/data/bunny.obj", 0.01);
      cases.push_back({"Stanford bunny", b, select_bottom_fraction(b, 1, 0.08), 0.45});
      const TriangleMesh s4 = loop_subdivide(ico, 4).mesh;
      cases.push_back({"Loop sphere L=4", s4, select_bottom_fraction(s4, 2, 0.15), 0.4});
    }
  }

  std::printf("## FEM precompute (float32 GFs; TetGen + CHOLMOD; peak RSS of a child process per model)\n\n");
  std::printf("Column method: the one the default (`--fem-columns auto`) picked for the model; GF columns: all "
              "after the factorisation (the columns and the body-force solve; schur: with the dense inverse of the "
              "surface block).\n\n");
  std::printf("| model | vertices | free | tet nodes / tets | column method | factor [s] | GF columns [s] | total [s] | "
              "peak memory [MiB] |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> paths;
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = "/tmp/dgf_bench_model_" + std::to_string(i) + ".h5";
    std::string line;
    if (!precompute_in_child(cases[i], path, line)) {
      std::fprintf(stderr, "precompute of %s failed\n", cases[i].name.c_str());
      return 1;
    }
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    paths.push_back(path);
  }

  std::printf("\n## CMA solve vs. a fresh direct FEM solve of the same contact (G = 10 kPa, 1 mm indentation)\n\n");
  std::printf("Times in microseconds, median [p25, p75]; errors relative to the direct solve (float32 GFs).\n\n");
  std::printf("| model | s | factor C [us] | force [us] | full deformation [us] | direct FEM solve [us] | speed-up (factor+force) | force rel. error | displacement rel. error |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  const double G = 1e4;
  for (size_t i = 0; i < cases.size(); ++i) {
    auto model = std::make_shared<const GFModel>(load_model(paths[i]));
    const FemSetup setup = prepare_fem(cases[i].mesh, cases[i].nu, TetOptions{});
    CapacitanceSolver cma(model, G);
    cma.set_inverse_cache(0);  // every factorisation below is a fresh one
    for (int s : {1, 10, 100}) {
      const std::vector<int> S = patch(*model, s);
      const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, s, 0.0).colwise() + Eigen::Vector3d(0, 0, -1e-3);
      const int reps = s == 100 ? 100 : 1000;
      const Stats tf = time_it(reps, [&] { cma.set_constraints(S); }, [&] { cma.set_constraints({}); });
      ContactSolution sol;
      const Stats ts = time_it(reps, [&] { sol = cma.solve(u); });
      Eigen::Matrix3Xd disp;
      const Stats td = time_it(std::max(20, reps / 10), [&] { disp = cma.displacements(sol); });
      // baseline: the same BVP by a fresh sparse factorisation and solve
      std::vector<int> dir = model->fixed;
      dir.insert(dir.end(), S.begin(), S.end());
      Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
      vals.rightCols(s) = u / model->length_scale_m;
      Eigen::Matrix3Xd reac, ud;
      const Stats tdir = time_it(5, [&] {
        ud = solve_dirichlet(setup.K, dir, vals, Eigen::Matrix3Xd::Zero(3, setup.tets.nodes.cols()), &reac);
      });
      Eigen::Vector3d f_dir = Eigen::Vector3d::Zero();
      const double L = model->length_scale_m;
      for (int k = 0; k < s; ++k) f_dir += reac.col(model->fixed.size() + k) * G * L * L;
      const Eigen::Matrix3Xd u_dir = ud.leftCols(model->num_vertices()) * L;
      char row[512];
      std::snprintf(row, sizeof row, "| %s | %d | %s | %s | %s | %s | %.0fx | %.1e | %.1e |", cases[i].name.c_str(), s,
                    fmt_us(tf).c_str(), fmt_us(ts).c_str(), fmt_us(td).c_str(), fmt_us(tdir).c_str(),
                    tdir.median / (tf.median + ts.median), (sol.force - f_dir).norm() / f_dir.norm(),
                    (disp - u_dir).norm() / u_dir.norm());
      std::printf("%s\n", row);
      std::fflush(stdout);
    }
  }
  for (const auto& p : paths) std::remove(p.c_str());
  return 0;
}
