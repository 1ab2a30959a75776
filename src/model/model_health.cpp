#include "deformable_gf/model/model_health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <variant>

extern "C" {  // LAPACK (OpenBLAS), as capacitance/principal_inverse.cpp
void dpotrf_(const char* uplo, const int* n, double* a, const int* lda, int* info);
void dsyevr_(const char* jobz, const char* range, const char* uplo, const int* n, double* a, const int* lda,
             const double* vl, const double* vu, const int* il, const int* iu, const double* abstol, int* m,
             double* w, double* z, const int* ldz, int* isuppz, double* work, const int* lwork, int* iwork,
             const int* liwork, int* info);
}

namespace deformable_gf {
namespace {

// Free positions of the set, validated: every vertex free, with a column, once.
std::vector<int> set_positions(const GFModel& m, const std::vector<int>& vertices) {
  if (vertices.empty()) return m.column_positions();
  std::vector<int> pos;
  std::vector<char> seen(m.num_vertices(), 0);
  for (int v : vertices) {
    if (!m.is_free(v))
      throw std::invalid_argument("model health: vertex " + std::to_string(v) + " is not a free vertex of the model");
    if (!m.has_column(v))
      throw std::invalid_argument("model health: vertex " + std::to_string(v) + " has no GF column");
    if (seen[v]++) throw std::invalid_argument("model health: vertex " + std::to_string(v) + " is given twice");
    pos.push_back(m.free_index()[v]);
  }
  return pos;
}

// Entries of a GF block, from the model's dense block or through `g`.
Eigen::MatrixXd gathered(const GFMatrix& block, const HealthOptions::Gather& g, const std::vector<Eigen::Index>& rows,
                         const std::vector<Eigen::Index>& cols) {
  if (!g) return block.gather(rows, cols);
  Eigen::MatrixXd out(rows.size(), cols.size());
  g(rows, cols, out);
  return out;
}

// M(rows, cols) = Xi_pp(rows, cols) D_a^-1: displacement per unit nodal force.
Eigen::MatrixXd compliance(const GFModel& m, const std::vector<Eigen::Index>& rows,
                           const std::vector<Eigen::Index>& cols, const HealthOptions::Gather& g = {}) {
  Eigen::MatrixXd out = gathered(m.xi_pp, g, rows, cols);
  for (size_t j = 0; j < cols.size(); ++j) out.col(j) /= m.areas(m.free[cols[j] / 3]);
  return out;
}

void symmetrise(Eigen::MatrixXd& a) {
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = j + 1; i < a.rows(); ++i) a(i, j) = a(j, i) = 0.5 * (a(i, j) + a(j, i));
}

// Eigenvalues (ascending) of the symmetric `a` (destroyed), and eigenvectors into `z` if given.
Eigen::VectorXd symmetric_eigen(Eigen::MatrixXd& a, Eigen::MatrixXd* z) {
  const int n = static_cast<int>(a.rows());
  Eigen::VectorXd w(std::max(n, 1));
  if (n == 0) return Eigen::VectorXd();
  const char jobz = z ? 'V' : 'N', range = 'A', uplo = 'L';
  const double vl = 0, vu = 0, abstol = 0;  // 0: LAPACK's default tolerance
  const int il = 1, iu = n;
  int found = 0, info = 0, lwork = -1, liwork = -1, iwork_query = 0;
  double work_query = 0;
  if (z) z->resize(n, n);
  double* zp = z ? z->data() : &work_query;
  const int ldz = z ? n : 1;
  std::vector<int> isuppz(2 * static_cast<size_t>(n));
  dsyevr_(&jobz, &range, &uplo, &n, a.data(), &n, &vl, &vu, &il, &iu, &abstol, &found, w.data(), zp, &ldz,
          isuppz.data(), &work_query, &lwork, &iwork_query, &liwork, &info);
  lwork = static_cast<int>(work_query);
  liwork = iwork_query;
  std::vector<double> work(static_cast<size_t>(std::max(lwork, 1)));
  std::vector<int> iwork(static_cast<size_t>(std::max(liwork, 1)));
  zp = z ? z->data() : zp;
  dsyevr_(&jobz, &range, &uplo, &n, a.data(), &n, &vl, &vu, &il, &iu, &abstol, &found, w.data(), zp, &ldz,
          isuppz.data(), work.data(), &lwork, iwork.data(), &liwork, &info);
  if (info != 0 || found != n)
    throw std::runtime_error("model health: LAPACK dsyevr failed (info " + std::to_string(info) + ")");
  return w;
}

double frobenius_asymmetry(const Eigen::MatrixXd& rows_part, const Eigen::MatrixXd& cols_part_t) {
  const double den = rows_part.norm();
  return den > 0 ? (rows_part - cols_part_t).norm() / den : 0.0;
}

// A random subset of `count` of `positions`, in ascending order.
std::vector<int> random_subset(std::vector<int> positions, size_t count, std::mt19937& rng) {
  std::shuffle(positions.begin(), positions.end(), rng);
  positions.resize(std::min(count, positions.size()));
  std::sort(positions.begin(), positions.end());
  return positions;
}

std::string sci(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", x);
  return b;
}

void finding(ModelHealth& h, HealthVerdict level, const std::string& text) {
  h.findings.push_back(text);
  if (level > h.verdict) h.verdict = level;
}

double condition_floor(const GFModel& m, const HealthOptions& o) {
  if (o.condition_warning > 0) return o.condition_warning;
  return 16.0 * (m.xi_pp.precision() == GFPrecision::Float32 ? 0x1p-24 : 0x1p-53);
}

}  // namespace

const char* verdict_name(HealthVerdict v) {
  switch (v) {
    case HealthVerdict::Healthy: return "healthy";
    case HealthVerdict::Warnings: return "warnings";
    case HealthVerdict::Indefinite: return "indefinite";
  }
  return "?";
}

double support_imbalance(const GFModel& m, double resultant, int axis, const Eigen::Ref<const Eigen::VectorXd>& up) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  sum(axis) = resultant;  // the applied resultant a_j e_k
  for (size_t u = 0; u < m.fixed.size(); ++u) sum += m.areas(m.fixed[u]) * up.segment<3>(3 * u);
  return sum.norm() / std::abs(resultant);
}

std::vector<double> column_force_imbalance(const GFModel& m, const std::vector<int>& vertices,
                                           const HealthOptions::Gather& gather_up) {
  const std::vector<int> pos = set_positions(m, vertices);
  const std::vector<Eigen::Index> cols = scalar_indices(pos);
  std::vector<Eigen::Index> rows(3 * m.fixed.size());
  std::iota(rows.begin(), rows.end(), 0);
  std::vector<double> out(cols.size());
  const Eigen::Index batch = 256;  // bounded memory: 3|fixed| x batch at a time
  for (size_t c0 = 0; c0 < cols.size(); c0 += batch) {
    const std::vector<Eigen::Index> part(cols.begin() + c0, cols.begin() + std::min(cols.size(), c0 + batch));
    const Eigen::MatrixXd up = gathered(m.xi_up, gather_up, rows, part);
    for (size_t c = 0; c < part.size(); ++c)
      out[c0 + c] = support_imbalance(m, m.areas(m.free[part[c] / 3]), static_cast<int>(part[c] % 3), up.col(c));
  }
  return out;
}

ImbalanceSummary summarize_imbalance(const std::vector<double>& imbalance) {
  ImbalanceSummary s;
  if (imbalance.empty()) return s;
  s.worst = static_cast<int>(std::max_element(imbalance.begin(), imbalance.end()) - imbalance.begin());
  s.max = imbalance[s.worst];
  std::vector<double> sorted = imbalance;
  const size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  s.median = sorted[mid];
  if (sorted.size() % 2 == 0) s.median = 0.5 * (s.median + *std::max_element(sorted.begin(), sorted.begin() + mid));
  return s;
}

ModelHealth model_health(const GFModel& m, const HealthOptions& o) {
  const std::string problem = m.validate();
  if (!problem.empty()) throw std::invalid_argument("model health: invalid model: " + problem);
  const std::vector<int> pos = set_positions(m, o.vertices);
  if (pos.empty()) throw std::invalid_argument("model health: the contactable set is empty");
  ModelHealth h;
  h.declared_reciprocal = m.reciprocal();
  h.vertices = static_cast<int>(pos.size());
  h.size = 3 * h.vertices;
  const std::vector<Eigen::Index> S = scalar_indices(pos);
  std::mt19937 rng(o.seed);
  const bool whole = h.size <= o.exact_limit;
  auto subset_eigen = [&]() {  // the eigenvalues of a random principal submatrix
    const std::vector<Eigen::Index> sub = scalar_indices(random_subset(pos, static_cast<size_t>(std::max<Eigen::Index>(1, o.eigen_limit / 3)), rng));
    Eigen::MatrixXd a = compliance(m, sub, sub, o.gather_pp);
    symmetrise(a);
    h.eig_size = a.rows();
    return symmetric_eigen(a, nullptr);
  };
  Eigen::VectorXd eig;
  if (whole) {
    Eigen::MatrixXd M = compliance(m, S, S, o.gather_pp);
    h.asymmetry = frobenius_asymmetry(M, M.transpose());
    h.asymmetry_rows = h.size;
    symmetrise(M);
    if (h.size <= o.eigen_limit) {
      h.eig_size = h.size;
      eig = symmetric_eigen(M, nullptr);
    } else {
      h.cholesky = cholesky_certifies(M) ? ModelHealth::Certificate::PositiveDefinite
                                        : ModelHealth::Certificate::NotPositiveDefinite;
      M.resize(0, 0);
      eig = subset_eigen();
    }
  } else {
    // rows R of M against the same entries read as columns: M(R, S) vs M(S, R)^T
    std::vector<Eigen::Index> R = S;
    std::shuffle(R.begin(), R.end(), rng);
    R.resize(static_cast<size_t>(std::min<Eigen::Index>(o.sample_rows, h.size)));
    std::sort(R.begin(), R.end());
    h.asymmetry = frobenius_asymmetry(compliance(m, R, S, o.gather_pp), compliance(m, S, R, o.gather_pp).transpose());
    h.asymmetry_rows = static_cast<Eigen::Index>(R.size());
    eig = subset_eigen();
  }
  h.eig_min = eig(0);
  h.eig_max = eig(eig.size() - 1);
  h.negative_eigenvalues = static_cast<int>((eig.array() < 0).count());

  if (o.force_balance) {
    if (m.fixed.empty() || (!o.gather_up && m.xi_up.rows() != 3 * static_cast<Eigen::Index>(m.fixed.size()))) {
      h.force_balance_missing = "the model has no support tractions Xi_up";
    } else {
      const std::vector<double> imb = column_force_imbalance(m, o.vertices, o.gather_up);
      const ImbalanceSummary s = summarize_imbalance(imb);
      h.has_force_balance = true;
      h.balance_columns = static_cast<int>(imb.size());
      h.imbalance_median = s.median;
      h.imbalance_max = s.max;
      h.imbalance_worst_vertex = m.free[S[s.worst] / 3];
    }
  }

  // verdict
  const std::string of = h.eig_size == h.size ? "" : " (on a random principal submatrix of size " + std::to_string(h.eig_size) + ")";
  if (h.eig_min <= 0)
    finding(h, HealthVerdict::Indefinite,
            "the symmetric part of the compliance is not positive definite" + of + ": smallest eigenvalue " +
                sci(h.eig_min) + " against largest " + sci(h.eig_max) + ", " + std::to_string(h.negative_eigenvalues) +
                " negative; some load patterns have negative compliance (energy gain in a haptic loop)");
  if (h.cholesky == ModelHealth::Certificate::NotPositiveDefinite)
    finding(h, HealthVerdict::Indefinite,
            "the Cholesky factorisation of the symmetric part of the whole compliance block fails: not positive definite");
  if (h.eig_min > 0 && h.eig_min < condition_floor(m, o) * h.eig_max)
    finding(h, HealthVerdict::Warnings, "the compliance is ill-conditioned beyond the GF storage: smallest eigenvalue " +
                                            sci(h.eig_min) + " against largest " + sci(h.eig_max));
  if (h.eig_size < h.size && h.cholesky != ModelHealth::Certificate::PositiveDefinite && h.eig_min > 0)
    finding(h, HealthVerdict::Warnings,
            "positive definiteness is not certified for the whole set (" + std::to_string(h.size) +
                " scalars above the exact limit): only a principal submatrix was examined");
  if (h.asymmetry > o.asymmetry_warning)
    finding(h, HealthVerdict::Warnings,
            "the compliance is not reciprocal (Maxwell-Betti): relative asymmetry " + sci(h.asymmetry) + " above " +
                sci(o.asymmetry_warning) +
                (h.declared_reciprocal ? "; yet the model declares its GFs reciprocal (reciprocal_gf), so the capacitance "
                                         "would use Cholesky on one triangle of a nonsymmetric matrix"
                                       : ""));
  if (h.has_force_balance && h.imbalance_max > o.imbalance_warning)
    finding(h, HealthVerdict::Warnings,
            "the support reactions do not balance the unit loads: largest relative imbalance " + sci(h.imbalance_max) +
                " (vertex " + std::to_string(h.imbalance_worst_vertex) + "), median " + sci(h.imbalance_median) +
                ", above " + sci(o.imbalance_warning));
  return h;
}

std::string health_report(const ModelHealth& h) {
  std::ostringstream s;
  s << "health          " << verdict_name(h.verdict) << " (contactable set: " << h.vertices << " vertices, "
    << h.size << " scalar columns)\n";
  s << "reciprocity     ||M - M^T||_F / ||M||_F = " << sci(h.asymmetry) << ", M = Xi_SS D_a^-1"
    << (h.asymmetry_rows == h.size ? " (exact)" : " (on " + std::to_string(h.asymmetry_rows) + " random rows)")
    << (h.declared_reciprocal ? "; declared reciprocal (Cholesky path)" : "; not declared reciprocal (LU path)") << "\n";
  s << "compliance      symmetric part: smallest eigenvalue " << sci(h.eig_min) << ", largest " << sci(h.eig_max)
    << ", " << h.negative_eigenvalues << " negative"
    << (h.eig_size == h.size ? " (all eigenvalues)"
                             : " (random principal submatrix of size " + std::to_string(h.eig_size) + ")");
  if (h.cholesky == ModelHealth::Certificate::PositiveDefinite) s << "; Cholesky of the whole set: positive definite";
  if (h.cholesky == ModelHealth::Certificate::NotPositiveDefinite) s << "; Cholesky of the whole set: fails";
  s << "\n";
  if (h.has_force_balance)
    s << "force balance   relative imbalance of the support reactions per unit load: median " << sci(h.imbalance_median)
      << ", max " << sci(h.imbalance_max) << " (vertex " << h.imbalance_worst_vertex << "; " << h.balance_columns
      << " columns)\n";
  else if (!h.force_balance_missing.empty())
    s << "force balance   not measured: " << h.force_balance_missing << "\n";
  for (const std::string& f : h.findings) s << "finding         " << f << "\n";
  return s.str();
}

IndefinitePolicy parse_indefinite_policy(const std::string& name) {
  if (name == "refuse") return IndefinitePolicy::Refuse;
  if (name == "symmetrize" || name == "symmetrise") return IndefinitePolicy::Symmetrize;
  throw std::invalid_argument("must be 'refuse' or 'symmetrize', got '" + name + "'");
}

Eigen::MatrixXd compliance_block(const GFModel& m, const std::vector<int>& vertices) {
  const std::vector<Eigen::Index> S = scalar_indices(set_positions(m, vertices));
  return compliance(m, S, S);
}

bool cholesky_certifies(Eigen::MatrixXd& a) {
  if (a.rows() != a.cols()) throw std::invalid_argument("cholesky_certifies: the matrix is not square");
  const int n = static_cast<int>(a.rows());
  int info = 0;
  const char uplo = 'L';
  dpotrf_(&uplo, &n, a.data(), &n, &info);
  return info == 0;
}

Eigen::VectorXd symmetric_part_eigenvalues(Eigen::MatrixXd a) {
  if (a.rows() != a.cols()) throw std::invalid_argument("symmetric_part_eigenvalues: the matrix is not square");
  symmetrise(a);
  return symmetric_eigen(a, nullptr);
}

SymmetrisedCompliance symmetrise_compliance(GFModel& m, const HealthOptions& o) {
  if (m.wavelet) throw std::runtime_error("cannot symmetrise a wavelet-compressed model");
  const std::vector<int> pos = set_positions(m, o.vertices);
  const std::vector<Eigen::Index> S = scalar_indices(pos);
  if (static_cast<Eigen::Index>(S.size()) > o.eigen_limit)
    throw std::runtime_error("cannot symmetrise: the contactable set (" + std::to_string(S.size()) +
                             " scalars) is above the eigenvalue limit " + std::to_string(o.eigen_limit));
  Eigen::MatrixXd M = compliance(m, S, S);
  symmetrise(M);
  Eigen::MatrixXd V;
  Eigen::VectorXd w = symmetric_eigen(M, &V);
  const double floor = condition_floor(m, o) * w(w.size() - 1);
  SymmetrisedCompliance out;
  out.size = static_cast<Eigen::Index>(S.size());
  for (Eigen::Index i = 0; i < w.size() && out.lambda_plus == 0; ++i)
    if (w(i) > floor) out.lambda_plus = w(i);
  if (!(out.lambda_plus > 0)) throw std::runtime_error("cannot symmetrise: no positive eigenvalue");
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (w(i) < out.lambda_plus) w(i) = out.lambda_plus, ++out.raised;
  const Eigen::MatrixXd fixed_m = V * w.asDiagonal() * V.transpose();
  // write M~ D_a back into the stored columns of Xi_pp (a copy, then the block replaced)
  std::vector<Eigen::Index> held;
  for (Eigen::Index c = 0; c < m.xi_pp.cols(); ++c)
    if (m.xi_pp.slot(c) >= 0) held.push_back(c);
  GFMatrix replaced = std::visit(
      [&](const auto& stored_in) {
        auto stored = stored_in;
        using Scalar = typename std::decay_t<decltype(stored)>::Scalar;
        for (size_t j = 0; j < S.size(); ++j) {
          const Eigen::Index slot = m.xi_pp.slot(S[j]);
          const double a = m.areas(m.free[S[j] / 3]);
          for (size_t i = 0; i < S.size(); ++i) stored(S[i], slot) = static_cast<Scalar>(fixed_m(i, j) * a);
        }
        return m.xi_pp.all_columns_stored() ? GFMatrix(std::move(stored))
                                            : GFMatrix::with_columns(std::move(stored), held, m.xi_pp.cols());
      },
      m.xi_pp.data());
  m.xi_pp = std::move(replaced);
  return out;
}

RenderingCheck check_model_health_for_rendering(GFModel& m, IndefinitePolicy policy, const HealthOptions& o) {
  const ModelHealth h = model_health(m, o);
  RenderingCheck out;
  out.verdict = h.verdict;
  const std::string report = health_report(h);
  out.report = report;
  if (h.verdict != HealthVerdict::Indefinite) return out;
  if (policy == IndefinitePolicy::Refuse)
    throw std::runtime_error("the model's compliance is indefinite; refused before rendering forces from it\n" + report);
  if (m.wavelet && m.xi_pp.cols() == 0) {
    // No dense block to replace: the solver symmetrises what it gathers, and its Cholesky
    // certifies the set actually in contact (Cauchy interlacing does not help here: the
    // whole set is what is indefinite).
    m.render_symmetric_part = true;
    out.symmetrised = true;
    out.report = report +
                 "symmetrised     rendered from the symmetric part of the compressed compliance Xi_SS D_a^-1, "
                 "entry by entry; each contact set's capacitance is certified positive definite by its Cholesky "
                 "factorisation as it is factored or updated, and a set that is not raises the own compliances of "
                 "the constrained vertices by the least fraction that makes it definite (definiteness softening)\n";
    return out;
  }
  SymmetrisedCompliance sc;
  try {
    sc = symmetrise_compliance(m, o);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + "\n" + report);
  }
  std::ostringstream s;
  s << report << "symmetrised     the contactable block Xi_SS of Xi_pp (" << sc.size << "x" << sc.size
    << ") replaced by M~ D_a: M~ the symmetric part of Xi_SS D_a^-1 with " << sc.raised
    << " eigenvalues raised to the smallest positive one, " << sci(sc.lambda_plus) << "\n";
  out.symmetrised = true;
  out.report = s.str();
  return out;
}

}  // namespace deformable_gf
