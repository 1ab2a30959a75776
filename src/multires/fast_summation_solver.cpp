#include "deformable_gf/multires/fast_summation_solver.h"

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
void check_matching(const GFModel& m, const std::shared_ptr<const WaveletGF>& w, const SubdivisionHierarchy& h) {
  if (!w) throw std::invalid_argument("FastSummationSolver: no wavelet GFs");
  size_t rows = 0;
  bool free_only = true;
  for (const auto& d : w->domains_pp) {
    rows += d.size();
    for (int v : d) free_only = free_only && v >= 0 && v < m.num_vertices() && m.free_index()[v] >= 0;
  }
  if (w->pp.cols() != static_cast<int>(m.free.size()) || rows != m.free.size() || !free_only ||
      w->levels != h.levels() || h.mesh.num_vertices() != m.num_vertices())
    throw std::invalid_argument("FastSummationSolver: the wavelet GFs (" + std::to_string(w->pp.cols()) + " columns, " +
                                std::to_string(w->levels) + " levels) were not made from this model (" +
                                std::to_string(m.free.size()) + " free vertices) and hierarchy (" +
                                std::to_string(h.levels()) + " levels)");
}

std::unique_ptr<GFColumns> wavelet_block(const GFModel& m, const std::shared_ptr<const WaveletGF>& w,
                                         const SubdivisionHierarchy& h, WaveletGFColumns::Block b) {
  const bool pp = b == WaveletGFColumns::Block::pp;
  return std::make_unique<WaveletGFColumns>(
      w, b, WaveletRowSpace(h, pp ? w->domains_pp : w->domains_up, pp ? m.free_index() : m.fixed_index(), m.areas,
                            w->options.wavelet));
}

}  // namespace

FastSummationSolver::Blocks FastSummationSolver::make_blocks(const std::shared_ptr<const GFModel>& model,
                                                             const std::shared_ptr<const WaveletGF>& w,
                                                             const SubdivisionHierarchy& h) {
  const GFModel& m = *non_null(model);
  check_matching(m, w, h);
  Blocks b{wavelet_block(m, w, h, WaveletGFColumns::Block::pp), wavelet_block(m, w, h, WaveletGFColumns::Block::up)};
  if (m.render_symmetric_part) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(m.free.size()));
    for (size_t k = 0; k < m.free.size(); ++k)
      if (m.has_column(m.free[k])) a(static_cast<Eigen::Index>(k)) = m.areas(m.free[k]);
    static_cast<WaveletGFColumns&>(*b.pp).symmetrise(std::move(a));
  }
  return b;
}

FastSummationSolver::FastSummationSolver(std::shared_ptr<const GFModel> model, const SubdivisionHierarchy& h,
                                         double shear_modulus_pa)
    : FastSummationSolver(model, require_wavelet(model), h, shear_modulus_pa) {}

FastSummationSolver::FastSummationSolver(std::shared_ptr<const GFModel> model, std::shared_ptr<const WaveletGF> w,
                                         const SubdivisionHierarchy& h, double shear_modulus_pa)
    : FastSummationSolver(model, shear_modulus_pa, make_blocks(model, w, h)) {}

FastSummationSolver::FastSummationSolver(std::shared_ptr<const GFModel> model, double shear_modulus_pa, Blocks b)
    : CapacitanceSolver(std::move(model), shear_modulus_pa, std::move(b.pp), std::move(b.up)),
      pp_(&static_cast<const WaveletGFColumns&>(gf_pp())) {}

Eigen::VectorXd FastSummationSolver::sum_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x,
                                                 int level) const {
  return pp_->multiply_columns_to_level(cols, x, level);
}

Eigen::Matrix3Xd FastSummationSolver::displacements(const ContactSolution& sol, int level) const {
  const GFModel& m = model();
  Eigen::VectorXd extra;  // the dense 3-column responses, transformed with the GF sum so the level cuts them alike
  if (!sol.body_force.isZero() || sol.support) {
    extra = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(m.free.size()));
    if (!sol.body_force.isZero()) extra += m.gravity_pp * sol.body_force;
    if (sol.support) extra += sol.support->pp;
  }
  const Eigen::VectorXd u_free = pp_->multiply_columns_to_level(sol.load_columns, sol.loads, level, extra);  // steps 6-7
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  for (size_t i = 0; i < m.free.size(); ++i) u.col(m.free[i]) = u_free.segment<3>(3 * i) * m.length_scale_m;
  if (sol.support)
    for (size_t i = 0; i < m.fixed.size(); ++i) u.col(m.fixed[i]) = sol.support->u_m.col(i);
  return u;
}

}  // namespace deformable_gf
