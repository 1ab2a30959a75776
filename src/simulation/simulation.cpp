// Simulation: model loading, constraint levels, reset and the outputs read on demand.
#include "deformable_gf/simulation/simulation.h"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/multires/coarse_point_mask.h"
#include "deformable_gf/multires/solver_factory.h"
#include "deformable_gf/simulation/constraint_levels.h"

namespace deformable_gf {

Simulation::Simulation(SimulationConfig config) : config_(std::move(config)) {
  config_.validate();
  contact_options_.mode = config_.contact_mode;
  contact_options_.max_passes = config_.max_passes;
  const size_t nt = config_.tools.size();
  for (size_t t = 0; t < nt; ++t)
    for (const ToolPart& p : config_.tools[t].parts) {
      parts_.push_back(p.shape);
      part_to_link_.push_back(p.part_to_link);
      part_tool_.push_back(static_cast<int>(t));
    }
  tool_pose_.assign(nt, Eigen::Isometry3d::Identity());
  tool_seen_.assign(nt, false);
  tool_stale_.assign(nt, false);
  tool_time_.assign(nt, 0.0);
  tool_force_.assign(nt, Eigen::Vector3d::Zero());
  tool_torque_.assign(nt, Eigen::Vector3d::Zero());
  solve_origins_.assign(nt, Eigen::Vector3d::Zero());
  buffer_ = empty_buffer();
}

Simulation::~Simulation() = default;

const GFModel& Simulation::model() const {
  if (!model_) throw std::logic_error("Simulation: no model loaded");
  return *model_;
}

std::string Simulation::load_model(const std::string& path) {
  LoadOptions options;
  options.decompress = config_.decompress_wavelet;
  auto loaded = std::make_shared<GFModel>(deformable_gf::load_model(path, options));
  // Forces are rendered from this compliance: an indefinite one is refused or symmetrised
  // (config().indefinite_model) before anything uses it (model/model_health.h). A
  // compressed model is measured through the fast-summation solver's GF blocks.
  HealthOptions ho;
  std::unique_ptr<CapacitanceSolver> blocks;
  if (loaded->xi_pp.cols() == 0) {
    blocks = make_solver(loaded, config_.shear_modulus);
    ho.gather_pp = [&](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                       Eigen::Ref<Eigen::MatrixXd> out) { blocks->gf_pp().gather_into(r, c, out); };
    ho.gather_up = [&](const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                       Eigen::Ref<Eigen::MatrixXd> out) { blocks->gf_up().gather_into(r, c, out); };
  }
  const RenderingCheck health = check_model_health_for_rendering(*loaded, config_.indefinite_model, ho);
  blocks.reset();
  std::string warning = load_model(std::shared_ptr<const GFModel>(std::move(loaded)), path);
  if (health.verdict != HealthVerdict::Healthy)
    warning = path + ": " + health.report + (warning.empty() ? "" : "\n" + warning);
  return warning;
}

std::string Simulation::load_model(std::shared_ptr<const GFModel> model, const std::string& path) {
  if (!model) throw std::invalid_argument("load_model: null model");
  std::string warning;
  std::shared_ptr<const HierarchicalBasis> basis = model_basis(*model, warning);
  std::unique_ptr<HierarchicalSolver> hier = make_level_solver(model, basis, config_.shear_modulus);
  hier->set_gravity(config_.gravity, config_.density);  // density 0: gravity off
  if (config_.cost_spd || config_.cost_general)
    hier->set_cost_models(config_.cost_spd.value_or(CostModel()), config_.cost_general.value_or(CostModel()));
  for (int l : hier->levels()) hier->solver(l);  // build every level now, not in a contact frame
  ContactSolution rest = hier->solver(hier->finest_level()).solve(Eigen::Matrix3Xd(3, 0));
  for (int v : config_.region_of_interest)
    if (v >= model->num_vertices())
      throw std::invalid_argument("the region of interest has vertex " + std::to_string(v) + " but the model has " +
                                  std::to_string(model->num_vertices()) + " vertices");
  auto broadphase = std::make_shared<const VertexBroadphase>(*model);
  auto rays = std::make_unique<SurfaceRayCaster>(model->mesh, model->length_scale_m);
  const Eigen::Matrix3Xd& X = model->mesh.vertices;
  const double L = model->length_scale_m;

  // nothing below throws but the probes, which are reported and left out
  model_ = std::move(model);
  model_path_ = path;
  hier_ = std::move(hier);
  basis_ = std::move(basis);
  solution_ = std::move(rest);
  contact_ = ContactResult();
  warm_start_.clear();
  warm_tangential_.clear();
  deformation_.reset();
  stiffness_model_.reset();
  contact_options_.broadphase = std::move(broadphase);
  surface_rays_ = std::move(rays);
  extent_m_ = L * (X.rowwise().maxCoeff() - X.rowwise().minCoeff());
  mean_edge_m_ = L * mean_edge_length(model_->mesh);
  requested_level_ = hier_->finest_level();
  use_level(requested_level_);
  {
    std::lock_guard<std::mutex> lock(pose_mutex_);
    centre_m_ = L * 0.5 * (X.rowwise().maxCoeff() + X.rowwise().minCoeff());
    size_m_ = extent_m_.norm();
    poses_changed_ = true;
  }
  for (auto& f : tool_force_) f.setZero();
  for (auto& t : tool_torque_) t.setZero();
  buffer_ = empty_buffer();  // no forces from the old model
  buffer_.solve_id = ++buffer_id_;
  ++generation_;
  try {
    make_probes();
  } catch (const std::exception& e) {
    warning += (warning.empty() ? "" : "; ") + std::string(e.what());
  }
#ifdef __GLIBC__
  // The load's temporaries (file buffers, the health check's matrices) and the previous
  // model are freed; give their pages back so a long-running node holds only the model.
  malloc_trim(0);
#endif
  return warning;
}

void Simulation::make_probes() {
  probes_.clear();
  probe_level_ = level_;
  probes_.resize(config_.tools.size());
  std::string problems;
  for (size_t t = 0; t < config_.tools.size(); ++t) {
    const SimulationTool& tool = config_.tools[t];
    if (!tool.point) continue;
    try {
      stiffness_model();  // O(n) pressure-mask solves, once per model
      probes_[t] = std::make_unique<PointProbe>(stiffness_model_, tool.static_friction, tool.kinetic_friction);
    } catch (const std::exception& e) {
      problems += (problems.empty() ? "" : "; ") + ("point probe '" + tool.name + "' cannot run on this model: " + e.what());
    }
  }
  if (!problems.empty()) throw std::runtime_error(problems);
}

// Point contact on the constraint level in force: pressure masks of radius probe_radius
// at the finest level of a point-GF model (4.2.2), the level's coarse point masks over its
// hierarchical GFs otherwise (5.3).
const SurfaceStiffnessModel& Simulation::stiffness_model() {
  if (stiffness_model_ && stiffness_level_ == level_) return *stiffness_model_;
  const double G = config_.shear_modulus, r = config_.probe_radius, k = config_.rigid_stiffness;
  if (model_->column_level.empty() && level_ >= hier_->finest_level()) {
    stiffness_model_ = std::make_shared<SurfaceStiffnessModel>(model_, G, r, k);
  } else {
    if (level_ > basis_->levels())
      throw std::invalid_argument("point contact on level " + std::to_string(level_) +
                                  " needs the model's subdivision hierarchy, which cannot be recovered");
    std::shared_ptr<const GFModel> lm = hier_->model(level_);
    stiffness_model_ = std::make_shared<SurfaceStiffnessModel>(lm, G, coarse_vertex_masks(*lm, *basis_, level_), r, k);
  }
  stiffness_level_ = level_;
  return *stiffness_model_;
}

int Simulation::finest_level() const { return hier_ ? hier_->finest_level() : 0; }

void Simulation::use_level(int level) {
  solver_ = &hier_->solver(level);
  level_ = level;
  // the finest level of a point-GF model constrains every vertex; coarser ones their nodes (3.4)
  if (level >= hier_->finest_level() && model_->column_level.empty()) contact_options_.allowed.clear();
  else contact_options_.allowed = hier_->level_mask(level);
}

void Simulation::set_constraint_level(int level) {
  if (!model_) throw std::logic_error("no model loaded");
  try {
    hier_->set_level(level);  // refuses a level above the finest, with the reason
  } catch (const std::invalid_argument& e) {
    if (level >= -1) throw;
    throw std::invalid_argument(std::string(e.what()) + " (levels are 0.." + std::to_string(finest_level()) + ", -1: finest)");
  }
  requested_level_ = hier_->level();
  std::lock_guard<std::mutex> lock(pose_mutex_);
  poses_changed_ = true;  // solve again with the new constraints
}

std::string Simulation::describe_level(int level) const {
  const int finest = finest_level();
  return "constraint level " + std::to_string(level) + " of 0.." + std::to_string(finest) +
         (level < finest ? ": hierarchical constraints (thesis 3.4)" : ": point constraints");
}

void Simulation::reset() {
  if (!model_) throw std::logic_error("no model loaded");
  for (int l : hier_->levels()) hier_->solver(l).set_constraints({});
  requested_level_ = hier_->finest_level();
  hier_->set_level(requested_level_);
  use_level(requested_level_);
  solution_ = solver_->solve(Eigen::Matrix3Xd(3, 0));
  warm_start_.clear();
  warm_tangential_.clear();
  contact_ = ContactResult();
  deformation_.reset();
  for (auto& p : probes_)
    if (p) p->reset();
  for (auto& f : tool_force_) f.setZero();
  for (auto& t : tool_torque_) t.setZero();
  buffer_ = empty_buffer();
  buffer_.solve_id = ++buffer_id_;
  std::lock_guard<std::mutex> lock(pose_mutex_);
  poses_changed_ = true;
}

HapticBuffer Simulation::empty_buffer() const {
  HapticBuffer b;
  b.num_tools = static_cast<int>(config_.tools.size());
  for (auto& k : b.K) k.setZero();
  for (auto& k : b.KT) k.setZero();
  return b;
}

void Simulation::hold_haptic_force() {
  HapticBuffer held = buffer_;  // the last good force, not extrapolated
  for (auto& k : held.K) k.setZero();
  for (auto& k : held.KT) k.setZero();
  held.solve_id = ++buffer_id_;
  buffer_ = held;
}

SupportWrench Simulation::support_wrench() const {
  SupportWrench w;
  if (!model_) return w;
  const Eigen::Matrix3Xd p = solver_->support_tractions(solution_);
  const double L = model_->length_scale_m;
  for (size_t j = 0; j < model_->fixed.size(); ++j) {
    const int v = model_->fixed[j];
    const Eigen::Vector3d fj = -model_->areas(v) * L * L * p.col(j);  // on the support
    w.force += fj;
    w.torque += (L * model_->mesh.vertices.col(v)).cross(fj);
  }
  return w;
}

Wrench Simulation::limited_tool_wrench(int tool, double max_force) const {
  check_tool(tool);
  if (!(max_force > 0 && std::isfinite(max_force)))
    throw std::invalid_argument("limited_tool_wrench: max_force must be a positive finite number [N], got " +
                                std::to_string(max_force));
  const double n = tool_force_[tool].norm();
  const double s = n > max_force ? max_force / n : 1.0;
  return Wrench{s * tool_force_[tool], s * tool_torque_[tool]};
}

double Simulation::haptic_extrapolation_m(double requested) const {
  if (requested > 0) return requested;
  return mean_edge_m_ > 0 ? mean_edge_m_ : 0.002;
}

Eigen::Matrix3Xd Simulation::deformation() {
  if (!model_) throw std::logic_error("no model loaded");
  using Clock = std::chrono::steady_clock;
  const Clock::time_point t0 = Clock::now();
  const std::vector<int>& roi = config_.region_of_interest;
  Eigen::Matrix3Xd full;
  if (roi.empty()) {
    full = deformation_.update(*solver_, solution_);  // only the columns whose loads changed (2.21)
  } else {
    const Eigen::Matrix3Xd u = solver_->displacements(solution_, roi);  // selective (2.39)
    full = Eigen::Matrix3Xd::Zero(3, model_->num_vertices());
    for (size_t i = 0; i < roi.size(); ++i) full.col(roi[i]) = u.col(i);
  }
  // point probes' loads (4.34), superposed: exact alone, an approximation next to
  // rigid-tool constraints (the point load does not see those constraints)
  for (const auto& p : probes_)
    if (p && p->state().in_contact) full += p->deformation();
  ++counters_.deformations;
  counters_.last_deformation_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  deformation_times_.record(std::chrono::duration<double>(t0.time_since_epoch()).count(), counters_.last_deformation_seconds);
  return full;
}

Eigen::Matrix3Xd Simulation::deformed_positions() {
  const Eigen::Matrix3Xd u = deformation();  // throws without a model
  return model_->length_scale_m * model_->mesh.vertices + u;
}

std::optional<StiffnessQuery> Simulation::stiffness(const Eigen::Vector3d& x) {
  if (!model_) throw std::logic_error("no model loaded");
  if (!x.allFinite()) throw std::invalid_argument("stiffness: the point has NaN/Inf coordinates");
  const SurfaceStiffnessModel& sm = stiffness_model();
  const std::optional<SurfacePoint> found = surface_rays_->closest_point(x, extent_m_.norm());
  if (!found) return std::nullopt;
  StiffnessQuery q;
  q.surface_point = model_->length_scale_m * surface_position(model_->mesh, *found);
  q.stiffness = sm.stiffness(*found);
  q.haptic_stiffness = sm.haptic_stiffness(*found);
  for (int k = 0; k < 3; ++k)
    if (!model_->is_free(model_->mesh.faces(k, found->triangle))) q.support_weight += found->bary(k);
  return q;
}

SimulationCounters Simulation::counters() const {
  SimulationCounters c = counters_;
  std::lock_guard<std::mutex> lock(pose_mutex_);
  c.refused_poses += refused_;
  return c;
}

}  // namespace deformable_gf
