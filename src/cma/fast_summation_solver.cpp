#include "deformable_gf/cma/fast_summation_solver.h"

#include "deformable_gf/cma/constraint_ids.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace deformable_gf {
namespace {

std::shared_ptr<const WaveletGF> require_wavelet(const std::shared_ptr<const GFModel>& m) {
  if (!m) throw std::invalid_argument("FastSummationSolver: null model");
  if (!m->wavelet)
    throw std::invalid_argument("FastSummationSolver: the model has no wavelet GFs (compress it with gf_compress)");
  return m->wavelet;
}

std::shared_ptr<const GFModel> non_null(std::shared_ptr<const GFModel> m) {
  if (!m) throw std::invalid_argument("FastSummationSolver: null model");
  return m;
}

// The wavelet GFs must belong to this model and hierarchy; checked before the row space
// is built so that a wrong pairing gets a message that says so.
const WaveletGF* matching(const GFModel& m, const std::shared_ptr<const WaveletGF>& w, const SubdivisionHierarchy& h) {
  if (!w) throw std::invalid_argument("FastSummationSolver: no wavelet GFs");
  size_t rows = 0;
  bool free_only = true;
  for (const auto& d : w->domains_pp) {
    rows += d.size();
    for (int v : d) free_only = free_only && v >= 0 && v < m.num_vertices() && m.free_index[v] >= 0;
  }
  if (w->pp.cols() != static_cast<int>(m.free.size()) || rows != m.free.size() || !free_only ||
      w->levels != h.levels() || h.mesh.num_vertices() != m.num_vertices())
    throw std::invalid_argument("FastSummationSolver: the wavelet GFs (" + std::to_string(w->pp.cols()) + " columns, " +
                                std::to_string(w->levels) + " levels) were not made from this model (" +
                                std::to_string(m.free.size()) + " free vertices) and hierarchy (" +
                                std::to_string(h.levels()) + " levels)");
  return w.get();
}

}  // namespace

FastSummationSolver::FastSummationSolver(std::shared_ptr<const GFModel> model, const SubdivisionHierarchy& h,
                                         double shear_modulus_pa)
    : FastSummationSolver(model, require_wavelet(model), h, shear_modulus_pa) {}

FastSummationSolver::FastSummationSolver(std::shared_ptr<const GFModel> model, std::shared_ptr<const WaveletGF> w,
                                         const SubdivisionHierarchy& h, double shear_modulus_pa)
    : model_(non_null(std::move(model))),
      wavelet_(std::move(w)),
      w_(matching(*model_, wavelet_, h)),
      G_(shear_modulus_pa),
      rows_pp_(h, w_->domains_pp, model_->free_index, model_->areas, w_->options.wavelet),
      inv_([this](const std::vector<Eigen::Index>& r,
                  const std::vector<Eigen::Index>& c) { return capacitance_block(r, c); },
           PrincipalInverse::Options{}) {
  if (!(std::isfinite(G_) && G_ > 0))
    throw std::invalid_argument("shear modulus must be a positive number of pascals, got " + std::to_string(G_));
  const std::string problem = model_->validate();
  if (!problem.empty()) throw std::invalid_argument("FastSummationSolver: invalid model: " + problem);
  if (rows_pp_.size() != static_cast<int>(model_->free.size()) || w_->pp.cols() != rows_pp_.size())
    throw std::invalid_argument("FastSummationSolver: the wavelet GFs do not match the model's free vertices");
  if (model_->has_gravity()) gravity_wav_ = rows_pp_.forward(model_->gravity_pp);
  cache_.resize(model_->free.size());
}

const Eigen::Matrix3d& FastSummationSolver::gf_block(int i, int f) const {
  const int wr = rows_pp_.wavelet_row(i);
  const int d = rows_pp_.domain_of_row(wr), off = rows_pp_.offset(d);
  auto& col = cache_[f];
  if (col.empty()) col.resize(rows_pp_.domains().size());
  if (!col[d]) col[d] = std::make_unique<SelectiveReconstruction<Eigen::Matrix3d>>(&rows_pp_.domains()[d]);
  const SparseBlockColumns& c = w_->pp;
  const int32_t* b = c.row.data() + c.col_ptr[f];
  const int32_t* e = c.row.data() + c.col_ptr[f + 1];
  auto coef = [&](int pos) -> Eigen::Matrix3d {  // stored wavelet block, zero if thresholded
    const int32_t r = off + pos;
    const int32_t* it = std::lower_bound(b, e, r);
    if (it == e || *it != r) return Eigen::Matrix3d::Zero();
    return c.block(it - c.row.data()).cast<double>();
  };
  const size_t before = col[d]->memo_entries();
  const Eigen::Matrix3d& v = col[d]->value(wr - off, coef);
  const size_t added = col[d]->memo_entries() - before;
  ++counters_.block_requests;
  if (added) ++counters_.blocks_reconstructed;
  cache_entries_ += added;
  return v;
}

void FastSummationSolver::clear_cache() const {
  for (auto& col : cache_) col.clear();
  cache_entries_ = 0;
}

Eigen::MatrixXd FastSummationSolver::capacitance_block(const std::vector<Eigen::Index>& r,
                                                       const std::vector<Eigen::Index>& c) const {
  // M = E^T Xi E (3.57; C = -M), not area-scaled: thresholded GFs are not reciprocal (LU path).
  if (cache_entries_ > max_cache_) clear_cache();
  Eigen::MatrixXd out(r.size(), c.size());
  for (size_t j = 0; j < c.size(); ++j)
    for (size_t i = 0; i < r.size(); ++i)
      out(i, j) = gf_block(static_cast<int>(r[i] / 3), static_cast<int>(c[j] / 3))(r[i] % 3, c[j] % 3);
  return out;
}

void FastSummationSolver::set_constraints(const std::vector<int>& S) {
  Marks used(static_cast<size_t>(model_->num_vertices()));
  const std::vector<Eigen::Index> cols = scalar_indices(free_positions(*model_, S, "constrained", used));
  try {  // step 2: update the kept inverse (2.3) or refactor when most of the set changed
    inv_.change_to(cols);
  } catch (const SingularCapacitanceError& e) {
    throw with_vertices(e, S);
  }
  inv_.positions(cols, perm_);
  S_ = S;
  S_cols_ = cols;
}

void FastSummationSolver::add_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x,
                                      Eigen::VectorXd& acc) const {
  // sparse summation in the wavelet domain (3.60, 3.63): 9 flops... per nonzero block and load
  const SparseBlockColumns& c = w_->pp;
  for (size_t j = 0; j < cols.size(); ++j) {
    const double xj = x(j);
    if (xj == 0) continue;
    const int f = static_cast<int>(cols[j] / 3), a = static_cast<int>(cols[j] % 3);
    for (int64_t k = c.col_ptr[f]; k < c.col_ptr[f + 1]; ++k) {
      const float* bk = &c.blocks[9 * k + 3 * a];
      double* o = acc.data() + 3 * c.row[k];
      o[0] += xj * bk[0], o[1] += xj * bk[1], o[2] += xj * bk[2];
    }
  }
}

int FastSummationSolver::check_level(int level) const {
  const int L = rows_pp_.levels();
  if (level == -1) return L;
  if (level < 0 || level > L)
    throw std::invalid_argument("level " + std::to_string(level) + " is above the model's finest level " +
                                std::to_string(L) + " (or negative)");
  return level;
}

Eigen::VectorXd FastSummationSolver::reconstruct(Eigen::VectorXd& acc, int l) const {
  rows_pp_.inverse_in_place(acc, l);  // step 7 (3.64): one inverse FWT, stopped at level l
  Eigen::VectorXd out = Eigen::VectorXd::Zero(acc.size());
  for (int r = 0; r < rows_pp_.size(); ++r) {
    const int d = rows_pp_.domain_of_row(r);
    if (rows_pp_.domains()[d].level(r - rows_pp_.offset(d)) <= l)
      out.segment<3>(3 * rows_pp_.natural(r)) = acc.segment<3>(3 * r);
  }
  return out;
}

Eigen::VectorXd FastSummationSolver::sum_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x,
                                                 int level) const {
  const int l = check_level(level);
  if (x.size() != static_cast<Eigen::Index>(cols.size()))
    throw std::invalid_argument("sum_columns: " + std::to_string(x.size()) + " weights for " +
                                std::to_string(cols.size()) + " columns");
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(3 * rows_pp_.size());
  add_columns(cols, x, acc);
  return reconstruct(acc, l);
}

ContactSolution FastSummationSolver::solve(const Eigen::Matrix3Xd& u_S, const std::vector<int>& traction_ids,
                                           const Eigen::Matrix3Xd& tractions) const {
  const GFModel& m = *model_;
  const double L = m.length_scale_m;
  const Eigen::Index s = static_cast<Eigen::Index>(S_.size());
  if (u_S.cols() != s)
    throw std::invalid_argument("got " + std::to_string(u_S.cols()) + " displacements for " + std::to_string(s) +
                                " constrained vertices");
  if (!u_S.allFinite()) throw std::invalid_argument("prescribed displacement is not finite");
  Marks used(static_cast<size_t>(m.num_vertices()));
  for (int v : S_) used.test_and_set(static_cast<size_t>(v));
  const std::vector<Eigen::Index> T_cols = traction_columns(m, traction_ids, tractions, used);
  const Eigen::VectorXd pT = Eigen::Map<const Eigen::VectorXd>(tractions.data(), tractions.size()) / G_;

  Eigen::VectorXd lambda(3 * s);
  if (s > 0) {
    Eigen::VectorXd y = -Eigen::Map<const Eigen::VectorXd>(u_S.data(), u_S.size()) / L;
    if (!T_cols.empty() || !gamma_.isZero()) {
      // step 3: ~g1 in the wavelet domain; step 4: E^T W^-1 ~g1 at S, selectively
      Eigen::VectorXd g1 = Eigen::VectorXd::Zero(3 * rows_pp_.size());
      add_columns(T_cols, pT, g1);
      if (!gamma_.isZero()) g1 += gravity_wav_ * gamma_;
      std::vector<std::unique_ptr<SelectiveReconstruction<Eigen::Vector3d>>> rec(rows_pp_.domains().size());
      for (Eigen::Index i = 0; i < s; ++i) {
        const int wr = rows_pp_.wavelet_row(m.free_index[S_[i]]);
        const int d = rows_pp_.domain_of_row(wr), off = rows_pp_.offset(d);
        if (!rec[d]) rec[d] = std::make_unique<SelectiveReconstruction<Eigen::Vector3d>>(&rows_pp_.domains()[d]);
        y.segment<3>(3 * i) += rec[d]->value(wr - off, [&](int p) -> Eigen::Vector3d { return g1.segment<3>(3 * (off + p)); });
      }
    }
    // step 5: g2 = C^-1 (E^T v0) with C^-1 = -M^-1 (3.62)
    Eigen::VectorXd y_int(3 * s);
    for (Eigen::Index k = 0; k < 3 * s; ++k) y_int(perm_[k]) = y(k);
    const Eigen::VectorXd q = inv_.inverse() * y_int;
    for (Eigen::Index k = 0; k < 3 * s; ++k) lambda(k) = -q(perm_[k]);
  }
  ContactSolution sol;
  sol.constrained = S_;
  sol.load_columns = S_cols_;
  sol.load_columns.insert(sol.load_columns.end(), T_cols.begin(), T_cols.end());
  sol.loads.resize(3 * s + pT.size());
  sol.loads << lambda, pT;
  sol.body_force = gamma_;
  sol.tractions = Eigen::Map<const Eigen::Matrix3Xd>(lambda.data(), 3, s) * G_;
  add_contact_forces(m, sol);  // eqs. 2.5, 4.11
  return sol;
}

Eigen::Matrix3Xd FastSummationSolver::displacements(const ContactSolution& sol, int level) const {
  const GFModel& m = *model_;
  const int l = check_level(level);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(3 * rows_pp_.size());
  add_columns(sol.load_columns, sol.loads, acc);  // step 6 (3.63), with the loaded T columns of step 3
  if (!sol.body_force.isZero()) acc += gravity_wav_ * sol.body_force;
  const Eigen::VectorXd u_free = reconstruct(acc, l);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  for (size_t i = 0; i < m.free.size(); ++i) u.col(m.free[i]) = u_free.segment<3>(3 * i) * m.length_scale_m;
  return u;
}

void FastSummationSolver::set_gravity(const Eigen::Vector3d& g, double rho) {
  gamma_ = body_force_parameter(*model_, G_, g, rho);
}

}  // namespace deformable_gf
