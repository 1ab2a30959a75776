// Wavelet GF compression against error and run time (issue 5 item 7; thesis 7.4, Figs.
// 7.2-7.11), side by side in one run: for each model, basis (linear / butterfly, lifted /
// unlifted) and threshold eps, the Xi_pp compression ratio, its RMS and MAX errors (eqs.
// 7.1-7.2), the fast-summation time per GF summed (sparse wavelet-domain sum + one
// inverse FWT, 3.54) next to the dense summation of the same GF columns, and the
// full-deformation error of the fast-summation CMA against the dense CMA on the
// uncompressed GFs for fixed contact scenarios (the s top vertices pushed down).
//   usage: bench_wavelet_compression [--quick] [--csv FILE] [--md FILE] [MODEL.h5 ...]
// Without model files: the nodule at L = 2, 3, 4 and the icosphere L = 3 (BEM GFs,
// float32). Times are medians [p25, p75] over repetitions, fast and dense alternating.
// A deformation error "nan" means the fast-summation CMA refused the scenario because the
// capacitance matrix of the thresholded GFs is numerically singular.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/cma/fast_summation_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/model/model_file.h"
#include "deformable_gf/precompute/bem_precompute.h"

#include "bench_stats.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {

using bench::Quartiles;
using bench::quartiles;

struct Case {
  std::string name;
  std::shared_ptr<const GFModel> model;
};

std::vector<int> top_free(const GFModel& m, int count) {
  std::vector<int> ids = m.columns.empty() ? m.free : m.columns;
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  ids.resize(std::min<size_t>(count, ids.size()));
  return ids;
}

void run_case(const Case& c, const std::vector<double>& eps_list, int reps, FILE* csv, FILE* md) {
  const GFModel& m = *c.model;
  const double G = 1e4;
  const SubdivisionHierarchy h = model_hierarchy(m);
  std::vector<int> colpos;
  for (size_t f = 0; f < m.free.size(); ++f)
    if (m.has_column(m.free[f])) colpos.push_back(static_cast<int>(f));
  const Eigen::MatrixXd exact = m.xi_pp.to_double();
  // contact scenarios: the s top vertices pushed down by 2% of the size (dense CMA reference)
  const double size = m.mesh.vertices.row(2).maxCoeff() - m.mesh.vertices.row(2).minCoeff();
  const std::vector<int> scen_s = {1, 10, std::max(10, static_cast<int>(colpos.size() / 10))};
  std::vector<Eigen::Matrix3Xd> ref_u;
  CapacitanceSolver dense_cma(c.model, G);
  for (int s : scen_s) {
    dense_cma.set_constraints(top_free(m, s));
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, s, 0).colwise() + Eigen::Vector3d(0, 0, -0.02 * size * m.length_scale_m);
    ref_u.push_back(dense_cma.displacements(dense_cma.solve(u)));
  }
  // GF columns summed per timing: 20 vertices (60 scalar columns) with random weights
  std::mt19937 rng(1);
  std::vector<Eigen::Index> cols;
  std::vector<int> pick = colpos;
  std::shuffle(pick.begin(), pick.end(), rng);
  pick.resize(std::min<size_t>(20, pick.size()));
  for (int f : pick) for (int a = 0; a < 3; ++a) cols.push_back(3 * f + a);
  std::normal_distribution<double> N;
  Eigen::VectorXd x(cols.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = N(rng);
  const double per_gf = 1.0 / cols.size();

  for (const WaveletOptions wo : {WaveletOptions{WaveletBasis::Linear, true}, WaveletOptions{WaveletBasis::Linear, false},
                                  WaveletOptions{WaveletBasis::Butterfly, true}, WaveletOptions{WaveletBasis::Butterfly, false}})
    for (double eps : eps_list) {
      CompressOptions o;
      o.wavelet = wo;
      o.epsilon = eps;
      auto mc = std::make_shared<GFModel>(with_wavelet_gf(m, h, compress_gf(m, h, o)));
      const WaveletGF& w = *mc->wavelet;
      const GFError e = gf_error(exact, mc->xi_pp.to_double(), colpos);
      const double ratio = compression_ratio(w, static_cast<int>(colpos.size()));
      FastSummationSolver fast(mc, h, G);
      std::vector<double> tf, td, ti;
      volatile double sink = 0;
      for (int r = 0; r < reps; ++r) {  // side by side, alternating
        auto t0 = Clock::now();
        const Eigen::VectorXd a = fast.sum_columns(cols, x);
        auto t1 = Clock::now();
        const Eigen::VectorXd b = m.xi_pp.multiply_columns(cols, x);
        auto t2 = Clock::now();
        const Eigen::VectorXd z = fast.sum_columns({}, Eigen::VectorXd(0));  // the inverse FWT alone
        auto t3 = Clock::now();
        sink = sink + a(0) + b(0) + z(0);
        tf.push_back(std::chrono::duration<double>(t1 - t0).count());
        td.push_back(std::chrono::duration<double>(t2 - t1).count());
        ti.push_back(std::chrono::duration<double>(t3 - t2).count());
      }
      const Quartiles qf = quartiles(tf), qd = quartiles(td), qi = quartiles(ti);
      std::vector<double> err;
      for (size_t k = 0; k < scen_s.size(); ++k) {
        try {
          fast.set_constraints(top_free(m, scen_s[k]));
          const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, scen_s[k], 0).colwise() +
                                     Eigen::Vector3d(0, 0, -0.02 * size * m.length_scale_m);
          const Eigen::Matrix3Xd uf = fast.displacements(fast.solve(u));
          err.push_back((uf - ref_u[k]).cwiseAbs().maxCoeff() / ref_u[k].cwiseAbs().maxCoeff());
        } catch (const SingularCapacitanceError&) {  // the thresholded Xi_SS lost its rank: refused
          err.push_back(std::nan(""));
        }
      }
      const double nnz_per_col = static_cast<double>(w.pp.nnz()) / colpos.size();
      std::fprintf(csv, "%s,%d,%zu,%s,%g,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                   c.name.c_str(), m.num_vertices(), colpos.size(), wavelet_name(wo).c_str(), eps,
                   static_cast<long long>(w.pp.nnz()), ratio, e.rms, e.max, qf.median * per_gf * 1e6,
                   qf.p25 * per_gf * 1e6, qf.p75 * per_gf * 1e6, qd.median * per_gf * 1e6, qd.p25 * per_gf * 1e6,
                   qd.p75 * per_gf * 1e6, qi.median * 1e6, nnz_per_col, err[0], err[1], err[2]);
      std::fprintf(md,
                   "| %s | %d | %s | %g | %.2f | %.2e | %.2e | %.3g [%.3g, %.3g] | %.3g [%.3g, %.3g] | %.2f | %.3g | "
                   "%.1e / %.1e / %.1e |\n",
                   c.name.c_str(), m.num_vertices(), wavelet_name(wo).c_str(), eps, ratio, e.rms, e.max,
                   qf.median * per_gf * 1e6, qf.p25 * per_gf * 1e6, qf.p75 * per_gf * 1e6, qd.median * per_gf * 1e6,
                   qd.p25 * per_gf * 1e6, qd.p75 * per_gf * 1e6, qd.median / qf.median, qi.median * 1e6, err[0],
                   err[1], err[2]);
      std::fflush(md);
      std::fflush(csv);
    }
  std::fprintf(stderr, "%s done (contact scenarios s = %d, %d, %d)\n", c.name.c_str(), scen_s[0], scen_s[1], scen_s[2]);
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string csv_path, md_path;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv_path = argv[++i];
    else if (!std::strcmp(argv[i], "--md") && i + 1 < argc) md_path = argv[++i];
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: bench_wavelet_compression [--quick] [--csv FILE] [--md FILE] [MODEL.h5 ...]\n");
      return 2;
    } else files.push_back(argv[i]);
  }
  try {
    std::vector<Case> cases;
    for (const auto& f : files) cases.push_back({f.substr(f.rfind('/') + 1), std::make_shared<GFModel>(load_model(f))});
    if (files.empty()) {
      auto bem = [](const std::string& name, const TriangleMesh& mesh, const std::vector<int>& fixed) {
        return Case{name, std::make_shared<GFModel>(precompute_bem(mesh, fixed, 0.4))};
      };
      for (int L : quick ? std::vector<int>{2, 3} : std::vector<int>{2, 3, 4}) {
        const TriangleMesh mesh = nodule(L).mesh;
        cases.push_back(bem("nodule L" + std::to_string(L), mesh, nodule_fixed_vertices(mesh)));
      }
      if (!quick) {
        const TriangleMesh s = loop_subdivide(icosahedron(), 3).mesh;
        cases.push_back(bem("icosphere L3", s, nodule_fixed_vertices(s)));
      }
    }
    const std::vector<double> eps = quick ? std::vector<double>{0.01, 0.1, 0.5}
                                          : std::vector<double>{0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5};
    FILE* csv = csv_path.empty() ? std::fopen("/dev/null", "w") : std::fopen(csv_path.c_str(), "w");
    FILE* md = md_path.empty() ? stdout : std::fopen(md_path.c_str(), "w");
    if (!csv || !md) throw std::runtime_error("cannot open the output files");
    std::fprintf(csv,
                 "model,vertices,columns,basis,eps,nnz,compression,rms,max,fast_us_per_gf,fast_p25,fast_p75,"
                 "dense_us_per_gf,dense_p25,dense_p75,ifwt_us,nnz_per_column,err_s1,err_s10,err_s_many\n");
    std::fprintf(md,
                 "| model | vertices | basis | eps | compression | RMS (7.1) | MAX (7.2) | fast sum [us/GF] | dense sum "
                 "[us/GF] | speedup | inverse FWT [us] | deformation error s = 1 / 10 / n/10 |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Case& c : cases) run_case(c, eps, quick ? 15 : 101, csv, md);
    std::fclose(csv);
    if (md != stdout) std::fclose(md);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_wavelet_compression: %s\n", e.what());
    return 1;
  }
  return 0;
}
