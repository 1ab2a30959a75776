// Wavelet GF compression against error and run time (thesis 7.4, Figs.
// 7.2-7.11), side by side in one run: for each model, basis (linear / butterfly, lifted /
// unlifted) and threshold eps, the Xi_pp compression ratio, its RMS and MAX errors (eqs.
// 7.1-7.2), the fast-summation time per GF summed (sparse wavelet-domain sum + one
// inverse FWT, 3.54) next to the dense summation of the same GF columns, and the
// full-deformation error of the fast-summation CMA against the dense CMA on the
// uncompressed GFs for fixed contact scenarios (the s top vertices pushed down, s = 1, 10
// and n/10 up to 200). The wavelet GFs are never decompressed whole, so dense models of
// 10k vertices fit (the dense float32 model itself is then the largest allocation).
//   usage: bench_wavelet_compression [--quick] [--csv FILE] [--md FILE] [--bases B,...]
//          [--eps E,...] [--hierarchical-level L] [--wavelet-levels K] [MODEL.h5 ...]
// Without model files: the nodule at L = 2, 3, 4 and the icosphere L = 4 (BEM GFs,
// float32). --hierarchical-level L compresses the level-L hierarchical GFs (3.79, from the
// dense ones) instead of the point GFs, as the thesis did for its dragon. --bases picks from lifted-linear, unlifted-linear, lifted-butterfly,
// unlifted-butterfly (default all four), each optionally with "+base" (the base level is
// thresholded too; otherwise it is kept, which caps the compression at n / base vertices).
// --wavelet-levels K transforms on the finest K levels only (drop_coarse_levels): the same
// GFs over a finer base, to measure what the base size costs (3.2.6). Times are medians [p25, p75] over repetitions, fast and dense alternating.
// A deformation error "nan" means the fast-summation CMA refused the scenario because the
// capacitance matrix of the thresholded GFs is numerically singular.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/multires/fast_summation_solver.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/multires/hierarchical_gf.h"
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

// "Up": from the support's centroid to the free vertices' centroid (z for the builtins,
// y for the bunny held at its base).
Eigen::Vector3d up_direction(const GFModel& m) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  for (int v : m.fixed) a += m.mesh.vertices.col(v);
  for (int v : m.free) b += m.mesh.vertices.col(v);
  return (b / m.free.size() - a / m.fixed.size()).normalized();
}

// The `count` column vertices farthest up: the contact patch of the scenarios.
std::vector<int> top_free(const GFModel& m, int count) {
  std::vector<int> ids = m.columns.empty() ? m.free : m.columns;
  const Eigen::Vector3d up = up_direction(m);
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return up.dot(m.mesh.vertices.col(a)) > up.dot(m.mesh.vertices.col(b)); });
  ids.resize(std::min<size_t>(count, ids.size()));
  return ids;
}

// A quoted CSV field: model names carry commas ("(hierarchical GFs, level 0)").
std::string csv_field(const std::string& v) {
  std::string out = "\"";
  for (char ch : v) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

struct Basis {
  WaveletOptions wavelet;
  bool threshold_base = false;  // "+base": the base level thresholded too (eps_0 = 2^-L eps)
  std::string name() const { return wavelet_name(wavelet) + (threshold_base ? " (base thresholded)" : ""); }
};

void run_case(const Case& c, const std::vector<Basis>& bases, const std::vector<double>& eps_list, int reps,
              int wavelet_levels, FILE* csv, FILE* md) {
  const GFModel& m = *c.model;
  const double G = 1e4;
  const SubdivisionHierarchy full = model_hierarchy(m);
  if (wavelet_levels > full.levels())
    throw std::invalid_argument("--wavelet-levels " + std::to_string(wavelet_levels) + " is above " + c.name +
                                "'s finest level " + std::to_string(full.levels()));
  const SubdivisionHierarchy h =
      wavelet_levels > 0 ? drop_coarse_levels(full, full.levels() - wavelet_levels) : full;
  const std::vector<int> colpos = m.column_positions();
  // contact scenarios: the s top vertices pushed down by 2% of the height (dense CMA
  // reference); the large one is n/10 vertices, at most 200
  const Eigen::Vector3d up = up_direction(m);
  const Eigen::VectorXd height = m.mesh.vertices.transpose() * up;
  const Eigen::Vector3d push = -0.02 * (height.maxCoeff() - height.minCoeff()) * m.length_scale_m * up;
  const std::vector<int> scen_s = {1, 10, std::clamp(static_cast<int>(colpos.size() / 10), 10, 200)};
  std::vector<Eigen::Matrix3Xd> ref_u;
  CapacitanceSolver dense_cma(c.model, G);
  double ref_rcond = 0;  // of the uncompressed C of the largest scenario: how well posed it is
  for (int s : scen_s) {
    dense_cma.set_constraints(top_free(m, s));
    ref_rcond = dense_cma.capacitance_rcond();
    const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, s, 0).colwise() + push;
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

  for (const Basis& basis : bases)
    for (double eps : eps_list) {
      const WaveletOptions wo = basis.wavelet;
      CompressOptions o;
      o.wavelet = wo;
      o.epsilon = eps;
      o.threshold_base = basis.threshold_base;
      // the wavelet GFs are held apart from the dense model, never decompressed whole
      const std::shared_ptr<const WaveletGF> wp = compress_gf(m, h, o);
      const WaveletGF& w = *wp;
      const WaveletRowSpace rs(h, w.domains_pp, m.free_index(), m.areas, wo);
      const GFError e = gf_error(m.xi_pp, w, rs, colpos);
      const double ratio = compression_ratio(w, static_cast<int>(colpos.size()));
      FastSummationSolver fast(c.model, wp, h, G);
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
          const Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, scen_s[k], 0).colwise() + push;
          const Eigen::Matrix3Xd uf = fast.displacements(fast.solve(u));
          err.push_back((uf - ref_u[k]).cwiseAbs().maxCoeff() / ref_u[k].cwiseAbs().maxCoeff());
        } catch (const SingularCapacitanceError&) {  // the thresholded Xi_SS lost its rank: refused
          err.push_back(std::nan(""));
        }
      }
      const double nnz_per_col = static_cast<double>(w.pp.nnz()) / colpos.size();
      std::fprintf(csv, "%s,%d,%zu,%s,%g,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.3g\n",
                   csv_field(c.name).c_str(), m.num_vertices(), colpos.size(), csv_field(basis.name()).c_str(), eps,
                   static_cast<long long>(w.pp.nnz()), ratio, e.rms, e.max, qf.median * per_gf * 1e6,
                   qf.p25 * per_gf * 1e6, qf.p75 * per_gf * 1e6, qd.median * per_gf * 1e6, qd.p25 * per_gf * 1e6,
                   qd.p75 * per_gf * 1e6, qi.median * 1e6, nnz_per_col, err[0], err[1], err[2], ref_rcond);
      std::fprintf(md,
                   "| %s | %d | %s | %g | %.2f | %.2e | %.2e | %.3g [%.3g, %.3g] | %.3g [%.3g, %.3g] | %.2f | %.3g | "
                   "%.1e / %.1e / %.1e | %.1e |\n",
                   c.name.c_str(), m.num_vertices(), basis.name().c_str(), eps, ratio, e.rms, e.max,
                   qf.median * per_gf * 1e6, qf.p25 * per_gf * 1e6, qf.p75 * per_gf * 1e6, qd.median * per_gf * 1e6,
                   qd.p25 * per_gf * 1e6, qd.p75 * per_gf * 1e6, qd.median / qf.median, qi.median * 1e6, err[0],
                   err[1], err[2], ref_rcond);
      std::fflush(md);
      std::fflush(csv);
    }
  std::fprintf(stderr, "%s done (contact scenarios s = %d, %d, %d)\n", c.name.c_str(), scen_s[0], scen_s[1], scen_s[2]);
}

// "lifted-linear,unlifted-butterfly+base,..." -> bases (the names wavelet_name prints, dashed)
std::vector<Basis> parse_bases(const std::string& list) {
  std::vector<Basis> out;
  size_t a = 0;
  while (a <= list.size()) {
    const size_t b = std::min(list.find(',', a), list.size());
    std::string item = list.substr(a, b - a);
    const bool base = item.size() > 5 && item.compare(item.size() - 5, 5, "+base") == 0;
    if (base) item.resize(item.size() - 5);
    const size_t dash = item.find('-');
    const std::string lift = dash == std::string::npos ? "" : item.substr(0, dash);
    if (lift != "lifted" && lift != "unlifted")
      throw std::invalid_argument("--bases: '" + item + "' is not lifted-<basis> or unlifted-<basis> (optionally +base)");
    out.push_back(Basis{WaveletOptions{parse_wavelet_basis(item.substr(dash + 1)), lift == "lifted"}, base});
    a = b + 1;
  }
  return out;
}

std::vector<double> parse_eps(const std::string& list) {
  std::vector<double> out;
  size_t a = 0;
  while (a <= list.size()) {
    const size_t b = std::min(list.find(',', a), list.size());
    const std::string item = list.substr(a, b - a);
    char* end = nullptr;
    const double e = std::strtod(item.c_str(), &end);
    if (item.empty() || *end || !(e > 0 && e < 1)) throw std::invalid_argument("--eps: '" + item + "' is not in (0, 1)");
    out.push_back(e);
    a = b + 1;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int hier_level = -1;  // --hierarchical-level l: compress the level-l hierarchical GFs (3.79) instead
  int wavelet_levels = 0;  // --wavelet-levels K: wavelets on the finest K levels only (a finer base)
  std::string csv_path, md_path, bases_arg = "lifted-linear,unlifted-linear,lifted-butterfly,unlifted-butterfly", eps_arg;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) quick = true;
    else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) csv_path = argv[++i];
    else if (!std::strcmp(argv[i], "--md") && i + 1 < argc) md_path = argv[++i];
    else if (!std::strcmp(argv[i], "--bases") && i + 1 < argc) bases_arg = argv[++i];
    else if (!std::strcmp(argv[i], "--eps") && i + 1 < argc) eps_arg = argv[++i];
    else if (!std::strcmp(argv[i], "--hierarchical-level") && i + 1 < argc) hier_level = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--wavelet-levels") && i + 1 < argc) {
      wavelet_levels = std::atoi(argv[++i]);
      if (wavelet_levels < 1) {
        std::fprintf(stderr, "bench_wavelet_compression: --wavelet-levels must be >= 1, got '%s'\n", argv[i]);
        return 2;
      }
    }
    else if (argv[i][0] == '-') {
      std::fprintf(stderr,
                   "usage: bench_wavelet_compression [--quick] [--csv FILE] [--md FILE] [--bases B,...] [--eps E,...] "
                   "[--hierarchical-level L] [--wavelet-levels K] [MODEL.h5 ...]\n");
      return 2;
    } else files.push_back(argv[i]);
  }
  try {
    const std::vector<Basis> bases = parse_bases(bases_arg);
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
      if (!quick) {  // the sphere at the size and depth of the thesis's rabbit (L = 4, 2562 vertices)
        const TriangleMesh s = loop_subdivide(icosahedron(), 4).mesh;
        cases.push_back(bem("icosphere L4", s, nodule_fixed_vertices(s)));
      }
    }
    if (hier_level >= 0)  // the thesis's dragon anchor (7.4.4) compresses level-0 hierarchical GFs
      for (Case& c : cases) {
        const HierarchicalBasis basis(model_hierarchy(*c.model));
        c.model = std::make_shared<GFModel>(level_model(*c.model, basis, hier_level));
        c.name += " (hierarchical GFs, level " + std::to_string(hier_level) + ")";
      }
    const std::vector<double> eps = !eps_arg.empty() ? parse_eps(eps_arg)
                                    : quick          ? std::vector<double>{0.01, 0.1, 0.5}
                                                     : std::vector<double>{0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5};
    FILE* csv = csv_path.empty() ? std::fopen("/dev/null", "w") : std::fopen(csv_path.c_str(), "w");
    FILE* md = md_path.empty() ? stdout : std::fopen(md_path.c_str(), "w");
    if (!csv || !md) throw std::runtime_error("cannot open the output files");
    std::fprintf(csv,
                 "model,vertices,columns,basis,eps,nnz,compression,rms,max,fast_us_per_gf,fast_p25,fast_p75,"
                 "dense_us_per_gf,dense_p25,dense_p75,ifwt_us,nnz_per_column,err_s1,err_s10,err_s_many,rcond_exact_s_many\n");
    std::fprintf(md,
                 "| model | vertices | basis | eps | compression | RMS (7.1) | MAX (7.2) | fast sum [us/GF] | dense sum "
                 "[us/GF] | speedup | inverse FWT [us] | deformation error s = 1 / 10 / n/10 | rcond(C) exact, s = n/10 |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    if (wavelet_levels > 0)
      for (Case& c : cases) c.name += " (wavelets on the finest " + std::to_string(wavelet_levels) + " levels)";
    for (const Case& c : cases) run_case(c, bases, eps, quick ? 15 : 101, wavelet_levels, csv, md);
    std::fclose(csv);
    if (md != stdout) std::fclose(md);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_wavelet_compression: %s\n", e.what());
    return 1;
  }
  return 0;
}
