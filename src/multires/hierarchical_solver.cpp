#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/multires/solver_factory.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "deformable_gf/multires/hierarchical_gf.h"

namespace deformable_gf {

HierarchicalSolver::HierarchicalSolver(std::shared_ptr<const GFModel> fine,
                                       std::shared_ptr<const HierarchicalBasis> basis, double G)
    : fine_(std::move(fine)), basis_(std::move(basis)), G_(G) {
  if (!fine_ || !basis_) throw std::invalid_argument("HierarchicalSolver: null model or basis");
  if (!fine_->column_level.empty())
    throw std::invalid_argument("HierarchicalSolver: the model already has hierarchical columns; use the "
                                "single-level constructor");
  if (basis_->vertex_count(basis_->levels()) != fine_->num_vertices())
    throw std::invalid_argument("HierarchicalSolver: the hierarchy has " +
                                std::to_string(basis_->vertex_count(basis_->levels())) + " vertices, the model " +
                                std::to_string(fine_->num_vertices()));
  finest_ = level_ = basis_->levels();
  // A contactable subset lacks the point GFs the coarse hats' supports need (3.79), and a
  // wavelet-only model has no dense point GFs to sum them from: both keep their finest level only.
  const bool coarse = fine_->columns.empty() && fine_->xi_pp.cols() > 0;
  for (int l = coarse ? 0 : finest_; l <= finest_; ++l) available_.push_back(l);
  models_.resize(finest_ + 1);
  solvers_.resize(finest_ + 1);
  models_[finest_] = fine_;
  solver(finest_);  // validates the model and G
}

HierarchicalSolver::HierarchicalSolver(std::shared_ptr<const GFModel> m, double G) : G_(G) {
  if (!m) throw std::invalid_argument("HierarchicalSolver: null model");
  int l = -1;
  for (int v = 0; v < m->num_vertices() && !m->column_level.empty(); ++v)
    if (m->column_level[v] >= 0) {
      if (l >= 0 && m->column_level[v] != l)
        throw std::invalid_argument("HierarchicalSolver: the model mixes constraint levels " + std::to_string(l) +
                                    " and " + std::to_string(m->column_level[v]));
      l = m->column_level[v];
    }
  if (l < 0) throw std::invalid_argument("HierarchicalSolver: the model has no hierarchical columns");
  finest_ = level_ = l;
  available_ = {l};
  models_.resize(l + 1);
  solvers_.resize(l + 1);
  models_[l] = std::move(m);
  solver(l);
}

void HierarchicalSolver::check_level(int level) const {
  if (level > finest_)
    throw std::invalid_argument("constraint level " + std::to_string(level) + " is above the model's finest level " +
                                std::to_string(finest_));
  if (level < 0 || !std::count(available_.begin(), available_.end(), level))
    throw std::invalid_argument("constraint level " + std::to_string(level) + " is not available: this model has " +
                                (available_.size() == 1 ? "only level " + std::to_string(available_[0])
                                                        : "levels 0.." + std::to_string(finest_)));
}

void HierarchicalSolver::set_level(int level) {
  if (level == -1) level = finest_;
  check_level(level);
  level_ = level;
}

std::shared_ptr<const GFModel> HierarchicalSolver::model(int level) {
  check_level(level);
  if (!models_[level]) models_[level] = std::make_shared<const GFModel>(level_model(*fine_, *basis_, level));
  return models_[level];
}

CapacitanceSolver& HierarchicalSolver::solver(int level) {
  check_level(level);
  if (!solvers_[level]) {
    auto s = make_solver(model(level), G_);  // fast summation for a wavelet-only model
    if (has_cost_) s->set_cost_model(cost_of(level));
    s->set_gravity(gravity_, density_);
    solvers_[level] = std::move(s);
  }
  return *solvers_[level];
}

std::vector<char> HierarchicalSolver::level_mask(int level) const {
  check_level(level);
  const GFModel& m = *models_[basis_ ? finest_ : level];
  std::vector<char> mask(m.num_vertices(), 0);
  for (int v = 0; v < m.num_vertices(); ++v)
    mask[v] = basis_ ? v < basis_->vertex_count(level) && m.is_free(v) : m.has_column(v);
  return mask;
}

std::vector<int> HierarchicalSolver::restrict_to_level(const std::vector<int>& S, int level) const {
  const std::vector<char> mask = level_mask(level);
  std::vector<int> out;
  for (int v : S)
    if (v >= 0 && v < static_cast<int>(mask.size()) && mask[v]) out.push_back(v);
  return out;
}

void HierarchicalSolver::set_cost_models(const CostModel& spd, const CostModel& general) {
  cost_spd_ = spd;
  cost_general_ = general;
  has_cost_ = true;
  for (size_t l = 0; l < solvers_.size(); ++l)
    if (solvers_[l]) solvers_[l]->set_cost_model(cost_of(static_cast<int>(l)));
}

const CostModel& HierarchicalSolver::cost_of(int level) const {
  // the Cholesky path: reciprocal GFs, or a compression rendered from its symmetric part
  const GFModel* m = models_[level].get();
  return m && (m->reciprocal() || m->render_symmetric_part) ? cost_spd_ : cost_general_;
}

void HierarchicalSolver::set_gravity(const Eigen::Vector3d& g, double rho) {
  for (auto& s : solvers_)
    if (s) s->set_gravity(g, rho);
  gravity_ = g;
  density_ = rho;
}

double HierarchicalSolver::predicted_seconds(int level, const std::vector<int>& S, size_t normal_count) {
  check_level(level);
  std::vector<int> now = solvers_[level] ? solvers_[level]->constrained() : std::vector<int>();
  std::vector<int> to = S;
  std::sort(now.begin(), now.end());
  std::sort(to.begin(), to.end());
  std::vector<int> kept;
  std::set_intersection(now.begin(), now.end(), to.begin(), to.end(), std::back_inserter(kept));
  const double k = 3.0 * kept.size(), a = 3.0 * (to.size() - kept.size()) + normal_count,
               r = 3.0 * (now.size() - kept.size());
  model(level);
  const CostModel c = has_cost_ ? cost_of(level) : CostModel();
  const double fresh = c.refactor_seconds(3.0 * to.size() + normal_count);
  return now.empty() ? fresh : std::min(fresh, c.update_seconds(k, a, r));  // 2.3.7
}

HierarchicalSolver::LevelChoice HierarchicalSolver::choose_level(int from, const std::vector<int>& S,
                                                                 double budget, size_t normal_count) {
  if (from == -1) from = finest_;
  check_level(from);
  LevelChoice c;
  for (auto it = std::find(available_.rbegin(), available_.rend(), from); it != available_.rend(); ++it) {
    c.level = *it;
    c.predicted_seconds = predicted_seconds(c.level, restrict_to_level(S, c.level), normal_count);
    c.within_budget = budget <= 0 || c.predicted_seconds <= budget;
    if (c.within_budget) return c;  // 3.6.2: the finest level that fits
  }
  return c;  // the coarsest, over budget
}

HierarchicalSolver::Solved HierarchicalSolver::solve(const std::vector<int>& S, const Eigen::Matrix3Xd& u,
                                                     double budget) {
  if (u.cols() != static_cast<Eigen::Index>(S.size()))
    throw std::invalid_argument("got " + std::to_string(u.cols()) + " displacements for " + std::to_string(S.size()) +
                                " constrained vertices");
  const LevelChoice c = choose_level(level_, S, budget);
  Solved out;
  out.level = c.level;
  out.predicted_seconds = c.predicted_seconds;
  out.within_budget = c.within_budget;
  const std::vector<char> mask = level_mask(c.level);
  std::vector<int> S_l;
  std::vector<Eigen::Index> cols;
  for (size_t i = 0; i < S.size(); ++i) {
    if (S[i] >= 0 && S[i] < static_cast<int>(mask.size()) && mask[S[i]]) {
      S_l.push_back(S[i]);
      cols.push_back(static_cast<Eigen::Index>(i));
    } else {
      out.dropped.push_back(S[i]);
    }
  }
  Eigen::Matrix3Xd u_l(3, cols.size());
  for (size_t i = 0; i < cols.size(); ++i) u_l.col(i) = u.col(cols[i]);
  CapacitanceSolver& s = solver(c.level);
  s.set_constraints(S_l);
  out.solution = s.solve(u_l);
  return out;
}

}  // namespace deformable_gf
