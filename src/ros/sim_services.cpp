// deformable_sim: services and diagnostics.
#include <diagnostic_msgs/DiagnosticArray.h>

#include <optional>
#include <sstream>

#include "deformable_gf/haptics/surface_point.h"
#include "sim_node.h"

namespace deformable_gf {

int DeformableSimNode::finest_level() const { return hier_ ? hier_->finest_level() : 0; }

void DeformableSimNode::use_level(int level) {
  level_ = level;
  solver_ = &hier_->solver(level);
  contact_options_.allowed = level_mask(level);
}

HapticBuffer DeformableSimNode::empty_buffer() const {
  HapticBuffer b;
  b.num_tools = static_cast<int>(tools_.size());
  for (auto& k : b.K) k.setZero();
  for (auto& k : b.KT) k.setZero();
  return b;
}

std::vector<char> DeformableSimNode::level_mask(int level) const {
  if (level >= finest_level() && model_->column_level.empty()) return {};  // every vertex
  return hier_->level_mask(level);  // the nodes of the level: hierarchical constraints (3.4)
}

bool DeformableSimNode::on_load_model(LoadModel::Request& req, LoadModel::Response& res) {
  std::string err;
  if (req.path.empty()) {
    res.success = false;
    res.message = "load_model: empty path";
  } else if (load(req.path, err)) {
    res.success = true;
    res.message = "loaded " + req.path + " (" + model_->provenance.source + ")";
    publish_topology();
    ROS_INFO("deformable_sim: %s", res.message.c_str());
  } else {
    res.success = false;
    res.message = "load_model failed, keeping " + (model_ ? model_path_ : std::string("no model")) + ": " + err;
    ROS_ERROR("deformable_sim: %s", res.message.c_str());
  }
  res.vertex_count = model_ ? model_->num_vertices() : 0;
  return true;
}

bool DeformableSimNode::on_set_level(SetConstraintLevel::Request& req, SetConstraintLevel::Response& res) {
  if (!model_) {
    res.success = false;
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  const int finest = finest_level();
  res.finest_level = finest;
  try {
    hier_->set_level(req.level);  // refuses a level above the finest, with the reason
    requested_level_ = hier_->level();  // in force from the next solve on (its solution and solver match)
    { std::lock_guard<std::mutex> lock(pose_mutex_); poses_changed_ = true; }  // re-solve at the next contact tick with the new constraints
    res.success = true;
    res.message = "constraint level " + std::to_string(requested_level_) + " of 0.." + std::to_string(finest) +
                  (requested_level_ < finest ? ": hierarchical constraints (thesis 3.4)" : ": point constraints");
  } catch (const std::invalid_argument& e) {
    res.success = false;
    res.message = std::string(e.what()) + (req.level < -1 ? " (levels are 0.." + std::to_string(finest) + ", -1: finest)" : "");
  }
  res.level = requested_level_;
  return true;
}

bool DeformableSimNode::on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!model_) {
    res.success = false;
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  // Back to the rest state: no constraints, no warm start, empty buffer model, finest level.
  try {
    for (int l : hier_->levels()) hier_->solver(l).set_constraints({});
    requested_level_ = finest_level();
    hier_->set_level(requested_level_);
    use_level(requested_level_);
    solution_ = solver_->solve(Eigen::Matrix3Xd(3, 0));
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("reset failed: ") + e.what();
    return true;
  }
  warm_start_.clear();
  contact_ = ContactResult();
  deformation_.reset();
  for (auto& p : probes_)
    if (p) p->reset();
  for (auto& f : tool_force_) f.setZero();
  for (auto& t : tool_torque_) t.setZero();
  if (haptic_) haptic_->set_buffer(empty_buffer());
  surface_dirty_ = true;
  { std::lock_guard<std::mutex> lock(pose_mutex_); poses_changed_ = true; }
  res.success = true;
  res.message = "reset to the rest state at constraint level " + std::to_string(level_);
  return true;
}

bool DeformableSimNode::on_get_stiffness(GetStiffness::Request& req, GetStiffness::Response& res) {
  const Eigen::Vector3d x(req.point.x, req.point.y, req.point.z);
  if (!model_) {
    res.success = false;
    res.message = "no model loaded (call ~load_model)";
    return true;
  }
  if (!x.allFinite()) {
    res.success = false;
    res.message = "get_stiffness: the point has NaN/Inf coordinates";
    return true;
  }
  try {
    if (!stiffness_model_)  // O(n) pressure-mask solves, once per model
      stiffness_model_ = std::make_shared<SurfaceStiffnessModel>(model_, shear_modulus_, probe_radius_, rigid_stiffness_);
    const double L = model_->length_scale_m;
    // the closest surface point through Bullet (within the object's size of the surface)
    const std::optional<SurfacePoint> found = surface_rays_->closest_point(x, object_extent_m_.norm());
    if (!found) {
      res.success = false;
      res.message = "get_stiffness: the point is farther from the surface than the object's size";
      return true;
    }
    const SurfacePoint sp = *found;
    const Eigen::Vector3d on = L * surface_position(model_->mesh, sp);
    res.surface_point.x = on.x();
    res.surface_point.y = on.y();
    res.surface_point.z = on.z();
    const Eigen::Matrix3d K = stiffness_model_->stiffness(sp), KH = stiffness_model_->haptic_stiffness(sp);
    res.support_weight = 0;
    for (int k = 0; k < 3; ++k)
      if (!model_->is_free(model_->mesh.faces(k, sp.triangle))) res.support_weight += sp.bary(k);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        res.stiffness[3 * r + c] = K(r, c);
        res.haptic_stiffness[3 * r + c] = KH(r, c);
      }
    res.success = true;
    res.message = res.support_weight > 0 ? "stiffness at the surface point closest to the query (partly on the rigid support)"
                                         : "stiffness at the surface point closest to the query";
  } catch (const std::exception& e) {
    res.success = false;
    res.message = std::string("get_stiffness failed: ") + e.what();
  }
  return true;
}

void DeformableSimNode::publish_diagnostics() {
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus st;
  st.name = ros::this_node::getName() + ": simulation";
  st.hardware_id = model_path_;
  st.level = diagnostic_msgs::DiagnosticStatus::OK;
  std::vector<std::string> problems;
  if (!model_) problems.push_back("no model loaded");
  for (const std::string& p : tool_problems_) problems.push_back("tool left out: " + p);
  auto kv = [&](const std::string& k, const std::string& v) {
    diagnostic_msgs::KeyValue p;
    p.key = k;
    p.value = v;
    st.values.push_back(p);
  };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  if (!model_) {
    st.level = diagnostic_msgs::DiagnosticStatus::ERROR;
    st.message = problems.front();
    arr.status.push_back(st);
    diag_pub_.publish(arr);
    return;
  }
  kv("constraint level", std::to_string(level_) + " of 0.." + std::to_string(finest_level()));
  kv("constrained vertices", std::to_string(solution_.constrained.size()));
  kv("contact solves", std::to_string(solves_));
  const LoopStats::Summary ss = solve_stats_.summary();
  kv("contact solve rate [Hz]", num(ss.rate_hz));
  kv("contact solve p50 [ms]", num(1e3 * ss.p50));
  kv("contact solve p99 [ms]", num(1e3 * ss.p99));
  kv("last solve [ms]", num(1e3 * last_solve_seconds_));
  kv("last capacitance update [ms]", num(1e3 * last_update_seconds_));
  const auto& c = solver_->inverse_counters();
  kv("capacitance refactorizations", std::to_string(c.refactorizations));
  kv("capacitance additions/deletions", std::to_string(c.additions) + "/" + std::to_string(c.deletions));
  if (const InverseCache* cache = solver_->inverse_cache()) {
    const auto& cc = cache->counters();
    const long total = cc.hits + cc.near_hits + cc.misses;
    kv("inverse cache hit rate", total ? num(double(cc.hits + cc.near_hits) / total) : "n/a");
  }
  kv("skipped: solves with nothing moved", std::to_string(solves_skipped_unchanged_));
  kv("skipped: capacitance updates (unchanged active set)", std::to_string(refactor_skipped_));
  kv("skipped: global deformation (no mesh subscriber)", std::to_string(deformation_skipped_));
  kv("global deformations computed", std::to_string(deformations_));
  kv("region of interest", roi_.empty() ? "all vertices" : std::to_string(roi_.size()) + " vertices");
  const LoopStats::Summary gs = graphics_stats_.summary();
  kv("graphics (deformation) rate [Hz]", num(gs.rate_hz));
  kv("deformation p50 [ms]", num(1e3 * gs.p50));
  kv("deformation p99 [ms]", num(1e3 * gs.p99));
  kv("rejected inputs", std::to_string(rejected_));
  kv("refused tool poses", std::to_string(refused_poses_));
  kv("callback errors", std::to_string(callback_errors_));
  kv("in-contact solves", std::to_string(contact_solves_));
  kv("unconverged in-contact solves", std::to_string(unconverged_));
  kv("converged fraction", contact_solves_ ? num(1.0 - double(unconverged_) / contact_solves_) : "n/a");
  if (unconverged_ > 0) problems.push_back("contact active set unconverged in " + std::to_string(unconverged_) + " solves");
  std::string stale;
  for (size_t t = 0; t < tools_.size(); ++t) {
    bool seen, is_stale;
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      seen = tool_seen_[t];
      is_stale = tool_stale_[t] || (haptic_ && seen && haptic_->stale(static_cast<int>(t)));
    }
    kv("tool '" + tools_[t].name + "' pose", !seen ? "never received" : is_stale ? "stale (older than ~pose_timeout)" : "fresh");
    if (seen && is_stale) stale += (stale.empty() ? "" : ", ") + tools_[t].name;
  }
  kv("stale tools", stale.empty() ? "none" : stale);
  if (!stale.empty()) problems.push_back("stale tool pose: " + stale);
  kv("contact budget exceeded", std::to_string(budget_exceeded_));
  if (haptic_) {
    const LoopStats::Summary hs = haptic_->step_stats().summary(), hp = haptic_->period_stats().summary();
    kv("haptic rate requested [Hz]", num(haptic_->rate()));
    kv("haptic rate achieved [Hz]", num(hp.rate_hz));
    kv("haptic period p99 [ms]", num(1e3 * hp.p99));
    kv("haptic period max [ms]", num(1e3 * hp.max));
    kv("haptic step p50 [us]", num(1e6 * hs.p50));
    kv("haptic step p99 [us]", num(1e6 * hs.p99));
    kv("haptic step max [us]", num(1e6 * hs.max));
    kv("haptic overruns", std::to_string(haptic_->overruns()));
    kv("haptic outputs dropped", std::to_string(haptic_->dropped()));
    kv("haptic realtime priority", haptic_->realtime_priority() ? "SCHED_FIFO" : "normal (no privilege)");
    kv("haptic max force [N]", num(haptic_options_.safety.max_force));
    kv("haptic max force rate [N/s]", num(haptic_options_.safety.max_force_rate));
    kv("haptic max extrapolation [m]", num(haptic_options_.max_extrapolation));
    kv("haptic passivity controller", haptic_options_.safety.passivity ? "on" : "off");
    kv("haptic steps limited (force, rate or passivity)", std::to_string(haptic_->limited()));
    kv("haptic energy dissipated by the passivity controller [J]", num(haptic_->dissipated()));
    if (hp.count > 10 && hp.rate_hz < 0.95 * haptic_->rate())
      problems.push_back("haptic loop below 95% of its rate");
  }
  if (budget_exceeded_ > 0) problems.push_back("contact budget exceeded");
  if (!problems.empty()) st.level = diagnostic_msgs::DiagnosticStatus::WARN;
  st.message = problems.empty() ? "ok" : problems.front();
  arr.status.push_back(st);
  diag_pub_.publish(arr);
}

}  // namespace deformable_gf
