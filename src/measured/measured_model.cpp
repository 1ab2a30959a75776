#include "deformable_gf/measured/measured_model.h"

#include "deformable_gf/model/model_health.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "deformable_gf/io/model_file.h"
#include "deformable_gf/measured/fixed_region.h"
#include "deformable_gf/measured/laplace_fill.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"
#include "deformable_gf/model/model_health.h"

namespace deformable_gf {

namespace {

// The vertex displacements [m] each press observed, as given or mapped from points;
// the pressed vertex's from the probe tip where the press has one (the cameras see
// least of the vertex under the probe, the robot knows where its tip is).
std::vector<std::vector<ObservedDisplacement>> observations(const TriangleMesh& rest_m, const ProbeMeasurements& m,
                                                            const PointMappingOptions& po) {
  std::unique_ptr<SurfaceRayCaster> caster;
  std::vector<std::vector<ObservedDisplacement>> out;
  for (const ProbePress& p : m.presses) {
    if (p.points_m.cols() == 0) {
      out.push_back(p.displacements);
    } else {
      if (!caster) caster = std::make_unique<SurfaceRayCaster>(rest_m, 1.0);
      out.push_back(map_points_to_vertices(*caster, p.points_m, po));
    }
    if (!p.has_tip) continue;
    std::vector<ObservedDisplacement>& seen = out.back();
    seen.erase(std::remove_if(seen.begin(), seen.end(), [&](const ObservedDisplacement& d) { return d.vertex == p.vertex; }),
               seen.end());
    seen.push_back({p.vertex, p.tip_m - rest_m.vertices.col(p.vertex)});
  }
  return out;
}

std::vector<int> checked_support(const std::vector<int>& given, int n) {
  std::vector<int> f = given;
  std::sort(f.begin(), f.end());
  f.erase(std::unique(f.begin(), f.end()), f.end());
  for (int v : f)
    if (v < 0 || v >= n) throw std::invalid_argument("fixed vertex " + std::to_string(v) + " is not in the mesh");
  return f;
}

// The uniform support traction that carries the load of a unit traction at j along k
// (force balance, model_health.h (c)): the measured data say nothing about how the
// support shares it, only that it carries the resultant.
void fill_support_columns(GFModel& model, const std::vector<int>& column_vertices, Eigen::MatrixXd& up) {
  double fixed_area = 0;
  for (int u : model.fixed) fixed_area += model.areas(u);
  for (size_t c = 0; c < column_vertices.size(); ++c) {
    const int j = column_vertices[c];
    for (int k = 0; k < 3; ++k)
      for (size_t u = 0; u < model.fixed.size(); ++u) up(3 * u + k, 3 * c + k) = -model.areas(j) / fixed_area;
  }
}

// "press 3 (line 17)": where the user finds it in the measurement file.
std::string press_name(const ProbePress& p) {
  return "press " + std::to_string(p.id) + (p.line > 0 ? " (line " + std::to_string(p.line) + ")" : "");
}

}  // namespace

GFModel estimate_measured_model(const TriangleMesh& rest_m, const ProbeMeasurements& m,
                                const MeasuredModelOptions& o, MeasuredModelReport* report_out) {
  MeasuredModelReport report;
  const int n = rest_m.num_vertices();
  const std::string mesh_problem = check_closed_manifold(rest_m);
  if (!mesh_problem.empty()) throw std::invalid_argument("rest mesh: " + mesh_problem);
  if (!(o.shear_modulus_pa > 0) || !std::isfinite(o.shear_modulus_pa))
    throw std::invalid_argument("the shear modulus must be a positive number of Pa");
  if (m.presses.empty()) throw std::invalid_argument("no presses");
  for (const ProbePress& p : m.presses)
    if (p.vertex < 0 || p.vertex >= n)
      throw std::invalid_argument(press_name(p) + " is at vertex " + std::to_string(p.vertex) + ", not in the rest mesh");

  // 1. observations
  const auto obs = observations(rest_m, m, o.points);
  for (size_t p = 0; p < obs.size(); ++p)
    if (obs[p].empty())
      throw std::invalid_argument(press_name(m.presses[p]) +
                                  " observes no vertex (no displacement, or no point near the rest surface)");
  // 2. support
  std::vector<int> fixed = checked_support(o.fixed, n);
  if (fixed.empty()) {
    if (!(o.fixed_threshold_m > 0))
      throw std::invalid_argument("no fixed region given and no threshold to detect one");
    fixed = detect_fixed_region(obs, m, n, o.fixed_threshold_m);
    report.fixed_detected = true;
    if (fixed.empty())
      throw std::invalid_argument("no fixed region detected: every observed vertex moved more than the threshold in some press");
  }
  if (static_cast<int>(fixed.size()) == n) throw std::invalid_argument("the fixed region is every vertex");
  std::vector<char> is_free(n, 1);
  for (int v : fixed) is_free[v] = 0;
  for (const ProbePress& p : m.presses)
    if (!is_free[p.vertex])
      throw std::invalid_argument(press_name(p) + " is at vertex " + std::to_string(p.vertex) +
                                  ", which is in the fixed region");

  // nondimensional (thesis 2.2.5): lengths / L, tractions / G
  Eigen::Vector3d lo, hi;
  bounding_box(rest_m, lo, hi);
  const double L = (hi - lo).maxCoeff();
  TriangleMesh unit = rest_m;
  unit.vertices /= L;
  const Eigen::VectorXd areas = vertex_areas(unit);
  const double G = o.shear_modulus_pa;

  // 3.-4. the pressed columns
  std::map<int, std::vector<int>> by_vertex;
  for (size_t p = 0; p < m.presses.size(); ++p) by_vertex[m.presses[p].vertex].push_back(static_cast<int>(p));
  // the columns over all vertices, one block of three per pressed or inferable vertex
  std::vector<char> has_column(n, 0);
  for (const auto& bv : by_vertex) has_column[bv.first] = 1;
  const SubdivisionHierarchy h = recover_subdivision_hierarchy(unit);
  const bool infer = o.infer_odd && h.levels() > 0;
  std::vector<int> slot(n, -1), blocks_of;
  for (const auto& bv : by_vertex) blocks_of.push_back(bv.first);
  if (infer)
    for (int k : inferable_vertices(h, is_free, has_column)) blocks_of.push_back(k);
  for (size_t s = 0; s < blocks_of.size(); ++s) slot[blocks_of[s]] = static_cast<int>(s);
  std::fill(has_column.begin(), has_column.end(), 0);
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(3 * n, 3 * blocks_of.size());
  std::vector<int> origin(n, -1);
  Eigen::Matrix3Xd sigma = Eigen::Matrix3Xd::Constant(3, n, -1);
  const Eigen::SparseMatrix<double> lap = uniform_laplacian(unit);
  for (const auto& [j, presses] : by_vertex) {
    MeasuredColumnReport cr;
    cr.vertex = j;
    cr.presses = static_cast<int>(presses.size());
    Eigen::Matrix3Xd P(3, presses.size());
    for (size_t q = 0; q < presses.size(); ++q)
      P.col(q) = m.presses[presses[q]].force_n / (G * L * L * areas(j));  // traction p^ = f^ / a^_j
    cr.rank = load_rank(P, o.fit.rank_tolerance);
    // per observed vertex: its displacement in each press at j
    std::vector<std::vector<std::pair<int, Eigen::Vector3d>>> seen(n);
    for (size_t q = 0; q < presses.size(); ++q)
      for (const ObservedDisplacement& d : obs[presses[q]]) seen[d.vertex].push_back({static_cast<int>(q), d.u_m / L});
    Eigen::MatrixXd blocks = Eigen::MatrixXd::Zero(n, 9);  // row i: Xi_ij, column-major 3x3
    std::vector<char> known(n, 0);
    Eigen::Array3d se2 = Eigen::Array3d::Zero();
    int se_rows = 0;
    double res2 = 0;
    for (int i = 0; i < n; ++i) {
      if (!is_free[i]) {
        known[i] = 1;  // the support: zero displacement
        continue;
      }
      if (seen[i].empty()) continue;
      Eigen::Matrix3Xd Pi(3, seen[i].size()), Ui(3, seen[i].size());
      for (size_t s = 0; s < seen[i].size(); ++s) {
        Pi.col(s) = P.col(seen[i][s].first);
        Ui.col(s) = seen[i][s].second;
      }
      if (load_rank(Pi, o.fit.rank_tolerance) < cr.rank) continue;  // seen in too few directions: fill
      const BlockFit fit = fit_block(Pi, Ui, o.fit);
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) blocks(i, 3 * c + r) = fit.block(r, c);
      known[i] = 1;
      ++cr.observed_rows;
      cr.rejected += fit.rejected;
      res2 += fit.residual_rms * fit.residual_rms;
      if (fit.sigma >= 0) {
        se2 += fit.column_std_error.array().square();
        ++se_rows;
      }
    }
    cr.residual_rms_m = cr.observed_rows ? L * std::sqrt(res2 / cr.observed_rows) : 0;
    for (int i = 0; i < n; ++i) cr.filled_rows += is_free[i] && !known[i];
    if (o.laplace_fill) report.unreachable_rows += laplace_fill(lap, known, blocks);
    for (int i = 0; i < n; ++i)
      if (is_free[i])
        for (int c = 0; c < 3; ++c)
          for (int r = 0; r < 3; ++r) xi(3 * i + r, 3 * slot[j] + c) = blocks(i, 3 * c + r);
    has_column[j] = 1;
    origin[j] = static_cast<int>(cr.rank == 3 ? MeasuredColumnOrigin::Probed : MeasuredColumnOrigin::ProbedPartial);
    if (se_rows) sigma.col(j) = (se2 / se_rows).sqrt().matrix();
    if (cr.rank < 3)
      report.warnings.push_back("vertex " + std::to_string(j) + " was pressed in " + std::to_string(cr.rank) +
                                " independent direction(s): only the response to loads in their span is estimated");
    report.pressed.push_back(cr);
  }

  // 5. odd vertices (6.2.3)
  if (infer) {
    report.inferred = infer_odd_columns(h, areas, is_free, o.odd, slot, xi, has_column);
    for (int k : report.inferred) {
      origin[k] = static_cast<int>(MeasuredColumnOrigin::Inferred);
      const auto [k1, k2] = h.parent_edge[k];
      for (int c = 0; c < 3; ++c)  // the parents' estimation uncertainty (not the interpolation error)
        sigma(c, k) = sigma(c, k1) >= 0 && sigma(c, k2) >= 0
                          ? std::sqrt(0.5 * (sigma(c, k1) * sigma(c, k1) + sigma(c, k2) * sigma(c, k2)))
                          : -1;
    }
  }

  // the model
  GFModel model;
  model.mesh = unit;
  model.length_scale_m = L;
  model.poisson_ratio = o.poisson_ratio;
  model.fixed = fixed;
  for (int v = 0; v < n; ++v)
    if (is_free[v]) model.free.push_back(v);
  model.areas = areas;
  if (h.levels() > 0) model.vertex_level = h.vertex_level;
  std::vector<int> cols;
  for (int v : model.free)
    if (has_column[v]) cols.push_back(v);
  if (cols.size() != model.free.size()) model.columns = cols;
  derive_indices(model);
  const Eigen::Index np = static_cast<Eigen::Index>(model.free.size()), nu = static_cast<Eigen::Index>(fixed.size());
  const Eigen::Index nc = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd pp(3 * np, 3 * nc), up = Eigen::MatrixXd::Zero(3 * nu, 3 * nc);
  std::vector<Eigen::Index> stored;
  model.column_uncertainty.resize(3 * nc);
  for (Eigen::Index c = 0; c < nc; ++c) {
    const int j = cols[c];
    for (Eigen::Index r = 0; r < np; ++r) pp.block<3, 3>(3 * r, 3 * c) = xi.block<3, 3>(3 * model.free[r], 3 * slot[j]);
    for (int k = 0; k < 3; ++k) stored.push_back(3 * model.free_index()[j] + k);
    model.column_uncertainty.segment<3>(3 * c) = sigma.col(j);
    model.column_origin.push_back(origin[j]);
  }
  fill_support_columns(model, cols, up);
  if (model.columns.empty()) {
    model.xi_pp = GFMatrix(pp, o.precision);
    model.xi_up = GFMatrix(up, o.precision);
  } else if (o.precision == GFPrecision::Float64) {
    model.xi_pp = GFMatrix::with_columns(pp, stored, 3 * np);
    model.xi_up = GFMatrix::with_columns(up, stored, 3 * np);
  } else {
    model.xi_pp = GFMatrix::with_columns(Eigen::MatrixXf(pp.cast<float>()), stored, 3 * np);
    model.xi_up = GFMatrix::with_columns(Eigen::MatrixXf(up.cast<float>()), stored, 3 * np);
  }
  model.reciprocal_gf = false;  // measured: no Maxwell-Betti symmetry to rely on (LU path)
  if (o.reciprocal) report.raised_eigenvalues = symmetrise_compliance(model).raised;
  char when[32];
  const std::time_t t = std::time(nullptr);
  std::strftime(when, sizeof(when), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  std::ostringstream details;
  details << m.presses.size() << " presses at " << by_vertex.size() << " vertices, " << report.inferred.size()
          << " odd vertices inferred (" << (o.odd == OddInference::Shifted ? "shifted" : "linear")
          << "), support " << (report.fixed_detected ? "detected" : "given") << " (" << fixed.size()
          << " vertices), nondimensional with shear_modulus_pa=" << G;
  if (o.reciprocal) details << ", made reciprocal and definite (" << report.raised_eigenvalues << " eigenvalues raised)";
  model.provenance.method = kMeasuredMethod;
  model.provenance.mesh_hash = mesh_hash(model.mesh, model.fixed);
  model.provenance.tool_version = tool_version();
  model.provenance.created_utc = when;
  model.provenance.source = o.source;
  model.provenance.details = details.str();
  try {
    model = build_model(std::move(model));
  } catch (const std::invalid_argument& e) {
    throw std::logic_error(std::string("estimated model: ") + e.what());
  }
  report.fixed = fixed;
  if (report_out) *report_out = std::move(report);
  return model;
}

Eigen::MatrixXd all_vertex_gf(const GFModel& model) {
  const int n = model.num_vertices();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  const Eigen::MatrixXd pp = model.xi_pp.to_double();
  for (size_t c = 0; c < model.free.size(); ++c) {
    if (!model.has_column(model.free[c])) continue;
    for (size_t r = 0; r < model.free.size(); ++r)
      out.block<3, 3>(3 * model.free[r], 3 * model.free[c]) = pp.block<3, 3>(3 * r, 3 * c);
  }
  return out;
}

}  // namespace deformable_gf
