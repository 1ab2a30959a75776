#include "deformable_gf/cma/incremental_deformation.h"

#include <cmath>

namespace deformable_gf {

void IncrementalDeformation::reset() {
  model_ = nullptr;
  loads_.clear();
  support_.reset();
}

const Eigen::Matrix3Xd& IncrementalDeformation::update(const CapacitanceSolver& solver,
                                                       const ContactSolution& sol) {
  const GFModel& m = solver.model();
  if (model_ != &m) {
    model_ = &m;
    loads_.clear();
    gamma_.setZero();
    support_.reset();
    u_free_ = Eigen::VectorXd::Zero(3 * m.free.size());
    u_ = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  }
  // delta vbar over the union of old and new loaded columns (eq. 2.20)
  std::unordered_map<Eigen::Index, double> next;
  next.reserve(sol.load_columns.size());
  for (size_t i = 0; i < sol.load_columns.size(); ++i) next[sol.load_columns[i]] = sol.loads(i);
  std::vector<Eigen::Index> cols;
  std::vector<double> delta, value;
  auto consider = [&](Eigen::Index c, double now, double before) {
    const double d = now - before;
    if (std::abs(d) > threshold_ || (threshold_ == 0 && d != 0)) {
      cols.push_back(c);
      delta.push_back(d);
      value.push_back(now);
    }
  };
  for (const auto& [c, v] : next) {
    auto it = loads_.find(c);
    consider(c, v, it == loads_.end() ? 0.0 : it->second);
  }
  for (const auto& [c, v] : loads_)
    if (!next.count(c)) consider(c, 0.0, v);
  last_columns_ = static_cast<long>(cols.size());
  const Eigen::Vector3d dgamma = sol.body_force - gamma_;
  if (sol.support != support_) {  // a moved support: swap its response (and the fixed vertices' positions)
    if (support_) u_free_ -= support_->pp;
    if (sol.support) u_free_ += sol.support->pp;
    for (size_t i = 0; i < m.fixed.size(); ++i)
      u_.col(m.fixed[i]) = sol.support ? Eigen::Vector3d(sol.support->u_m.col(i)) : Eigen::Vector3d::Zero();
    support_ = sol.support;
    if (cols.empty() && dgamma.isZero()) {
      for (size_t i = 0; i < m.free.size(); ++i) u_.col(m.free[i]) = u_free_.segment<3>(3 * i) * m.length_scale_m;
      return u_;
    }
  }
  if (cols.empty() && dgamma.isZero()) return u_;
  if (!dgamma.isZero()) {
    u_free_ += m.gravity_pp * dgamma;
    gamma_ = sol.body_force;
  }
  // v_new = v_old + Xi delta (eq. 2.21); the applied loads become the new reference,
  // so skipped sub-threshold changes do not accumulate.
  u_free_ += solver.gf_pp().multiply_columns(cols, Eigen::Map<const Eigen::VectorXd>(delta.data(), delta.size()));
  for (size_t i = 0; i < cols.size(); ++i) {
    if (value[i] == 0.0) loads_.erase(cols[i]);
    else loads_[cols[i]] = value[i];
  }
  for (size_t i = 0; i < m.free.size(); ++i) u_.col(m.free[i]) = u_free_.segment<3>(3 * i) * m.length_scale_m;
  return u_;
}

}  // namespace deformable_gf
