// Simulation: tool poses, the contact step and prescribed-displacement frames.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "deformable_gf/haptics/haptic_clamp.h"
#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/simulation/simulation.h"

namespace deformable_gf {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
double seconds_of(Clock::time_point t) { return std::chrono::duration<double>(t.time_since_epoch()).count(); }

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

}  // namespace

void Simulation::check_tool(int tool) const {
  if (tool < 0 || tool >= static_cast<int>(config_.tools.size()))
    throw std::invalid_argument("tool index " + std::to_string(tool) + " is not one of the " +
                                std::to_string(config_.tools.size()) + " tools");
}

std::string Simulation::check_pose(const Eigen::Isometry3d& pose) const {
  if (!pose.matrix().allFinite()) return "it is not finite";
  std::lock_guard<std::mutex> lock(pose_mutex_);
  if (!(size_m_ > 0)) return "";  // no model yet
  const double d = (pose.translation() - centre_m_).norm();
  if (!(d <= 1000 * size_m_)) return "it is " + std::to_string(d) + " m from the object, more than 1000 object sizes";
  return "";
}

void Simulation::set_tool_pose(int tool, const Eigen::Isometry3d& pose, double time) {
  check_tool(tool);
  const std::string why = check_pose(pose);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  if (!why.empty()) {
    ++refused_;
    throw std::invalid_argument("tool '" + config_.tools[tool].name + "': pose refused: " + why);
  }
  tool_pose_[tool] = pose;
  tool_seen_[tool] = true;
  tool_time_[tool] = time;
  poses_changed_ = true;
}

void Simulation::refresh_tool(int tool, double time) {
  check_tool(tool);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  tool_time_[tool] = time;
}

bool Simulation::refresh_tool_if_at(int tool, const Eigen::Isometry3d& pose, double time) {
  check_tool(tool);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  if (!tool_seen_[tool] || !tool_pose_[tool].isApprox(pose, 1e-15)) return false;
  tool_time_[tool] = time;
  return true;
}

bool Simulation::tool_seen(int tool) const {
  check_tool(tool);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  return tool_seen_[tool];
}

bool Simulation::tool_stale(int tool) const {
  check_tool(tool);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  return tool_stale_[tool];
}

Eigen::Isometry3d Simulation::tool_pose(int tool) const {
  check_tool(tool);
  std::lock_guard<std::mutex> lock(pose_mutex_);
  return tool_pose_[tool];
}

// The god object of every point probe at its device position (thesis 4.2.4), and its
// local model for the haptic loop: f(p) = -K^H(x_C) (p - x_C), i.e. f0 at p0 with K^H.
void Simulation::update_probes(const std::vector<Eigen::Isometry3d>& poses, const std::vector<bool>& fresh,
                               HapticBuffer& b) {
  if (probe_level_ != level_) make_probes();  // a new constraint level: its stiffness and masks (5.3)
  for (size_t t = 0; t < probes_.size(); ++t) {
    if (!probes_[t] || !fresh[t]) continue;
    const GodObjectState& st = probes_[t]->update(poses[t].translation());
    HapticToolState& h = b.tool[t];
    h = HapticToolState();
    h.p0 = poses[t].translation();
    if (!st.in_contact) continue;
    h.in_contact = true;
    h.f0 = st.device_force;
    Eigen::Matrix3d K = stiffness_model_->haptic_stiffness(st.proxy);
    if (config_.haptic_max_stiffness > 0) K = clamp_stiffness(K, config_.haptic_max_stiffness);
    b.K[t * kMaxHapticTools + t] = K;
  }
}

StepResult Simulation::step(double now) {
  if (!model_) throw std::logic_error("Simulation::step: no model loaded");
  const size_t nt = config_.tools.size();
  StepResult r;
  std::vector<Eigen::Isometry3d> poses;
  std::vector<bool> fresh(nt);
  {
    std::lock_guard<std::mutex> lock(pose_mutex_);
    for (size_t t = 0; t < nt; ++t) {
      const double age = now - tool_time_[t];
      const bool stale = tool_seen_[t] && config_.pose_timeout > 0 && age > config_.pose_timeout;
      if (stale && !tool_stale_[t])
        r.warnings.push_back("tool '" + config_.tools[t].name + "': no pose for " + format("%.3f", age) +
                             " s (> pose_timeout); it leaves the contact");
      if (stale != tool_stale_[t]) poses_changed_ = true;  // solve again without (or with) it
      tool_stale_[t] = stale;
      fresh[t] = tool_seen_[t] && !stale;
    }
    if (!poses_changed_) {
      ++counters_.solves_skipped_unchanged;  // nothing moved: nothing to compute
      r.level = level_;
      return r;
    }
    poses_changed_ = false;
    poses = tool_pose_;
  }
  // Only tools whose pose is known and fresh take part; their pieces in the object frame.
  std::vector<RigidTool> posed;
  std::vector<int> posed_tool;
  for (size_t k = 0; k < parts_.size(); ++k) {
    const int t = part_tool_[k];
    if (!fresh[t]) continue;
    posed.push_back(parts_[k]);
    posed.back().set_pose(poses[t] * part_to_link_[k]);
    posed_tool.push_back(t);
  }
  const int previous_level = level_;
  const auto t0 = Clock::now();
  ContactResult res;
  try {
    const double max_depth = config_.max_penetration > 0 ? config_.max_penetration : 0.25 * extent_m_.maxCoeff();
    // Every frame starts at the requested level and degrades only as far as it must
    // (3.6.2): first to the finest level whose predicted capacitance update for last
    // frame's contact set fits max_update_seconds, then further while the contact set
    // exceeds max_contact_vertices. Each level has its own hierarchical CMA.
    const HierarchicalSolver::LevelChoice choice =
        hier_->choose_level(requested_level_, warm_start_, config_.max_update_seconds, 0);
    if (!choice.within_budget) ++counters_.budget_exceeded;
    if (choice.level < requested_level_)
      r.warnings.push_back(format("predicted capacitance update %.2g s exceeds max_update_seconds = %.2g s at level %.0f; "
                                  "constraint level lowered to %.0f",
                                  hier_->predicted_seconds(requested_level_, hier_->restrict_to_level(warm_start_, requested_level_)),
                                  config_.max_update_seconds, requested_level_, choice.level));
    if (level_ != choice.level) use_level(choice.level);
    for (;;) {
      res = solve_unilateral_contact(*solver_, posed, contact_options_, warm_start_, warm_tangential_);
      const double count = static_cast<double>(res.vertices.size());
      if (count <= config_.max_contact_vertices) break;
      ++counters_.budget_exceeded;
      if (level_ == 0)
        throw std::invalid_argument(format("%.0f contact vertices exceed max_contact_vertices = %.0f at the coarsest constraint level",
                                           count, config_.max_contact_vertices));
      use_level(level_ - 1);  // graceful degradation (3.6.2): coarser hierarchical constraints
      r.warnings.push_back(format("%.0f contact vertices exceed max_contact_vertices = %.0f; constraint level lowered to %.0f",
                                  count, config_.max_contact_vertices, level_));
    }
    // A tool deep inside the object is outside linear elasticity (and usually a pose
    // error): its origin inside and far from the surface (Bullet ray and distance
    // queries), or a vertex deep inside it along its normal.
    double depth = res.max_depth;
    for (size_t t = 0; t < nt; ++t) {
      if (!fresh[t]) continue;
      const Eigen::Vector3d o = poses[t].translation();
      if (!surface_rays_->contains(o)) continue;
      const auto c = surface_rays_->closest_point(o, max_depth);
      // no surface point within max_depth: deeper than that (the value is only compared)
      depth = std::max(depth, c ? (model_->length_scale_m * surface_position(model_->mesh, *c) - o).norm() : 2 * max_depth);
    }
    if (depth > max_depth) {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      ++refused_;
      throw std::invalid_argument(format("a tool is %.4f m deep inside the object, more than %.4f m (max_penetration)",
                                         depth, max_depth));
    }
    r.seconds = since(t0);
    // per-tool view: pieces -> tools
    for (int& t : res.tool_of_vertex)
      if (t >= 0) t = posed_tool[t];
    r.tool_origins.resize(nt);
    for (size_t t = 0; t < nt; ++t) r.tool_origins[t] = poses[t].translation();
    HapticBuffer buffer = make_haptic_buffer(*solver_, res.solution, res.tool_of_vertex, r.tool_origins,
                                             config_.haptic_max_stiffness);
    update_probes(poses, fresh, buffer);
    r.tool_force_object.resize(nt);
    r.tool_torque_object.resize(nt);
    render_haptic_buffer(buffer, r.tool_origins.data(), r.tool_force_object.data(), r.tool_torque_object.data());  // exact at the solve pose
    buffer.solve_id = ++buffer_id_;
    buffer_ = buffer;
  } catch (...) {
    ++counters_.rejected;
    if (level_ != previous_level) use_level(previous_level);
    hold_haptic_force();
    throw;
  }
  if (softening_solver_ != solver_) softening_solver_ = solver_, softening_raises_seen_ = 0;
  if (solver_->softening_raises() > softening_raises_seen_) {
    softening_raises_seen_ = solver_->softening_raises();
    r.warnings.push_back(format("a contact set's capacitance was not positive definite: every constrained vertex's own "
                                "compliance is now raised by %.3g of itself (definiteness softening)",
                                solver_->definiteness_softening()));
  }
  std::vector<int> before = contact_.vertices, after = res.vertices;
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  // the same set (and, frictionless, the same object normals): C^-1 is reused as it is
  if (!after.empty() && after == before) ++counters_.refactor_skipped;
  ++counters_.solves;
  if (!res.vertices.empty()) {
    ++counters_.contact_solves;
    if (!res.converged) {
      ++counters_.unconverged;
      r.warnings.push_back(format("contact active set not converged in %.0f passes (%.0f vertices infeasible); using the last pass",
                                  res.passes, res.infeasible));
    }
  }
  counters_.last_solve_seconds = r.seconds;
  solve_times_.record(seconds_of(t0), r.seconds);
  r.tool_force.resize(nt);
  r.tool_torque.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    r.tool_force[t] = poses[t].linear().transpose() * r.tool_force_object[t];
    r.tool_torque[t] = poses[t].linear().transpose() * r.tool_torque_object[t];
  }
  tool_force_ = r.tool_force;
  tool_torque_ = r.tool_torque;
  solve_origins_ = r.tool_origins;
  contact_ = std::move(res);
  warm_start_ = contact_.vertices;
  warm_tangential_ = contact_.stuck_tangential;
  if (warm_tangential_.size() != warm_start_.size()) warm_tangential_.clear();  // a result made elsewhere: no anchors
  solution_ = contact_.solution;
  r.solved = true;
  r.level = level_;
  return r;
}

PrescribedResult Simulation::set_prescribed_contacts(const std::vector<int>& S, const Eigen::Matrix3Xd& u,
                                                     const std::vector<int>& traction_ids,
                                                     const Eigen::Matrix3Xd& tractions) {
  if (!model_) throw std::logic_error("Simulation::set_prescribed_contacts: no model loaded");
  const int previous_level = level_;
  PrescribedResult out;
  try {
    if (!config_.tools.empty())
      throw std::invalid_argument("prescribed contacts while tools are configured (the tools' contact owns the constraints)");
    if (static_cast<size_t>(u.cols()) != S.size() || static_cast<size_t>(tractions.cols()) != traction_ids.size())
      throw std::invalid_argument("prescribed contacts: " + std::to_string(S.size()) + " vertices but " +
                                  std::to_string(u.cols()) + " displacements, or " + std::to_string(traction_ids.size()) +
                                  " traction vertices but " + std::to_string(tractions.cols()) + " tractions");
    auto check_ids = [&](const std::vector<int>& ids, const char* what) {
      for (int v : ids)
        if (v < 0 || v >= model_->num_vertices())
          throw std::invalid_argument(std::string("prescribed contacts: ") + what + " contains vertex id " + std::to_string(v) +
                                      " but the model has " + std::to_string(model_->num_vertices()) + " vertices");
    };
    check_ids(S, "vertex_ids");
    check_ids(traction_ids, "traction_vertex_ids");
    if (!u.allFinite() || !tractions.allFinite())
      throw std::invalid_argument("prescribed contacts: a displacement or traction is not finite (NaN or Inf)");
    // Displacements beyond the object's size are outside linear elasticity (and usually
    // a unit error); they would be rendered as enormous forces.
    const double size = extent_m_.norm();
    for (Eigen::Index i = 0; i < u.cols(); ++i)
      if (!(u.col(i).norm() <= size))
        throw std::invalid_argument("prescribed contacts: displacement of vertex " + std::to_string(S[i]) + " is " +
                                    std::to_string(u.col(i).norm()) + " m, larger than the object (" +
                                    std::to_string(size) + " m)");
    for (Eigen::Index i = 0; i < tractions.cols(); ++i)
      if (!(tractions.col(i).norm() <= 1e3 * config_.shear_modulus))
        throw std::invalid_argument("prescribed contacts: traction at vertex " + std::to_string(traction_ids[i]) + " is " +
                                    std::to_string(tractions.col(i).norm()) + " Pa, more than 1000 shear moduli");
    // the level in force: the requested one, or coarser when the predicted update is over
    // max_update_seconds (3.6.2); a coarser level keeps the constraints at its own nodes
    const HierarchicalSolver::LevelChoice choice = hier_->choose_level(requested_level_, S, config_.max_update_seconds, 0);
    if (!choice.within_budget) ++counters_.budget_exceeded;
    if (level_ != choice.level) use_level(choice.level);
    out.predicted_update_seconds = choice.predicted_seconds;
    const std::vector<char> nodes = hier_->level_mask(level_);
    std::vector<int> kept;
    Eigen::Matrix3Xd uk(3, 0);
    for (size_t i = 0; i < S.size(); ++i)
      if (nodes[S[i]] || !model_->is_free(S[i])) {  // a fixed vertex is refused below, with the reason
        kept.push_back(S[i]);
        uk.conservativeResize(3, uk.cols() + 1);
        uk.col(uk.cols() - 1) = u.col(i);
      }
    const Clock::time_point start = Clock::now();
    auto t0 = start;
    out.refactored = kept != solver_->constrained();
    if (out.refactored) solver_->set_constraints(kept);
    out.factor_seconds = since(t0);
    t0 = Clock::now();
    solution_ = solver_->solve(uk, traction_ids, tractions);
    out.force_seconds = since(t0);
    out.constrained_vertices = static_cast<int>(kept.size());
    solve_times_.record(seconds_of(start), out.factor_seconds + out.force_seconds);
  } catch (...) {
    ++counters_.rejected;
    if (level_ != previous_level) use_level(previous_level);
    throw;
  }
  counters_.last_update_seconds = out.factor_seconds;
  counters_.last_solve_seconds = out.factor_seconds + out.force_seconds;
  ++counters_.solves;
  contact_ = ContactResult();
  out.model_generation = generation_;
  out.level = level_;
  out.capacitance_rcond = solver_->capacitance_rcond();
  out.wrench = Wrench{solution_.force, solution_.torque};
  return out;
}

}  // namespace deformable_gf
