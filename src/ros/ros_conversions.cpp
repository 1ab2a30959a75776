#include "ros_conversions.h"

#include <cmath>

namespace deformable_gf {
namespace {

bool finite(const geometry_msgs::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

std::string contacts_from_msg(const ContactConstraints& msg, int num_vertices, ContactInput& out) {
  if (msg.vertex_ids.size() != msg.displacements.size())
    return "contacts message has " + std::to_string(msg.vertex_ids.size()) + " vertex_ids but " +
           std::to_string(msg.displacements.size()) + " displacements";
  if (msg.traction_vertex_ids.size() != msg.tractions.size())
    return "contacts message has " + std::to_string(msg.traction_vertex_ids.size()) +
           " traction_vertex_ids but " + std::to_string(msg.tractions.size()) + " tractions";
  auto check_ids = [&](const std::vector<uint32_t>& ids, const char* field, std::vector<int>& dst) -> std::string {
    dst.clear();
    for (uint32_t id : ids) {
      if (id >= static_cast<uint32_t>(num_vertices))
        return std::string("contacts message: ") + field + " contains vertex id " + std::to_string(id) +
               " but the model has " + std::to_string(num_vertices) + " vertices";
      dst.push_back(static_cast<int>(id));
    }
    return "";
  };
  std::string err = check_ids(msg.vertex_ids, "vertex_ids", out.constrained);
  if (!err.empty()) return err;
  err = check_ids(msg.traction_vertex_ids, "traction_vertex_ids", out.traction_ids);
  if (!err.empty()) return err;
  out.displacements.resize(3, msg.displacements.size());
  for (size_t i = 0; i < msg.displacements.size(); ++i) {
    const auto& d = msg.displacements[i];
    if (!finite(d))
      return "contacts message: displacement of vertex " + std::to_string(msg.vertex_ids[i]) + " is not finite (NaN or Inf)";
    out.displacements.col(i) << d.x, d.y, d.z;
  }
  out.tractions.resize(3, msg.tractions.size());
  for (size_t i = 0; i < msg.tractions.size(); ++i) {
    const auto& t = msg.tractions[i];
    if (!finite(t))
      return "contacts message: traction at vertex " + std::to_string(msg.traction_vertex_ids[i]) + " is not finite (NaN or Inf)";
    out.tractions.col(i) << t.x, t.y, t.z;
  }
  return "";
}

SurfaceTopology topology_msg(const GFModel& model, const std::string& path, uint32_t generation) {
  SurfaceTopology t;
  t.model_generation = generation;
  t.model_path = path;
  t.vertex_count = model.num_vertices();
  t.triangles.reserve(3 * model.mesh.num_faces());
  for (int f = 0; f < model.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) t.triangles.push_back(model.mesh.faces(k, f));
  fill_positions(model, Eigen::Matrix3Xd::Zero(3, model.num_vertices()), t.rest_positions);
  t.fixed_vertex_ids.assign(model.fixed.begin(), model.fixed.end());
  return t;
}

void fill_positions(const GFModel& model, const Eigen::Matrix3Xd& u, std::vector<geometry_msgs::Point>& out) {
  out.resize(model.num_vertices());
  for (int v = 0; v < model.num_vertices(); ++v) {
    const Eigen::Vector3d x = model.length_scale_m * model.mesh.vertices.col(v) + u.col(v);
    out[v].x = x.x();
    out[v].y = x.y();
    out[v].z = x.z();
  }
}

void fill_marker(const GFModel& model, const std::vector<geometry_msgs::Point>& positions,
                 visualization_msgs::Marker& marker) {
  marker.ns = "deformable_gf";
  marker.id = 0;
  marker.type = visualization_msgs::Marker::TRIANGLE_LIST;
  marker.action = visualization_msgs::Marker::ADD;
  marker.pose.orientation.w = 1.0;
  marker.scale.x = marker.scale.y = marker.scale.z = 1.0;
  marker.color.r = 0.85f;
  marker.color.g = 0.55f;
  marker.color.b = 0.35f;
  marker.color.a = 1.0f;
  marker.points.resize(3 * model.mesh.num_faces());
  for (int f = 0; f < model.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) marker.points[3 * f + k] = positions[model.mesh.faces(k, f)];
}

geometry_msgs::Wrench wrench_msg(const ContactSolution& sol) {
  geometry_msgs::Wrench w;
  w.force.x = sol.force.x();
  w.force.y = sol.force.y();
  w.force.z = sol.force.z();
  w.torque.x = sol.torque.x();
  w.torque.y = sol.torque.y();
  w.torque.z = sol.torque.z();
  return w;
}

geometry_msgs::Wrench wrench_msg(const Eigen::Vector3d& f, const Eigen::Vector3d& t) {
  geometry_msgs::Wrench w;
  w.force.x = f.x();
  w.force.y = f.y();
  w.force.z = f.z();
  w.torque.x = t.x();
  w.torque.y = t.y();
  w.torque.z = t.z();
  return w;
}

shape_msgs::Mesh shape_mesh(const GFModel& model) {
  shape_msgs::Mesh m;
  m.vertices.resize(model.num_vertices());
  for (int v = 0; v < model.num_vertices(); ++v) {
    const Eigen::Vector3d x = model.length_scale_m * model.mesh.vertices.col(v);
    m.vertices[v].x = x.x();
    m.vertices[v].y = x.y();
    m.vertices[v].z = x.z();
  }
  m.triangles.resize(model.mesh.num_faces());
  for (int f = 0; f < model.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) m.triangles[f].vertex_indices[k] = model.mesh.faces(k, f);
  return m;
}

bool pose_from_msg(const geometry_msgs::Pose& p, Eigen::Isometry3d& out) {
  const Eigen::Vector3d t(p.position.x, p.position.y, p.position.z);
  Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
  if (!t.allFinite() || !q.coeffs().allFinite()) return false;
  const double n = q.norm();
  if (!(std::abs(n - 1.0) <= 1e-3)) return false;  // a unit quaternion, up to a driver's rounding
  q.normalize();
  out = Eigen::Isometry3d::Identity();
  out.linear() = q.toRotationMatrix();
  out.translation() = t;
  return true;
}

}  // namespace deformable_gf
