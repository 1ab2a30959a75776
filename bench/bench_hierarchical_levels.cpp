// Hierarchical levels as a second axis (thesis 3.5-3.6, 6.1.3):
//  1. precompute time of the direct hierarchical GFs of a coarse level (3.83) against the
//     full point-GF precompute of the same nodule, side by side, each by both FEM column
//     methods (FemOptions::column_method; the ratios are between rows of one method), and
//     which method the default (auto) picks for each;
//  2. for one smooth press, the deformation error of coarser constraint levels against
//     the finest (point constraints) and the time of a capacitance set-up + solve there.
// Usage: bench_hierarchical_levels [--levels L] [--coarse C] [--no-full] [--quick] [--csv FILE]
// --csv: part 2 as CSV (model, level, s, error, time) for scripts/bench_report.py.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/multires/hierarchical_gf.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/precompute/fem_precompute.h"

using namespace deformable_gf;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Stat {
  double median, lo, hi;  // median and the 25% / 75% quantiles
};
Stat stat(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double f) { return v[static_cast<size_t>(f * (v.size() - 1))]; };
  return {q(0.5), q(0.25), q(0.75)};
}
double median(const std::vector<double>& v) { return stat(v).median; }

// One precompute configuration of part 1 and its times over the repetitions.
struct Variant {
  Variant(std::string n, FemColumnMethod m, FemOptions o) : name(std::move(n)), method(m), options(std::move(o)) {}
  std::string name;
  FemColumnMethod method;
  FemOptions options;
  std::vector<double> total, factor, columns;
  FemReport report;  // of the last run
  GFModel model;     // of the last run
};

void run_variant(const TriangleMesh& mesh, const std::vector<int>& fixed, Variant& v) {
  v.options.column_method = v.method;
  v.report = FemReport{};
  const auto t0 = Clock::now();
  v.model = precompute_fem(mesh, fixed, 0.4, v.options, &v.report);
  v.total.push_back(since(t0));
  v.factor.push_back(v.report.factor_seconds);
  v.columns.push_back(v.report.solve_seconds);
}

// " (auto's reason)" when auto chose the column solves, else empty
std::string note(const Variant& v) {
  return v.report.column_note.empty() ? "" : " (" + v.report.column_note + ")";
}
}  // namespace

int main(int argc, char** argv) {
  int L = 3, coarse = 1, reps = 21, pre_reps = 5;
  bool full = true;
  std::string csv_path;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      L = 2;
      coarse = 1;
      reps = 5;
      pre_reps = 2;
    } else if (!std::strcmp(argv[i], "--levels") && i + 1 < argc) {
      L = std::stoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--coarse") && i + 1 < argc) {
      coarse = std::stoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--no-full")) {
      full = false;
    } else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) {
      csv_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_hierarchical_levels [--levels L] [--coarse C] [--no-full] [--quick] [--csv FILE]\n");
      return 2;
    }
  }
  if (L < 1 || L > 6 || coarse < 0 || coarse >= L) {
    std::fprintf(stderr, "bench_hierarchical_levels: need 1 <= L <= 6 and 0 <= C < L\n");
    return 2;
  }
  const SubdivisionHierarchy h = nodule(L);
  const std::vector<int> fixed = nodule_fixed_vertices(h.mesh);
  auto basis = std::make_shared<const HierarchicalBasis>(h);
  std::printf("nodule L = %d: %d vertices (%zu fixed); level %d has %d vertices\n", L, h.mesh.num_vertices(),
              fixed.size(), coarse, h.level_vertex_count[coarse]);

  // 1. precompute: direct hierarchical columns vs every point GF column, each by both FEM
  // column methods (their costs differ: the Schur method's dense inverse is the same for
  // any number of columns), alternating, so that every ratio is between rows of one method
  FemOptions opt;
  // linear tets: this bench measures hierarchical columns and constraints, not the element order (bench_element_order)
  opt.element = ElementOrder::Linear;
  opt.precision = GFPrecision::Float64;
  FemOptions hopt = opt;
  hopt.hierarchy = basis;
  hopt.hierarchical_level = coarse;
  const std::string hname = "hierarchical level " + std::to_string(coarse);
  std::vector<Variant> variants;
  for (FemColumnMethod m : {FemColumnMethod::Solves, FemColumnMethod::Schur, FemColumnMethod::Forward}) {
    variants.emplace_back(hname, m, hopt);
    if (full) variants.emplace_back("point GFs (every column)", m, opt);
  }
  for (int r = 0; r < pre_reps; ++r)
    for (Variant& v : variants) run_variant(h.mesh, fixed, v);
  const FemReport& any = variants[0].report;
  std::printf("\nprecompute (FEM, %d tet nodes), medians over %d runs of each, alternating; "
              "columns: all after the factorisation (the GF columns and the body-force solve; Schur: with its "
              "dense inverse; forward: with the reads' forward solves):\n",
              any.tet_nodes, pre_reps);
  std::printf("  %-28s %-7s %8s %10s %10s %12s\n", "", "method", "columns", "total [s]", "factor [s]", "columns [s]");
  for (const Variant& v : variants)
    std::printf("  %-28s %-7s %8d %10.2f %10.2f %12.2f\n", v.name.c_str(), v.report.column_method.c_str(),
                v.report.gf_columns, median(v.total), median(v.factor), median(v.columns));
  if (!full) return 0;
  // variants: [hierarchical, point] by solves, then by schur, then by forward
  for (size_t m = 0; m < variants.size(); m += 2) {
    const Variant &hv = variants[m], &pv = variants[m + 1];
    std::printf("  ratio point / hierarchical, both by %s: %.2f in total, %.2f in the columns\n",
                hv.report.column_method.c_str(), median(pv.total) / median(hv.total),
                median(pv.columns) / std::max(1e-9, median(hv.columns)));
  }
  // what the default (--fem-columns auto) picks for each, and the ratio of those rows
  Variant ah(hname, FemColumnMethod::Auto, hopt), ap("point GFs", FemColumnMethod::Auto, opt);
  run_variant(h.mesh, fixed, ah);
  run_variant(h.mesh, fixed, ap);
  const auto row_of = [&](const Variant& a, size_t first) -> const Variant& {
    for (size_t m = first; m < variants.size(); m += 2)
      if (a.report.column_method == fem_column_method_name(variants[m].method)) return variants[m];
    return variants[first];
  };
  const Variant &dh = row_of(ah, 0), &dp = row_of(ap, 1);
  std::printf("  default (auto): %s by %s%s, point GFs by %s%s; their ratio point / hierarchical: %.2f in total%s\n",
              hname.c_str(), ah.report.column_method.c_str(), note(ah).c_str(), ap.report.column_method.c_str(),
              note(ap).c_str(), median(dp.total) / median(dh.total),
              dh.method == dp.method ? "" : " (it compares two column methods too)");
  for (size_t m = 0; m < variants.size(); m += 2) {
    const GFModel refined = level_model(variants[m + 1].model, *basis, coarse);
    const double diff = (variants[m].model.xi_pp.to_double() - refined.xi_pp.to_double()).norm() /
                        refined.xi_pp.to_double().norm();
    std::printf("  direct (3.83) vs refinement relation (3.79), both by %s: relative difference %.2e\n",
                variants[m].report.column_method.c_str(), diff);
    if (!(diff < 1e-10)) {  // the two are the same columns up to rounding
      std::fprintf(stderr, "bench_hierarchical_levels: direct and refined hierarchical GFs differ by %.2e\n", diff);
      return 1;
    }
  }
  auto fine = std::make_shared<const GFModel>(dp.model);

  // 2. one smooth press on the top: u_z = -d (1 - r^2 / R^2) on the free vertices within R
  const double Lm = fine->length_scale_m, R = 0.35, d = 1e-3;
  const double ztop = fine->mesh.vertices.row(2).maxCoeff();
  std::vector<int> S;
  std::vector<double> r2;
  for (int v : fine->free) {
    const Eigen::Vector3d x = fine->mesh.vertices.col(v);
    const double rr = x.head<2>().squaredNorm();
    if (x.z() > ztop - 0.25 && rr < R * R) {
      S.push_back(v);
      r2.push_back(rr);
    }
  }
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) u(2, i) = -d * (1 - r2[i] / (R * R));
  HierarchicalSolver hs(fine, basis, 1e4);
  hs.set_cost_model(CostModel::calibrate(false, 200));
  Eigen::Matrix3Xd ref;
  Eigen::Vector3d f_ref = Eigen::Vector3d::Zero();
  std::printf("\npress of %zu vertices (depth %.1f mm, radius %.0f%% of the model), G = 10 kPa:\n", S.size(), d * 1e3,
              100 * R);
  std::ofstream csv;
  if (!csv_path.empty()) {
    csv.open(csv_path);
    if (!csv) {
      std::fprintf(stderr, "bench_hierarchical_levels: cannot write %s\n", csv_path.c_str());
      return 1;
    }
    csv << "model,vertices,level,s,rms_err_u,err_force,solve_ms,solve_p25_ms,solve_p75_ms\n";
  }
  std::printf("  %5s %6s %14s %22s %10s %10s\n", "level", "s", "RMS err u [%]", "set-up+solve [ms] (IQR)",
              "force [N]", "err f [%]");
  for (int l = L; l >= 0; --l) {
    hs.set_level(l);
    std::vector<double> t;
    HierarchicalSolver::Solved out;
    for (int k = 0; k < reps; ++k) {
      hs.solver(l).set_constraints({});
      hs.solver(l).set_inverse_cache(0);
      const auto t0 = Clock::now();
      out = hs.solve(S, u);
      t.push_back(1e3 * since(t0));
    }
    const Eigen::Matrix3Xd disp = hs.solver(l).displacements(out.solution);
    if (l == L) {
      ref = disp;
      f_ref = out.solution.force;
    }
    double e2 = 0, r2s = 0;
    for (int v : fine->free) {
      e2 += (disp.col(v) - ref.col(v)).squaredNorm();
      r2s += ref.col(v).squaredNorm();
    }
    const Stat st = stat(t);
    const double err_u = std::sqrt(e2 / r2s), err_f = (out.solution.force - f_ref).norm() / f_ref.norm();
    if (csv.is_open())
      csv << "nodule L" << L << "," << h.mesh.num_vertices() << "," << out.level << "," << out.solution.constrained.size()
          << "," << err_u << "," << err_f << "," << st.median << "," << st.lo << "," << st.hi << "\n";
    std::printf("  %5d %6zu %14.2f %9.3f (%.3f-%.3f) %10.3f %10.2f\n", out.level, out.solution.constrained.size(),
                100 * err_u, st.median, st.lo, st.hi, out.solution.force.z(), 100 * err_f);
  }
  (void)Lm;
  return 0;
}
