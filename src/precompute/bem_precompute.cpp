#include "deformable_gf/precompute/bem_precompute.h"

#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>

#include "bem_integrals.h"
#include "deformable_gf/model/model_health.h"
#include "deformable_gf/precompute/column_plan.h"
#include "deformable_gf/precompute/hierarchical_columns.h"
#include "deformable_gf/precompute/rbvp_setup.h"

extern "C" {
void dgetrf_(const int* m, const int* n, double* a, const int* lda, int* ipiv, int* info);
void dgetrs_(const char* trans, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info);
}

namespace deformable_gf {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int local_index(const TriangleMesh& m, int f, int v) {
  for (int a = 0; a < 3; ++a)
    if (m.faces(a, f) == v) return a;
  return -1;
}

// All element integrals for collocation vertex i: calls use(v, g, h) for every vertex
// v of every element (h is zero for v == i on i's own elements; see integrate_element).
template <class Use>
void for_row(const TriangleMesh& m, int i, double nu, Use&& use) {
  const Eigen::Vector3d x = m.vertices.col(i);
  for (int f = 0; f < m.num_faces(); ++f) {
    const auto I = bem::integrate_element(x, m.vertices.col(m.faces(0, f)), m.vertices.col(m.faces(1, f)),
                                          m.vertices.col(m.faces(2, f)), local_index(m, f, i), nu);
    for (int a = 0; a < 3; ++a) use(m.faces(a, f), I.g[a], I.h[a]);
  }
}

// Column block g_:j (3n x 3) of eq. B.2: the displacement kernel against phi_j, which
// lives on the faces around j only.
void g_column(const TriangleMesh& m, const std::vector<std::vector<int>>& star, int j, double nu,
              Eigen::Ref<Eigen::MatrixXd> out) {
  out.setZero();
  for (int i = 0; i < m.num_vertices(); ++i) {
    const Eigen::Vector3d x = m.vertices.col(i);
    for (int f : star[j]) {
      const auto I = bem::integrate_element(x, m.vertices.col(m.faces(0, f)), m.vertices.col(m.faces(1, f)),
                                            m.vertices.col(m.faces(2, f)), local_index(m, f, i), nu, false);
      out.middleRows<3>(3 * i) += I.g[local_index(m, f, j)];
    }
  }
}

std::vector<std::vector<int>> vertex_stars(const TriangleMesh& m) {
  std::vector<std::vector<int>> star(m.num_vertices());
  for (int f = 0; f < m.num_faces(); ++f)
    for (int a = 0; a < 3; ++a) star[m.faces(a, f)].push_back(f);
  return star;
}

}  // namespace

BemSolver::BemSolver(const TriangleMesh& unit, const std::vector<int>& fixed, double nu, const Fields* fields)
    : unit_(unit), nu_(nu), star_(vertex_stars(unit)) {
  const int n = unit.num_vertices(), N3 = 3 * n;
  is_fixed_.assign(n, 0);
  for (int v : fixed) is_fixed_.at(v) = 1;
  const std::vector<char>& is_fixed = is_fixed_;
  // A = [H_:free, -G_:fixed] (eq. B.5), unknowns ordered by vertex: u_v (free), p_v (fixed).
  auto t0 = std::chrono::steady_clock::now();
  lu_ = Eigen::MatrixXd::Zero(N3, N3);
  std::vector<int> fixed_index(n, -1);
  for (size_t k = 0; k < fixed.size(); ++k) fixed_index[fixed[k]] = static_cast<int>(k);
  const bool unit_support = fields && fields->unit_support;
  const Eigen::Index m = fields ? fields->p.cols() : 0;  // given fields, then the unit support ones
  field_rhs_ = Eigen::MatrixXd::Zero(N3, m + (unit_support ? 3 * static_cast<Eigen::Index>(fixed.size()) : 0));
#pragma omp parallel for schedule(dynamic, 4)
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d rowsum = Eigen::Matrix3d::Zero();
    for_row(unit, i, nu, [&](int v, const Eigen::Matrix3d& g, const Eigen::Matrix3d& h) {
      if (v != i) rowsum += h;
      if (!is_fixed[v]) {
        if (v != i) lu_.block<3, 3>(3 * i, 3 * v) += h;
        if (m) field_rhs_.block(3 * i, 0, 3, m) += g * fields->p.middleRows<3>(3 * v);
      } else {
        lu_.block<3, 3>(3 * i, 3 * v) -= g;
        if (v != i && m) field_rhs_.block(3 * i, 0, 3, m) -= h * fields->u.middleRows<3>(3 * v);
        if (v != i && unit_support) field_rhs_.block<3, 3>(3 * i, m + 3 * fixed_index[v]) -= h;
      }
    });
    if (!is_fixed[i]) {
      lu_.block<3, 3>(3 * i, 3 * i) = -rowsum;  // h_ii = c_i + hhat_ii by (B.6)
    } else {  // -h_ii times the support displacement
      if (m) field_rhs_.block(3 * i, 0, 3, m) += rowsum * fields->u.middleRows<3>(3 * i);
      if (unit_support) field_rhs_.block<3, 3>(3 * i, m + 3 * fixed_index[i]) += rowsum;
    }
  }
  assemble_seconds_ = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  ipiv_.resize(N3);
  int info = 0;
  dgetrf_(&N3, &N3, lu_.data(), &N3, ipiv_.data(), &info);
  if (info != 0)
    throw std::runtime_error("BEM system matrix is singular (LAPACK dgetrf info " + std::to_string(info) +
                             "): the fixed region does not hold the object, or the mesh is degenerate");
  factor_seconds_ = seconds_since(t0);
}

void BemSolver::solve_in_place(Eigen::MatrixXd& rhs) const {
  const int N3 = static_cast<int>(lu_.rows()), nrhs = static_cast<int>(rhs.cols());
  int info = 0;
  dgetrs_("N", &N3, &nrhs, lu_.data(), &N3, ipiv_.data(), rhs.data(), &N3, &info);
  if (info != 0) throw std::runtime_error("LAPACK dgetrs failed with info " + std::to_string(info));
}

Eigen::MatrixXd BemSolver::solve_fields() const {
  Eigen::MatrixXd z = field_rhs_;
  if (z.cols()) solve_in_place(z);
  return z;
}

Eigen::MatrixXd BemSolver::unit_columns(const std::vector<int>& vertices) const {
  std::vector<std::vector<std::pair<int, double>>> loads;
  for (int v : vertices) loads.push_back({{v, 1.0}});
  return load_columns(loads);
}

Eigen::MatrixXd BemSolver::load_columns(const std::vector<std::vector<std::pair<int, double>>>& loads) const {
  const int nb = static_cast<int>(loads.size());
  for (const auto& load : loads)
    for (const auto& jw : load)
      if (jw.first < 0 || jw.first >= unit_.num_vertices() || is_fixed_[jw.first])
        throw std::invalid_argument("BemSolver: a load on vertex " + std::to_string(jw.first) +
                                    ", which is not a free vertex");
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(lu_.rows(), 3 * nb);  // z = sum w G_:j e_k (u = 0 on the support)
#pragma omp parallel for schedule(dynamic, 1)
  for (int b = 0; b < nb; ++b) {
    if (loads[b].size() == 1 && loads[b][0].second == 1.0) {  // a point GF: G_:j itself
      g_column(unit_, star_, loads[b][0].first, nu_, rhs.middleCols<3>(3 * b));
      continue;
    }
    Eigen::MatrixXd g(lu_.rows(), 3);
    for (const auto& [j, w] : loads[b]) {
      g_column(unit_, star_, j, nu_, g);
      rhs.middleCols<3>(3 * b) += w * g;
    }
  }
  solve_in_place(rhs);
  return rhs;
}

Eigen::Matrix3Xd BemSolver::solve(const Eigen::Matrix3Xd& p) const {
  const int n = unit_.num_vertices();
  if (p.cols() != n) throw std::invalid_argument("BemSolver::solve: need one traction per vertex");
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(lu_.rows(), 1);
  Eigen::MatrixXd g(lu_.rows(), 3);
  for (int j = 0; j < n; ++j) {
    if (is_fixed_[j] || p.col(j).isZero()) continue;
    g_column(unit_, star_, j, nu_, g);
    z += g * p.col(j);
  }
  solve_in_place(z);
  return Eigen::Map<const Eigen::Matrix3Xd>(z.data(), 3, n);
}

GFModel precompute_bem(const TriangleMesh& surface_m, const std::vector<int>& fixed_in, double nu,
                       const BemOptions& opt, BemReport* report) {
  const int n = surface_m.num_vertices();
  const std::vector<int> fixed = checked_fixed_set(fixed_in, n);
  if (opt.block_vertices < 1) throw std::invalid_argument("block_vertices must be >= 1");
  check_precompute_input(surface_m, nu);
  // A floating part is no singular matrix to BEM's discretisation: refuse it here, as
  // FEM's factorisation would.
  check_support_holds(surface_m, fixed);
  BemReport local_report;
  BemReport& rep = report ? *report : local_report;
  rep.thin_parts = under_resolved_thin_parts(surface_m);
  double L = 1;
  const TriangleMesh unit = unit_surface(surface_m, &L);
  GFModel model = model_skeleton(unit, L, nu, fixed);
  ColumnPlan plan = opt.columns;
  const HierarchicalColumns hier = plan_hierarchical_columns(model, plan, opt.hierarchy, opt.hierarchical_level);
  apply_columns(model, plan);
  // Unit body force e_k (gamma = 1, G = 1): particular solution u_p = -x_k^2 / (2 (lambda + 2)) e_k,
  // sigma_p = -x_k / (lambda + 2) (lambda I + 2 e_k e_k^T), div sigma_p = -e_k. The homogeneous
  // remainder has u = -u_p on the support and p = -sigma_p n on the free surface.
  const double lambda = 2 * nu / (1 - 2 * nu);
  const Eigen::Matrix3Xd normals = vertex_normals(unit);
  BemSolver::Fields body;
  body.p.setZero(3 * n, 3);
  body.u.setZero(3 * n, 3);
  Eigen::MatrixXd particular_u = Eigen::MatrixXd::Zero(3 * n, 3), particular_p = particular_u;
  for (int v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) {
      const double xk = unit.vertices(k, v);
      Eigen::Matrix3d sigma = lambda * Eigen::Matrix3d::Identity();
      sigma(k, k) += 2;
      sigma *= -xk / (lambda + 2);
      particular_u(3 * v + k, k) = -xk * xk / (2 * (lambda + 2));
      particular_p.block<3, 1>(3 * v, k) = sigma * normals.col(v);
    }
  body.p = -particular_p;
  body.u = -particular_u;
  body.unit_support = opt.fixed_columns;
  const BemSolver solver(unit, fixed, nu, &body);
  {
    const Eigen::MatrixXd x = solver.solve_fields();  // 3 body-force fields, then the support DOFs
    model.gravity_pp.resize(3 * model.free.size(), 3);
    model.gravity_up.resize(3 * fixed.size(), 3);
    for (size_t f = 0; f < model.free.size(); ++f)
      model.gravity_pp.middleRows<3>(3 * f) = x.middleRows<3>(3 * model.free[f]) + particular_u.middleRows<3>(3 * model.free[f]);
    for (size_t u = 0; u < fixed.size(); ++u)
      model.gravity_up.middleRows<3>(3 * u) = x.middleRows<3>(3 * fixed[u]) + particular_p.middleRows<3>(3 * fixed[u]);
    if (opt.fixed_columns) {
      const Eigen::Index nu3 = 3 * static_cast<Eigen::Index>(fixed.size());
      Eigen::MatrixXd pu(3 * model.free.size(), nu3), uu(nu3, nu3);
      for (size_t f = 0; f < model.free.size(); ++f) pu.middleRows<3>(3 * f) = x.block(3 * model.free[f], 3, 3, nu3);
      for (size_t u = 0; u < fixed.size(); ++u) uu.middleRows<3>(3 * u) = x.block(3 * fixed[u], 3, 3, nu3);
      model.xi_pu = GFMatrix(pu, opt.precision);
      model.xi_uu = GFMatrix(uu, opt.precision);
    }
  }
  rep.assemble_seconds = solver.assemble_seconds();
  rep.factor_seconds = solver.factor_seconds();

  std::ostringstream details;
  details << "linear vertex-collocated triangles: " << n << " nodes, " << unit.num_faces()
          << " elements, Kelvin solution; LAPACK dgetrf LU of " << 3 * n << "x" << 3 * n;
  stamp_provenance(model, "bem", opt.source, details.str());
  model.reciprocal_gf = false;  // collocation BEM: reciprocal only up to discretisation error
  const auto t0 = std::chrono::steady_clock::now();
  const auto solve_block = [&](const std::vector<int>& block, Eigen::MatrixXd& pp, Eigen::MatrixXd& up) {
    std::vector<std::vector<std::pair<int, double>>> loads;
    for (int k : block) loads.push_back(hier.load(model, k));  // point GF, or (3.84) the hat's tractions
    const Eigen::MatrixXd x = solver.load_columns(loads);
    pp.resize(3 * model.free.size(), x.cols());
    up.resize(3 * fixed.size(), x.cols());
    for (size_t f = 0; f < model.free.size(); ++f) pp.middleRows<3>(3 * f) = x.middleRows<3>(3 * model.free[f]);
    for (size_t u = 0; u < fixed.size(); ++u) up.middleRows<3>(3 * u) = x.middleRows<3>(3 * fixed[u]);
    // Force balance of every column (model/model_health.h): the support tractions carry
    // the load's resultant sum_j w a_j e_k, in double before storage rounding.
    for (size_t b = 0; b < block.size(); ++b) {
      double resultant = 0;
      for (const auto& [j, w] : loads[b]) resultant += w * hier.point_areas(j);
      for (int k = 0; k < 3; ++k) {
        rep.force_imbalance.push_back(support_imbalance(model, resultant, k, up.col(3 * b + k)));
        rep.force_imbalance_vertex.push_back(block[b]);
      }
    }
  };
  const ColumnRunStats stats = run_columns(model, plan, opt.block_vertices, opt.precision, opt.progress, solve_block);
  rep.gf_columns = 3 * stats.computed;
  rep.resumed_columns = 3 * stats.resumed;
  rep.solve_seconds = seconds_since(t0);

  return model;
}

}  // namespace deformable_gf
