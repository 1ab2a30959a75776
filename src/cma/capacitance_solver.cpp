#include "deformable_gf/cma/capacitance_solver.h"

#include "deformable_gf/cma/constraint_ids.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

namespace deformable_gf {
namespace {

PrincipalInverse::Options inverse_options(const GFModel& m, const GFColumns& pp, bool spd) {
  PrincipalInverse::Options o;
  o.symmetric_positive_definite = spd;
  // A pivot below a few float32 roundoffs of float32 GFs is noise, not a stiff contact.
  o.min_rcond = PrincipalInverse::min_rcond_for(pp.unit_roundoff());
  o.index_domain = 4 * static_cast<Eigen::Index>(m.free.size());
  return o;
}

std::shared_ptr<const GFModel> valid_model(std::shared_ptr<const GFModel> m) {
  if (!m) throw std::invalid_argument("CapacitanceSolver: null model");
  const std::string problem = m->validate();
  if (!problem.empty()) throw std::invalid_argument("CapacitanceSolver: invalid model: " + problem);
  return m;
}

const GFModel& non_null(const std::shared_ptr<const GFModel>& m) {
  if (!m) throw std::invalid_argument("CapacitanceSolver: null model");
  return *m;
}

std::unique_ptr<GFColumns> dense_block(const std::shared_ptr<const GFModel>& model, GFMatrix GFModel::*block) {
  const GFModel& m = non_null(model);
  const GFMatrix& g = m.*block;
  if (g.cols() == 0 && m.wavelet)
    throw std::invalid_argument(
        "CapacitanceSolver: the model holds its GFs in wavelet form only; build the solver with make_solver "
        "(multires/solver_factory.h) or FastSummationSolver");
  return std::make_unique<DenseGFColumns>(g);
}

std::unique_ptr<GFColumns> sized_block(std::unique_ptr<GFColumns> b, Eigen::Index rows, Eigen::Index cols,
                                       const char* name) {
  if (!b) throw std::invalid_argument(std::string("CapacitanceSolver: no GF block ") + name);
  if (b->rows() != rows || b->cols() != cols)
    throw std::invalid_argument(std::string("CapacitanceSolver: GF block ") + name + " is " + std::to_string(b->rows()) +
                                "x" + std::to_string(b->cols()) + ", expected " + std::to_string(rows) + "x" +
                                std::to_string(cols));
  return b;
}

}  // namespace

// Constraint ids: 3f + k is the axis-k displacement of free vertex f (a whole-vertex
// constraint is three of them); 3|free| + f is the displacement of free vertex f along
// its normal n_f alone, with zero tangential traction (a mixed condition, 2.1.3).
// The matrix whose principal submatrices are inverted is M = E_d^T Xi E_d, or for
// reciprocal models the SPD E_d^T Xi D_a^-1 E_d, where column k of E_d is the unit
// direction of constraint k placed at its vertex.
void CapacitanceSolver::capacitance_block(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                                          Eigen::Ref<Eigen::MatrixXd> out) const {
  const GFModel& m = *model_;
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  auto base = [&](Eigen::Index id) { return id < np3 ? id : 3 * (id - np3); };
  auto is_axis = [&](const std::vector<Eigen::Index>& v) {
    return std::all_of(v.begin(), v.end(), [&](Eigen::Index id) { return id < np3; });
  };
  auto area = [&](Eigen::Index id) { return m.areas(m.free[base(id) / 3]); };
  if (is_axis(r) && is_axis(c)) {
    pp_->gather_into(r, c, out);
  } else {
    // gather the 3x3 blocks and contract with the directions
    r3_.clear();
    c3_.clear();
    for (Eigen::Index id : r) for (int k = 0; k < 3; ++k) r3_.push_back(3 * (base(id) / 3) + k);
    for (Eigen::Index id : c) for (int k = 0; k < 3; ++k) c3_.push_back(3 * (base(id) / 3) + k);
    const Eigen::Index nr = static_cast<Eigen::Index>(r3_.size()), nc = static_cast<Eigen::Index>(c3_.size());
    if (g_.rows() < nr || g_.cols() < nc) g_.resize(std::max(nr, g_.rows()), std::max(nc, g_.cols()));
    auto g = g_.topLeftCorner(nr, nc);
    pp_->gather_into(r3_, c3_, g);
    auto dir = [&](Eigen::Index id) -> Eigen::Vector3d {
      if (id >= np3) return normal_[id - np3];
      return Eigen::Vector3d::Unit(id % 3);
    };
    for (size_t j = 0; j < c.size(); ++j) {
      const Eigen::Vector3d dj = dir(c[j]);
      for (size_t i = 0; i < r.size(); ++i) out(i, j) = dir(r[i]).dot(g.block<3, 3>(3 * i, 3 * j) * dj);
    }
  }
  if (softening_ > 0)  // own compliances raised (definiteness_softening)
    for (size_t j = 0; j < c.size(); ++j)
      for (size_t i = 0; i < r.size(); ++i)
        if (r[i] == c[j]) out(i, j) *= 1 + softening_;
  if (spd_)
    for (size_t j = 0; j < c.size(); ++j) out.col(j) /= area(c[j]);
}

CapacitanceSolver::CapacitanceSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa)
    : CapacitanceSolver(model, shear_modulus_pa, dense_block(model, &GFModel::xi_pp),
                        dense_block(model, &GFModel::xi_up)) {}

CapacitanceSolver::CapacitanceSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa,
                                     std::unique_ptr<GFColumns> pp, std::unique_ptr<GFColumns> up)
    : model_(valid_model(std::move(model))),
      G_(shear_modulus_pa),
      pp_(sized_block(std::move(pp), 3 * static_cast<Eigen::Index>(model_->free.size()),
                      3 * static_cast<Eigen::Index>(model_->free.size()), "Xi_pp")),
      up_(sized_block(std::move(up), 3 * static_cast<Eigen::Index>(model_->fixed.size()),
                      3 * static_cast<Eigen::Index>(model_->free.size()), "Xi_up")),
      spd_(pp_->keeps_symmetry() && (model_->reciprocal() || pp_->imposes_symmetry())),
      normal_(model_->free.size(), Eigen::Vector3d::Zero()),
      inv_(PrincipalInverse::BlockIntoFn([this](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                                                Eigen::Ref<Eigen::MatrixXd> out) { capacitance_block(r, c, out); }),
           inverse_options(*model_, *pp_, spd_)) {
  marks_ = Marks(static_cast<size_t>(model_->num_vertices()));
  solve_marks_ = Marks(static_cast<size_t>(model_->num_vertices()));
  if (!(std::isfinite(G_) && G_ > 0))
    throw std::invalid_argument("shear modulus must be a positive number of pascals, got " +
                                std::to_string(G_));
}

void CapacitanceSolver::set_constraints(const std::vector<int>& S) { set_constraints(S, {}, Eigen::Matrix3Xd(3, 0)); }

void CapacitanceSolver::set_constraints(const std::vector<int>& S, const std::vector<int>& S_normal,
                                        const Eigen::Matrix3Xd& normals) {
  const GFModel& m = *model_;
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  if (normals.cols() != static_cast<Eigen::Index>(S_normal.size()))
    throw std::invalid_argument("got " + std::to_string(normals.cols()) + " normals for " +
                                std::to_string(S_normal.size()) + " normal-constrained vertices");
  marks_.clear();
  free_positions(m, S, "constrained", marks_, pos_);
  free_positions(m, S_normal, "normal-constrained", marks_, npos_);
  cols_.clear();
  for (int p : pos_) for (int a = 0; a < 3; ++a) cols_.push_back(3 * static_cast<Eigen::Index>(p) + a);
  unit_.resize(S_normal.size());
  for (size_t k = 0; k < S_normal.size(); ++k) {
    const double len = normals.col(k).norm();
    if (!std::isfinite(len) || len < 1e-12)
      throw std::invalid_argument("normal of vertex " + std::to_string(S_normal[k]) + " is zero or not finite");
    unit_[k] = normals.col(k) / len;
    cols_.push_back(np3 + npos_[k]);
  }
  // A normal constraint whose direction changed is a different constraint: drop it from
  // the inverse and the cache before its direction is overwritten.
  stale_.clear();
  for (size_t k = 0; k < npos_.size(); ++k)
    if (normal_[npos_[k]] != unit_[k]) stale_.push_back(np3 + npos_[k]);
  if (stale_.empty()) {  // the common case: set_constraint_ids keeps its own state safe
    set_constraint_ids(cols_, S, S_normal);
    return;
  }
  PrincipalInverse backup = inv_;
  const std::vector<Eigen::Vector3d> normal_backup = normal_;
  try {
    std::vector<Eigen::Index> in_set;
    for (Eigen::Index id : stale_) {
      if (inv_.position(id) >= 0) in_set.push_back(id);
      if (cache_) cache_->erase_containing(id);
    }
    if (!in_set.empty()) {
      if (in_set.size() == inv_.indices().size()) inv_.reset({});
      else inv_.update({}, in_set);
    }
    for (size_t k = 0; k < npos_.size(); ++k) normal_[npos_[k]] = unit_[k];
    set_constraint_ids(cols_, S, S_normal);
  } catch (...) {
    inv_ = std::move(backup);
    normal_ = normal_backup;
    throw;
  }
}

void CapacitanceSolver::set_constraint_ids(const std::vector<Eigen::Index>& cols, const std::vector<int>& S,
                                           const std::vector<int>& S_normal) {
  try {
    set_constraint_ids_once(cols, S, S_normal);
  } catch (const SingularCapacitanceError&) {
    if (!pp_->imposes_symmetry()) throw;
    const double before = softening_;
    PrincipalInverse backup = inv_;
    if (!raise_softening_for(cols)) throw;
    try {
      set_constraint_ids_once(cols, S, S_normal);
    } catch (...) {
      softening_ = before;  // the previous set and its inverse stay in force
      --softening_raises_;
      inv_ = std::move(backup);
      throw;
    }
  }
}

// The least uniform raise of the own compliances that makes this set's Jacobi-scaled
// symmetric capacitance reach the target: its eigenvalues rise by exactly that fraction
// (D^-1/2 (M + delta D) D^-1/2 = J + delta I). False if the current softening already
// suffices (the failure is numerical singularity, not indefiniteness) or the set is
// too large for an exact eigen-solve.
bool CapacitanceSolver::raise_softening_for(const std::vector<Eigen::Index>& cols) {
  const Eigen::Index n = static_cast<Eigen::Index>(cols.size());
  if (n == 0 || n > kSofteningLimit) return false;
  const double current = softening_;
  Eigen::MatrixXd M(n, n);
  capacitance_block(cols, cols, M);
  M.diagonal() /= 1 + current;  // the unsoftened capacitance: only its diagonal was raised
  const Eigen::VectorXd d = M.diagonal();
  if (!(d.minCoeff() > 0)) return false;
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd J = s.asDiagonal() * (0.5 * (M + M.transpose())) * s.asDiagonal();
  const double lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(J, Eigen::EigenvaluesOnly).eigenvalues()(0);
  const double needed = 1.05 * (kSofteningTarget - lambda);  // a margin over the rounding of the factorisation
  if (!(needed > current)) return false;
  softening_ = needed;
  ++softening_raises_;
  inv_.reset({});
  if (cache_) cache_->clear();
  return true;
}

void CapacitanceSolver::set_constraint_ids_once(const std::vector<Eigen::Index>& cols, const std::vector<int>& S,
                                                const std::vector<int>& S_normal) {
  // Start from whichever is predicted cheapest (thesis 2.3.7-2.3.8): the current
  // inverse, a cached inverse of this or a nearby set, or a fresh inversion. Without a
  // cache this is O(s) bookkeeping plus the update itself, and allocates nothing.
  bool same_set = cols.size() == inv_.indices().size();  // only the order may differ: nothing to do
  for (size_t k = 0; same_set && k < cols.size(); ++k) same_set = inv_.position(cols[k]) >= 0;
  const InverseCache::Entry* exact = (!same_set && cache_) ? cache_->find_exact(cols) : nullptr;
  try {
    if (exact) {
      inv_.assign(exact->order, exact->inverse);
    } else if (!same_set && !cache_) {
      inv_.change_to(cols);  // keeps its own state on failure
    } else if (!same_set) {
      const double fresh = inv_.predicted_refactor_seconds(cols.size());
      double best = inv_.indices().empty() ? fresh : std::min(fresh, inv_.predicted_update_seconds_from_current(cols));
      double near = 0;
      const InverseCache::Entry* start = cache_->best_start(cols, inv_, best, &near);
      if (start) {
        PrincipalInverse backup = inv_;  // restored if the update below fails
        inv_.assign(start->order, start->inverse);
        cache_->count_near_hit();
        try {
          inv_.change_to(cols);
        } catch (...) {
          inv_ = std::move(backup);
          throw;
        }
      } else {
        cache_->count_miss();
        inv_.change_to(cols);
      }
      cache_->insert(inv_.indices(), inv_.inverse());
    }
  } catch (const SingularCapacitanceError& e) {
    std::vector<int> all = S;
    all.insert(all.end(), S_normal.begin(), S_normal.end());
    std::vector<Eigen::Index> added;  // the inverse is as before the call: what this call added
    for (Eigen::Index c : cols)
      if (inv_.position(c) < 0) added.push_back(c);
    throw with_vertices(e, all, vertices_of(*model_, added));
  }
  inv_.positions(cols, perm_);
  S_ = S;
  S_normal_ = S_normal;
  S_cols_ = cols;
  rcond_valid_ = false;
}

double CapacitanceSolver::capacitance_rcond() const {
  if (rcond_valid_) return rcond_;
  rcond_ = 1.0;
  if (!S_cols_.empty()) {
    const Eigen::Index nc = static_cast<Eigen::Index>(S_cols_.size());
    Eigen::MatrixXd M(nc, nc);
    capacitance_block(S_cols_, S_cols_, M);
    const double norm_m = M.cwiseAbs().colwise().sum().maxCoeff();
    const double norm_q = inv_.inverse().cwiseAbs().colwise().sum().maxCoeff();
    rcond_ = 1.0 / (norm_m * norm_q);
  }
  rcond_valid_ = true;
  return rcond_;
}

ContactSolution CapacitanceSolver::solve(const Eigen::Matrix3Xd& u_S, const std::vector<int>& traction_ids,
                                         const Eigen::Matrix3Xd& tractions) const {
  return solve(u_S, Eigen::VectorXd(0), traction_ids, tractions);
}

ContactSolution CapacitanceSolver::solve(const Eigen::Matrix3Xd& u_S, const Eigen::VectorXd& u_normal,
                                         const std::vector<int>& traction_ids,
                                         const Eigen::Matrix3Xd& tractions) const {
  const GFModel& m = *model_;
  const double L = m.length_scale_m;
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  if (u_S.cols() != static_cast<Eigen::Index>(S_.size()))
    throw std::invalid_argument("got " + std::to_string(u_S.cols()) + " displacements for " +
                                std::to_string(S_.size()) + " constrained vertices");
  if (u_normal.size() != static_cast<Eigen::Index>(S_normal_.size()))
    throw std::invalid_argument("got " + std::to_string(u_normal.size()) + " normal displacements for " +
                                std::to_string(S_normal_.size()) + " normal-constrained vertices");
  if (!u_S.allFinite() || !u_normal.allFinite()) throw std::invalid_argument("prescribed displacement is not finite");
  solve_marks_.clear();
  for (int v : S_) solve_marks_.test_and_set(static_cast<size_t>(v));
  for (int v : S_normal_) solve_marks_.test_and_set(static_cast<size_t>(v));
  const std::vector<Eigen::Index> T_cols = traction_columns(m, traction_ids, tractions, solve_marks_);
  const Eigen::VectorXd pT = Eigen::Map<const Eigen::VectorXd>(tractions.data(), tractions.size()) / G_;

  // Per constraint id: its vertex's first GF index and its direction.
  const Eigen::Index nc = static_cast<Eigen::Index>(S_cols_.size());
  auto base = [&](Eigen::Index id) { return id < np3 ? id - id % 3 : 3 * (id - np3); };
  auto dir = [&](Eigen::Index id) -> Eigen::Vector3d {
    return id < np3 ? Eigen::Vector3d::Unit(id % 3) : normal_[id - np3];
  };
  Eigen::VectorXd lambda(nc);  // nondimensional traction along each constraint direction
  if (nc > 0) {
    // E_d^T v0 = E_d^T (Xi_:T pbar_T + body force) - prescribed values (eq. 2.37-2.38),
    // then lambda = C^-1 E_d^T v0 (eq. 4.4).
    Eigen::VectorXd y(nc);
    y.head(u_S.size()) = -Eigen::Map<const Eigen::VectorXd>(u_S.data(), u_S.size()) / L;
    y.tail(u_normal.size()) = -u_normal / L;
    if (!T_cols.empty() || !gamma_.isZero() || support_) {
      std::vector<Eigen::Index> rows;  // the 3 GF rows of every constrained vertex
      for (Eigen::Index k = 0; k < nc; ++k) for (int a = 0; a < 3; ++a) rows.push_back(base(S_cols_[k]) + a);
      Eigen::VectorXd v0 = T_cols.empty() ? Eigen::VectorXd::Zero(rows.size())
                                          : pp_->multiply_block(rows, T_cols, pT);
      if (!gamma_.isZero())
        for (size_t r = 0; r < rows.size(); ++r) v0(r) += m.gravity_pp.row(rows[r]).dot(gamma_);
      if (support_)
        for (size_t r = 0; r < rows.size(); ++r) v0(r) += support_->pp(rows[r]);
      for (Eigen::Index k = 0; k < nc; ++k) y(k) += dir(S_cols_[k]).dot(v0.segment<3>(3 * k));
    }
    // lambda = C^-1 y with C^-1 = -D^-1 Q (reciprocal) or -Q, in the inverse's order.
    Eigen::VectorXd y_int(nc);
    for (Eigen::Index k = 0; k < nc; ++k) y_int(perm_[k]) = y(k);
    const Eigen::VectorXd q = inv_.inverse() * y_int;
    for (Eigen::Index k = 0; k < nc; ++k) {
      lambda(k) = -q(perm_[k]);
      if (spd_) lambda(k) /= m.areas(m.free[base(S_cols_[k]) / 3]);
    }
  }
  ContactSolution sol;
  sol.constrained = S_;
  sol.constrained.insert(sol.constrained.end(), S_normal_.begin(), S_normal_.end());
  const Eigen::Index s = static_cast<Eigen::Index>(sol.constrained.size());
  // traction vectors: three lambdas of a whole vertex, or lambda n of a normal one
  Eigen::Matrix3Xd p(3, s);
  for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(S_.size()); ++i) p.col(i) = lambda.segment<3>(3 * i);
  for (size_t i = 0; i < S_normal_.size(); ++i) {
    const Eigen::Index k = 3 * static_cast<Eigen::Index>(S_.size()) + static_cast<Eigen::Index>(i);
    p.col(S_.size() + i) = lambda(k) * dir(S_cols_[k]);
  }
  sol.load_columns.clear();
  sol.loads.resize(3 * s + pT.size());
  for (Eigen::Index i = 0; i < s; ++i) {
    const Eigen::Index b = 3 * static_cast<Eigen::Index>(m.free_index()[sol.constrained[i]]);
    for (int a = 0; a < 3; ++a) {
      sol.load_columns.push_back(b + a);
      sol.loads(3 * i + a) = p(a, i);
    }
  }
  sol.load_columns.insert(sol.load_columns.end(), T_cols.begin(), T_cols.end());
  sol.loads.tail(pT.size()) = pT;
  sol.body_force = gamma_;
  sol.support = support_;

  sol.tractions = p * G_;
  add_contact_forces(m, sol);  // eqs. 2.5, 4.11
  return sol;
}

Eigen::MatrixXd CapacitanceSolver::contact_stiffness() const {
  const GFModel& m = *model_;
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  const Eigen::Index nc = static_cast<Eigen::Index>(S_cols_.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3, nc);
  const double GL = G_ * m.length_scale_m;
  for (Eigen::Index j = 0; j < nc; ++j) {
    const Eigen::Index id = S_cols_[j];
    const Eigen::Vector3d d = id < np3 ? Eigen::Vector3d::Unit(id % 3) : normal_[id - np3];
    // unit value of constraint k gives lambda_j = Q_jk / (L a_j) (reciprocal) or Q_jk / L,
    // i.e. nodal force G L Q_jk d_j (times a_j when Q is not area-scaled)
    const double w = spd_ ? 1.0 : m.areas(m.free[(id < np3 ? id : 3 * (id - np3)) / 3]);
    for (Eigen::Index k = 0; k < nc; ++k) K.col(k) += GL * w * inv_.inverse()(perm_[j], perm_[k]) * d;
  }
  return K;
}

Eigen::MatrixXd CapacitanceSolver::translation_stiffness(const std::vector<int>& group, int groups,
                                                         const Eigen::Matrix3Xd& lever) const {
  const GFModel& m = *model_;
  const size_t nv = S_.size() + S_normal_.size();
  if (group.size() != nv || groups < 0)
    throw std::invalid_argument("translation_stiffness: " + std::to_string(group.size()) +
                                " group ids for " + std::to_string(nv) + " constrained vertices");
  if (lever.cols() != 0 && lever.cols() != static_cast<Eigen::Index>(nv))
    throw std::invalid_argument("translation_stiffness: " + std::to_string(lever.cols()) + " lever arms for " +
                                std::to_string(nv) + " constrained vertices");
  for (int g : group)
    if (g < -1 || g >= groups)
      throw std::invalid_argument("translation_stiffness: group " + std::to_string(g) + " outside [-1, " +
                                  std::to_string(groups) + ")");
  const Eigen::Index np3 = 3 * static_cast<Eigen::Index>(m.free.size());
  const Eigen::Index nc = static_cast<Eigen::Index>(S_cols_.size());
  const Eigen::Index s3 = 3 * static_cast<Eigen::Index>(S_.size());
  auto vertex_of = [&](Eigen::Index k) { return k < s3 ? k / 3 : S_.size() + (k - s3); };
  auto dir = [&](Eigen::Index id) -> Eigen::Vector3d {
    return id < np3 ? Eigen::Vector3d::Unit(id % 3) : normal_[id - np3];
  };
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(3 * groups, 3 * groups);
  const double GL = G_ * m.length_scale_m;
  for (Eigen::Index j = 0; j < nc; ++j) {  // force through constraint j (as in contact_stiffness)
    const int gj = group[vertex_of(j)];
    if (gj < 0) continue;
    const Eigen::Index id = S_cols_[j];
    const double w = spd_ ? 1.0 : m.areas(m.free[(id < np3 ? id : 3 * (id - np3)) / 3]);
    Eigen::Vector3d fj = GL * w * dir(id);
    if (lever.cols() != 0) fj = lever.col(vertex_of(j)).cross(fj);
    for (Eigen::Index k = 0; k < nc; ++k) {  // per unit value of constraint k = dir_k . delta
      const int gk = group[vertex_of(k)];
      if (gk < 0) continue;
      K.block<3, 3>(3 * gj, 3 * gk) += inv_.inverse()(perm_[j], perm_[k]) * fj * dir(S_cols_[k]).transpose();
    }
  }
  return K;
}

void CapacitanceSolver::set_gravity(const Eigen::Vector3d& g, double rho) {
  gamma_ = body_force_parameter(*model_, G_, g, rho);
}

void CapacitanceSolver::set_support_displacement(const Eigen::Matrix3Xd& u) {
  const GFModel& m = *model_;
  if (u.cols() != static_cast<Eigen::Index>(m.fixed.size()) || !u.allFinite())
    throw std::invalid_argument("support displacement must be finite and 3 x " + std::to_string(m.fixed.size()) +
                                " (one column per fixed vertex)");
  if (u.isZero()) {
    support_.reset();
    return;
  }
  if (!m.has_fixed_columns())
    throw std::invalid_argument("the model has no fixed-vertex columns; recompute it with gf_precompute --fixed-columns");
  auto s = std::make_shared<SupportMotion>();
  s->u_m = u;
  const Eigen::VectorXd ubar = Eigen::Map<const Eigen::VectorXd>(u.data(), u.size()) / m.length_scale_m;
  std::vector<Eigen::Index> all(ubar.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<Eigen::Index>(i);
  s->pp = m.xi_pu.multiply_columns(all, ubar);
  s->up = m.xi_uu.multiply_columns(all, ubar);
  support_ = std::move(s);
}

void CapacitanceSolver::set_inverse_cache(size_t max_bytes, size_t nursery_entries) {
  cache_ = max_bytes ? std::make_unique<InverseCache>(max_bytes, nursery_entries) : nullptr;
}

Eigen::Matrix3Xd CapacitanceSolver::displacements(const ContactSolution& sol) const {
  const GFModel& m = *model_;
  Eigen::VectorXd u_free = pp_->multiply_columns(sol.load_columns, sol.loads);
  if (!sol.body_force.isZero()) u_free += m.gravity_pp * sol.body_force;
  if (sol.support) u_free += sol.support->pp;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  for (size_t i = 0; i < m.free.size(); ++i)
    u.col(m.free[i]) = u_free.segment<3>(3 * i) * m.length_scale_m;
  if (sol.support)
    for (size_t i = 0; i < m.fixed.size(); ++i) u.col(m.fixed[i]) = sol.support->u_m.col(i);
  return u;
}

Eigen::Matrix3Xd CapacitanceSolver::displacements(const ContactSolution& sol,
                                                  const std::vector<int>& D) const {
  const GFModel& m = *model_;
  std::vector<int> free_D;
  for (int v : D) {
    if (v < 0 || v >= m.num_vertices())
      throw std::invalid_argument("requested vertex id " + std::to_string(v) + " is out of range");
    if (m.free_index()[v] >= 0) free_D.push_back(m.free_index()[v]);
  }
  const std::vector<Eigen::Index> rows = scalar_indices(free_D);
  Eigen::VectorXd uD = pp_->multiply_block(rows, sol.load_columns, sol.loads);
  if (!sol.body_force.isZero())
    for (size_t r = 0; r < rows.size(); ++r) uD(r) += m.gravity_pp.row(rows[r]).dot(sol.body_force);
  if (sol.support)
    for (size_t r = 0; r < rows.size(); ++r) uD(r) += sol.support->pp(rows[r]);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, D.size());
  for (size_t i = 0, k = 0; i < D.size(); ++i) {
    if (m.free_index()[D[i]] >= 0) u.col(i) = uD.segment<3>(3 * k++) * m.length_scale_m;
    else if (sol.support) u.col(i) = sol.support->u_m.col(m.fixed_index()[D[i]]);
  }
  return u;
}

Eigen::Matrix3Xd CapacitanceSolver::support_tractions(const ContactSolution& sol) const {
  Eigen::VectorXd p = up_->multiply_columns(sol.load_columns, sol.loads);
  if (!sol.body_force.isZero()) p += model_->gravity_up * sol.body_force;
  if (sol.support) p += sol.support->up;
  p *= G_;
  return Eigen::Map<const Eigen::Matrix3Xd>(p.data(), 3, model_->fixed.size());
}

}  // namespace deformable_gf
