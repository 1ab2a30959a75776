#include "deformable_gf/simulation/zoned_object.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "deformable_gf/simulation/tool_poses.h"

namespace deformable_gf {

namespace {

// The largest motion between two poses of a zone's points: |D x| is convex in x for the
// affine D = T1 - T0, so the corners of the points' bounding box bound it.
double largest_motion(const Zone& z, const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Matrix3Xd X = z.model ? Eigen::Matrix3Xd(z.model->length_scale_m * z.model->mesh.vertices) : z.rigid_points;
  const Eigen::Vector3d lo = X.rowwise().minCoeff(), hi = X.rowwise().maxCoeff();
  double d = 0;
  for (int c = 0; c < 8; ++c) {
    const Eigen::Vector3d x((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    d = std::max(d, (a * x - b * x).norm());
  }
  return d;
}

}  // namespace

ZonedObject::ZonedObject(const std::string& zone_file, double default_shear_modulus_pa) {
  ZoneFileOptions o;
  o.default_shear_modulus_pa = default_shear_modulus_pa;
  file_ = read_zone_file(zone_file, o);
}

std::vector<std::string> ZonedObject::frames() const {
  std::vector<std::string> f;
  for (const ZoneFileEntry& e : file_.entries) f.push_back(e.frame);
  return f;
}

const MultizoneSolver& ZonedObject::solver() const {
  if (!solver_) throw std::logic_error("ZonedObject: the zones are not bonded yet (no frame poses given)");
  return *solver_;
}

bool ZonedObject::set_frame_poses(const std::vector<Eigen::Isometry3d>& frame_poses, double tolerance_m) {
  const size_t nz = file_.zones.size();
  if (frame_poses.size() != nz)
    throw std::invalid_argument("ZonedObject: " + std::to_string(frame_poses.size()) + " frame poses for " +
                                std::to_string(nz) + " zones");
  std::vector<Eigen::Isometry3d> poses(nz);
  for (size_t k = 0; k < nz; ++k) poses[k] = frame_poses[k] * file_.entries[k].offset;
  if (!solver_) {
    std::vector<Zone> zones = file_.zones;
    for (size_t k = 0; k < nz; ++k) zones[k].pose = poses[k];
    solver_ = std::make_unique<MultizoneSolver>(std::move(zones), file_.seams);
    poses_ = poses;
    return true;
  }
  bool moved = false;
  for (size_t k = 0; k < nz; ++k) moved = moved || largest_motion(file_.zones[k], poses[k], poses_[k]) > tolerance_m;
  if (!moved) return false;
  solver_->set_zone_poses(poses);  // throws for a pose that is not rigid, keeping the last ones
  poses_ = poses;
  return true;
}

std::shared_ptr<const UnionModel> ZonedObject::make_union(double shear_modulus_pa) {
  const auto t0 = std::chrono::steady_clock::now();
  auto u = std::make_shared<const UnionModel>(build_union_model(solver(), shear_modulus_pa));
  union_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++unions_;
  return u;
}

bool ZonedObject::update(Simulation& sim, const std::vector<Eigen::Isometry3d>& frame_poses, const std::string& name) {
  pending_ = set_frame_poses(frame_poses) || pending_;
  if (!pending_) return false;
  std::shared_ptr<const UnionModel> u = make_union(sim.config().shear_modulus);
  sim.load_model(u->model, name);
  current_ = std::move(u);
  pending_ = false;
  return true;
}

bool ZonedObject::update(Simulation& sim, const std::string& object_frame, const FrameLookup& lookup,
                         const std::string& name) {
  std::vector<Eigen::Isometry3d> poses;
  for (const std::string& frame : frames()) {
    const std::optional<Eigen::Isometry3d> p =
        in_object_frame(frame, object_frame) ? Eigen::Isometry3d::Identity() : lookup(frame);
    if (!p) {  // retried at the next update
      ++frame_failures_;
      return false;
    }
    poses.push_back(*p);
  }
  return update(sim, poses, name);
}

std::vector<std::string> ZonedObject::frames_to_look_up(const std::string& object_frame) const {
  std::vector<std::string> out;
  for (const std::string& f : frames())
    if (!in_object_frame(f, object_frame) && std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  return out;
}

std::string ZonedObject::seam_name(int seam) const {
  const Seam& sm = file_.seams.at(seam);
  return file_.entries[sm.zone_a].name + "_" + file_.entries[sm.zone_b].name;
}

void ZonedObject::diagnostics(Diagnostics& d) const {
  d.values.emplace_back("zones", std::to_string(file_.zones.size()) + " zones, " + std::to_string(file_.seams.size()) + " seams");
  d.values.emplace_back("zone unions made", std::to_string(unions_));
  d.values.emplace_back("zone union seconds (last)", std::to_string(union_seconds_));
  d.values.emplace_back("seam refactorisations", std::to_string(refactorisations()));
  d.values.emplace_back("zone frame lookups failed", std::to_string(frame_failures_));
  if (!current_) d.problems.insert(d.problems.begin(), "the zones are not bonded: their frames have no transform yet");
}

ZonedObject::Wrenches ZonedObject::wrenches(const UnionModel& u, const ContactSolution& sol) const {
  const MultizoneSolver& s = solver();
  for (int v : sol.constrained)
    if (v < 0 || v >= u.model->num_vertices())
      throw std::invalid_argument("ZonedObject::wrenches: vertex " + std::to_string(v) + " is not on the union");
  const MultizoneSolution m = s.solve(union_loads(u, s, sol.constrained, sol.nodal_forces));
  Wrenches out;
  for (size_t j = 0; j < s.seams().size(); ++j) {
    const Seam& sm = s.seams()[j];
    SeamWrench w;
    w.zone_a = sm.zone_a;
    w.zone_b = sm.zone_b;
    const Zone& b = s.zones()[sm.zone_b];  // points, not whole surfaces: this runs with every solve
    for (int v : sm.vertices_b) w.point += zone_point_m(b, v);
    w.point /= static_cast<double>(sm.vertices_b.size());
    for (size_t i = 0; i < sm.vertices_b.size(); ++i) {
      const Eigen::Vector3d f = m.seam_forces[j].col(i);
      w.wrench.force += f;
      w.wrench.torque += (zone_point_m(b, sm.vertices_b[i]) - w.point).cross(f);
    }
    out.seams.push_back(w);
  }
  for (size_t k = 0; k < s.zones().size(); ++k) {
    const Zone& z = s.zones()[k];
    const ZoneSolution& zs = m.zones[k];
    Wrench w;
    if (is_rigid(z)) {
      w.force = zs.seam_force;
      w.torque = zs.seam_torque;
    } else {
      for (size_t i = 0; i < z.model->fixed.size(); ++i) {
        const Eigen::Vector3d f = -zs.support_forces.col(i);  // the zone on its support
        w.force += f;
        w.torque += (zone_point_m(z, z.model->fixed[i]) - z.pose.translation()).cross(f);
      }
    }
    out.zones.push_back(w);
  }
  return out;
}

std::vector<Wrench> ZonedObject::carrier_wrenches(const ContactSolution& sol) const {
  if (!current_) throw std::logic_error("ZonedObject: no union loaded yet");
  const Wrenches w = wrenches(*current_, sol);
  std::vector<Wrench> out;
  for (const SeamWrench& s : w.seams) out.push_back(s.wrench);
  out.insert(out.end(), w.zones.begin(), w.zones.end());
  return out;
}

std::vector<std::string> ZonedObject::carrier_names(const std::function<bool(const std::string&)>& valid) const {
  std::vector<std::string> out;
  for (size_t s = 0; s < file_.seams.size(); ++s) {
    const std::string name = seam_name(static_cast<int>(s));
    out.push_back("seam/" + (valid(name) ? name : std::to_string(s)));  // zone names need not be topic names
  }
  for (size_t k = 0; k < file_.entries.size(); ++k)
    out.push_back("zone/" + (valid(file_.entries[k].name) ? file_.entries[k].name : std::to_string(k)));
  return out;
}

}  // namespace deformable_gf
