// Simulation: counters, solver state and the last contact solve as reported values.
#include <algorithm>
#include <sstream>

#include "deformable_gf/simulation/simulation.h"

namespace deformable_gf {

void Simulation::count_refused_pose() {
  std::lock_guard<std::mutex> lock(pose_mutex_);
  ++refused_;
}

Diagnostics Simulation::diagnostics(const std::vector<bool>& stale_elsewhere,
                                    const std::vector<std::string>& tools_left_out) const {
  Diagnostics d;
  if (!model_) d.problems.push_back("no model loaded");
  for (const std::string& p : tools_left_out) d.problems.push_back("tool left out: " + p);
  if (!model_) return d;
  auto kv = [&](const std::string& k, const std::string& v) { d.values.emplace_back(k, v); };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const SimulationCounters n = counters();
  kv("constraint level", std::to_string(level_) + " of 0.." + std::to_string(finest_level()));
  kv("constrained vertices", std::to_string(solution_.constrained.size()));
  kv("contact solves", std::to_string(n.solves));
  kv("last solve [ms]", num(1e3 * n.last_solve_seconds));
  kv("last capacitance update [ms]", num(1e3 * n.last_update_seconds));
  const auto& c = solver_->inverse_counters();
  kv("capacitance refactorizations", std::to_string(c.refactorizations));
  kv("capacitance additions/deletions", std::to_string(c.additions) + "/" + std::to_string(c.deletions));
  if (const InverseCache* cache = solver_->inverse_cache()) {
    const auto& cc = cache->counters();
    const long total = cc.hits + cc.near_hits + cc.misses;
    kv("inverse cache hit rate", total ? num(double(cc.hits + cc.near_hits) / total) : "n/a");
  }
  kv("skipped: solves with nothing moved", std::to_string(n.solves_skipped_unchanged));
  kv("skipped: capacitance updates (unchanged active set)", std::to_string(n.refactor_skipped));
  kv("global deformations computed", std::to_string(n.deformations));
  const size_t roi = config_.region_of_interest.size();
  kv("region of interest", roi == 0 ? "all vertices" : std::to_string(roi) + " vertices");
  kv("rejected inputs", std::to_string(n.rejected));
  kv("refused tool poses", std::to_string(n.refused_poses));
  kv("in-contact solves", std::to_string(n.contact_solves));
  kv("unconverged in-contact solves", std::to_string(n.unconverged));
  kv("converged fraction", n.contact_solves ? num(1.0 - double(n.unconverged) / n.contact_solves) : "n/a");
  kv("contact budget exceeded", std::to_string(n.budget_exceeded));
  if (solver_->gf_pp().imposes_symmetry())  // a compression rendered from its symmetric part
    kv("definiteness softening (fraction of own compliance)",
       num(solver_->definiteness_softening()) + " (raised " + std::to_string(solver_->softening_raises()) + " times)");
  std::string stale;
  for (size_t t = 0; t < config_.tools.size(); ++t) {
    const int ti = static_cast<int>(t);
    const bool seen = tool_seen(ti);
    const bool is_stale = tool_stale(ti) || (seen && t < stale_elsewhere.size() && stale_elsewhere[t]);
    kv("tool '" + config_.tools[t].name + "' pose", !seen ? "never received" : is_stale ? "stale (older than the pose timeout)" : "fresh");
    if (seen && is_stale) stale += (stale.empty() ? "" : ", ") + config_.tools[t].name;
  }
  kv("stale tools", stale.empty() ? "none" : stale);
  const LoopStats::Summary ss = solve_times_.summary(), ds = deformation_times_.summary();
  kv("contact solve rate [Hz]", num(ss.rate_hz));
  kv("contact solve p50 [ms]", num(1e3 * ss.p50));
  kv("contact solve p99 [ms]", num(1e3 * ss.p99));
  kv("skipped: global deformation (no mesh subscriber)", std::to_string(n.deformations_skipped));
  kv("graphics (deformation) rate [Hz]", num(ds.rate_hz));
  kv("deformation p50 [ms]", num(1e3 * ds.p50));
  kv("deformation p99 [ms]", num(1e3 * ds.p99));
  if (!stale.empty()) d.problems.push_back("stale tool pose: " + stale);
  if (n.unconverged > 0) d.problems.push_back("contact active set unconverged in " + std::to_string(n.unconverged) + " solves");
  if (n.budget_exceeded > 0) d.problems.push_back("contact budget exceeded");
  return d;
}

ContactReport Simulation::contact_report() const {
  if (!model_) throw std::logic_error("no model loaded");
  ContactReport r;
  r.level = level_;
  r.frictionless = config_.contact_mode == ContactMode::Frictionless;
  r.passes = contact_.passes;
  r.converged = contact_.converged;
  for (size_t t = 0; t < config_.tools.size(); ++t) {
    r.tool_names.push_back(config_.tools[t].name);
    // the pose the contact was solved for: the buffer model's linearisation point
    r.tool_origins.push_back(t < solve_origins_.size() ? solve_origins_[t] : Eigen::Vector3d::Zero());
  }
  r.tool_force = tool_force_;
  r.tool_torque = tool_torque_;
  const ContactSolution& sol = solution_;
  const bool tools_known = contact_.tool_of_vertex.size() == sol.constrained.size();
  for (size_t i = 0; i < sol.constrained.size(); ++i) {
    r.vertex_ids.push_back(sol.constrained[i]);
    r.vertex_tool.push_back(tools_known ? std::max(0, contact_.tool_of_vertex[i]) : 0);
  }
  r.vertex_forces = sol.nodal_forces.leftCols(static_cast<Eigen::Index>(sol.constrained.size()));
  if (!sol.constrained.empty()) {
    r.contact_stiffness = solver_->contact_stiffness();
    if (!config_.tools.empty() && tools_known)
      r.tool_stiffness = solver_->translation_stiffness(contact_.tool_of_vertex, static_cast<int>(config_.tools.size()));
  }
  return r;
}

}  // namespace deformable_gf
