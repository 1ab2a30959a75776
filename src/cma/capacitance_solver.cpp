#include "deformable_gf/cma/capacitance_solver.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace deformable_gf {
namespace {

std::vector<int> free_positions(const GFModel& m, const std::vector<int>& ids, const char* what,
                                std::vector<char>& used) {
  std::vector<int> pos;
  pos.reserve(ids.size());
  for (int v : ids) {
    if (v < 0 || v >= m.num_vertices())
      throw std::invalid_argument(std::string(what) + " vertex id " + std::to_string(v) +
                                  " is out of range [0, " + std::to_string(m.num_vertices()) + ")");
    if (m.free_index[v] < 0)
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " is fixed by the support and cannot be constrained or loaded");
    if (used[v]++)
      throw std::invalid_argument(std::string(what) + " vertex " + std::to_string(v) +
                                  " appears more than once");
    pos.push_back(m.free_index[v]);
  }
  return pos;
}

// The matrix whose principal submatrices are inverted: Xi_SS, or for reciprocal
// models the SPD Xi_SS D_a^-1 (columns scaled by 1 / a_j).
Eigen::MatrixXd capacitance_block(const GFModel& m, const std::vector<Eigen::Index>& r,
                                  const std::vector<Eigen::Index>& c) {
  Eigen::MatrixXd b = m.xi_pp.gather(r, c);
  if (m.reciprocal())
    for (size_t j = 0; j < c.size(); ++j) b.col(j) /= m.areas(m.free[c[j] / 3]);
  return b;
}

PrincipalInverse::Options inverse_options(const GFModel& m) {
  PrincipalInverse::Options o;
  o.symmetric_positive_definite = m.reciprocal();
  return o;
}

}  // namespace

CapacitanceSolver::CapacitanceSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa)
    : model_(std::move(model)),
      G_(shear_modulus_pa),
      inv_(
          [m = model_.get()](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c) {
            return capacitance_block(*m, r, c);
          },
          model_ ? inverse_options(*model_) : PrincipalInverse::Options{}) {
  if (!model_) throw std::invalid_argument("CapacitanceSolver: null model");
  if (!(std::isfinite(G_) && G_ > 0))
    throw std::invalid_argument("shear modulus must be a positive number of pascals, got " +
                                std::to_string(G_));
  const std::string problem = model_->validate();
  if (!problem.empty()) throw std::invalid_argument("CapacitanceSolver: invalid model: " + problem);
}

void CapacitanceSolver::set_constraints(const std::vector<int>& S) {
  std::vector<char> used(model_->num_vertices(), 0);
  const std::vector<Eigen::Index> cols = scalar_indices(free_positions(*model_, S, "constrained", used));
  // Start from whichever is predicted cheapest (thesis 2.3.7-2.3.8): the current
  // inverse, a cached inverse of this or a nearby set, or a fresh inversion.
  const std::vector<Eigen::Index> before_I = inv_.indices();
  std::vector<Eigen::Index> sorted_before = before_I, sorted_cols = cols;
  std::sort(sorted_before.begin(), sorted_before.end());
  std::sort(sorted_cols.begin(), sorted_cols.end());
  const bool same_set = sorted_before == sorted_cols;  // only the order differs: nothing to do
  const InverseCache::Entry* exact = (!same_set && cache_) ? cache_->find_exact(cols) : nullptr;
  try {
    if (exact) {
      inv_.assign(exact->order, exact->inverse);
    } else if (!same_set) {
      const double fresh = inv_.predicted_refactor_seconds(cols.size());
      double best = before_I.empty() ? fresh : std::min(fresh, inv_.predicted_update_seconds(before_I, cols));
      double near = 0;
      const InverseCache::Entry* start = cache_ ? cache_->best_start(cols, inv_, best, &near) : nullptr;
      PrincipalInverse backup = inv_;  // restored if the update below fails
      if (start) {
        inv_.assign(start->order, start->inverse);
        cache_->count_near_hit();
      } else if (cache_) {
        cache_->count_miss();
      }
      try {
        apply_difference(cols);
      } catch (...) {
        inv_ = std::move(backup);
        throw;
      }
      if (cache_) cache_->insert(inv_.indices(), inv_.inverse());
    }
  } catch (const SingularCapacitanceError& e) {
    std::string ids;
    for (size_t i = 0; i < S.size() && i < 20; ++i) ids += (i ? ", " : "") + std::to_string(S[i]);
    throw SingularCapacitanceError(std::string(e.what()) + " for constrained vertices [" + ids +
                                   (S.size() > 20 ? ", ..." : "") + "]");
  }
  std::vector<Eigen::Index> where(3 * model_->free.size(), -1);
  for (size_t i = 0; i < inv_.indices().size(); ++i) where[inv_.indices()[i]] = static_cast<Eigen::Index>(i);
  perm_.resize(cols.size());
  for (size_t k = 0; k < cols.size(); ++k) perm_[k] = where[cols[k]];
  S_ = S;
  S_cols_ = cols;
  rcond_ = 1.0;
  if (!cols.empty()) {
    const Eigen::MatrixXd M = capacitance_block(*model_, cols, cols);
    const double norm_m = M.cwiseAbs().colwise().sum().maxCoeff();
    const double norm_q = inv_.inverse().cwiseAbs().colwise().sum().maxCoeff();
    rcond_ = 1.0 / (norm_m * norm_q);
  }
}

ContactSolution CapacitanceSolver::solve(const Eigen::Matrix3Xd& u_S,
                                         const std::vector<int>& traction_ids,
                                         const Eigen::Matrix3Xd& tractions) const {
  const GFModel& m = *model_;
  const double L = m.length_scale_m;
  if (u_S.cols() != static_cast<Eigen::Index>(S_.size()))
    throw std::invalid_argument("got " + std::to_string(u_S.cols()) + " displacements for " +
                                std::to_string(S_.size()) + " constrained vertices");
  if (!u_S.allFinite()) throw std::invalid_argument("prescribed displacement is not finite");
  if (tractions.cols() != static_cast<Eigen::Index>(traction_ids.size()))
    throw std::invalid_argument("got " + std::to_string(tractions.cols()) + " tractions for " +
                                std::to_string(traction_ids.size()) + " traction vertices");
  if (!tractions.allFinite()) throw std::invalid_argument("applied traction is not finite");
  std::vector<char> used(m.num_vertices(), 0);
  for (int v : S_) used[v] = 1;
  for (int v : traction_ids)
    if (v >= 0 && v < m.num_vertices() && used[v])
      throw std::invalid_argument("traction vertex " + std::to_string(v) +
                                  " is also displacement-constrained; a vertex takes one or the other");
  const std::vector<Eigen::Index> T_cols =
      scalar_indices(free_positions(m, traction_ids, "traction", used));
  const Eigen::VectorXd pT = Eigen::Map<const Eigen::VectorXd>(tractions.data(), tractions.size()) / G_;

  ContactSolution sol;
  sol.constrained = S_;
  const Eigen::Index s3 = static_cast<Eigen::Index>(S_cols_.size());
  Eigen::VectorXd pS(s3);
  if (s3 > 0) {
    // E^T v0 = Xi_ST pbar_T - u_S (eq. 2.37), then p_S = C^-1 E^T v0 (eq. 4.4).
    Eigen::VectorXd y = -Eigen::Map<const Eigen::VectorXd>(u_S.data(), u_S.size()) / L;
    if (!T_cols.empty()) y += m.xi_pp.multiply_block(S_cols_, T_cols, pT);
    if (!gamma_.isZero())  // body-force part of v0 (eq. 2.38)
      for (Eigen::Index k = 0; k < s3; ++k) y(k) += m.gravity_pp.row(S_cols_[k]).dot(gamma_);
    // p_S = C^-1 y with C^-1 = -D^-1 Q (reciprocal) or -Q, applied in the inverse's order.
    Eigen::VectorXd y_int(s3);
    for (Eigen::Index k = 0; k < s3; ++k) y_int(perm_[k]) = y(k);
    const Eigen::VectorXd q = inv_.inverse() * y_int;
    for (Eigen::Index k = 0; k < s3; ++k) {
      pS(k) = -q(perm_[k]);
      if (m.reciprocal()) pS(k) /= m.areas(S_[k / 3]);
    }
  }
  sol.load_columns = S_cols_;
  sol.load_columns.insert(sol.load_columns.end(), T_cols.begin(), T_cols.end());
  sol.loads.resize(s3 + pT.size());
  sol.loads << pS, pT;
  sol.body_force = gamma_;

  const Eigen::Index s = static_cast<Eigen::Index>(S_.size());
  sol.tractions = Eigen::Map<const Eigen::Matrix3Xd>(pS.data(), 3, s) * G_;
  sol.nodal_forces.resize(3, s);
  for (Eigen::Index i = 0; i < s; ++i) {
    const int v = S_[i];
    sol.nodal_forces.col(i) = m.areas(v) * L * L * sol.tractions.col(i);  // eq. 2.5
    sol.force += sol.nodal_forces.col(i);                                 // eq. 4.11
    sol.torque += (L * m.mesh.vertices.col(v)).cross(sol.nodal_forces.col(i));
  }
  return sol;
}

void CapacitanceSolver::set_gravity(const Eigen::Vector3d& g, double rho) {
  if (!(std::isfinite(rho) && rho >= 0) || !g.allFinite())
    throw std::invalid_argument("gravity needs a finite density >= 0 kg/m^3 and a finite acceleration");
  if (rho > 0 && !model_->has_gravity())
    throw std::invalid_argument("the model has no body-force response; recompute it with this gf_precompute");
  gamma_ = rho * model_->length_scale_m / G_ * g;
}

void CapacitanceSolver::apply_difference(const std::vector<Eigen::Index>& cols) {
  std::vector<char> now(3 * model_->free.size(), 0), want(3 * model_->free.size(), 0);
  for (Eigen::Index c : inv_.indices()) now[c] = 1;
  for (Eigen::Index c : cols) want[c] = 1;
  std::vector<Eigen::Index> add, remove;
  for (Eigen::Index c : cols) if (!now[c]) add.push_back(c);
  for (Eigen::Index c : inv_.indices()) if (!want[c]) remove.push_back(c);
  if (inv_.indices().empty() || add.size() + remove.size() >= cols.size() + inv_.indices().size())
    inv_.reset(cols);  // nothing to keep
  else
    inv_.update(add, remove);  // refactors instead when that is predicted cheaper
}

void CapacitanceSolver::set_inverse_cache(size_t max_bytes, size_t nursery_entries) {
  cache_ = max_bytes ? std::make_unique<InverseCache>(max_bytes, nursery_entries) : nullptr;
}

Eigen::Matrix3Xd CapacitanceSolver::displacements(const ContactSolution& sol) const {
  const GFModel& m = *model_;
  Eigen::VectorXd u_free = m.xi_pp.multiply_columns(sol.load_columns, sol.loads);
  if (!sol.body_force.isZero()) u_free += m.gravity_pp * sol.body_force;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  for (size_t i = 0; i < m.free.size(); ++i)
    u.col(m.free[i]) = u_free.segment<3>(3 * i) * m.length_scale_m;
  return u;
}

Eigen::Matrix3Xd CapacitanceSolver::displacements(const ContactSolution& sol,
                                                  const std::vector<int>& D) const {
  const GFModel& m = *model_;
  std::vector<int> free_D;
  for (int v : D) {
    if (v < 0 || v >= m.num_vertices())
      throw std::invalid_argument("requested vertex id " + std::to_string(v) + " is out of range");
    if (m.free_index[v] >= 0) free_D.push_back(m.free_index[v]);
  }
  const std::vector<Eigen::Index> rows = scalar_indices(free_D);
  Eigen::VectorXd uD = m.xi_pp.multiply_block(rows, sol.load_columns, sol.loads);
  if (!sol.body_force.isZero())
    for (size_t r = 0; r < rows.size(); ++r) uD(r) += m.gravity_pp.row(rows[r]).dot(sol.body_force);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, D.size());
  for (size_t i = 0, k = 0; i < D.size(); ++i)
    if (m.free_index[D[i]] >= 0) u.col(i) = uD.segment<3>(3 * k++) * m.length_scale_m;
  return u;
}

Eigen::Matrix3Xd CapacitanceSolver::support_tractions(const ContactSolution& sol) const {
  Eigen::VectorXd p = model_->xi_up.multiply_columns(sol.load_columns, sol.loads);
  if (!sol.body_force.isZero()) p += model_->gravity_up * sol.body_force;
  p *= G_;
  return Eigen::Map<const Eigen::Matrix3Xd>(p.data(), 3, model_->fixed.size());
}

}  // namespace deformable_gf
