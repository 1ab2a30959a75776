#include "ros_conversions.h"

#include <tf2_eigen/tf2_eigen.h>

#include "deformable_gf/simulation/tool_poses.h"

namespace deformable_gf {

std::string contacts_from_msg(const ContactConstraints& msg, ContactInput& out) {
  if (msg.vertex_ids.size() != msg.displacements.size())
    return "contacts message has " + std::to_string(msg.vertex_ids.size()) + " vertex_ids but " +
           std::to_string(msg.displacements.size()) + " displacements";
  if (msg.traction_vertex_ids.size() != msg.tractions.size())
    return "contacts message has " + std::to_string(msg.traction_vertex_ids.size()) + " traction_vertex_ids but " +
           std::to_string(msg.tractions.size()) + " tractions";
  // ids beyond int become negative: refused by the simulation as out of range
  out.constrained.assign(msg.vertex_ids.begin(), msg.vertex_ids.end());
  out.traction_ids.assign(msg.traction_vertex_ids.begin(), msg.traction_vertex_ids.end());
  out.displacements.resize(3, msg.displacements.size());
  for (size_t i = 0; i < msg.displacements.size(); ++i)
    out.displacements.col(i) << msg.displacements[i].x, msg.displacements[i].y, msg.displacements[i].z;
  out.tractions.resize(3, msg.tractions.size());
  for (size_t i = 0; i < msg.tractions.size(); ++i)
    out.tractions.col(i) << msg.tractions[i].x, msg.tractions[i].y, msg.tractions[i].z;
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
  t.rest_positions = points_msg(model.length_scale_m * model.mesh.vertices);
  t.fixed_vertex_ids.assign(model.fixed.begin(), model.fixed.end());
  return t;
}

std::vector<geometry_msgs::Point> points_msg(const Eigen::Matrix3Xd& x) {
  std::vector<geometry_msgs::Point> out(x.cols());
  for (Eigen::Index v = 0; v < x.cols(); ++v) out[v] = tf2::toMsg(Eigen::Vector3d(x.col(v)));
  return out;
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

geometry_msgs::Wrench wrench_msg(const ContactSolution& sol) { return wrench_msg(sol.force, sol.torque); }

geometry_msgs::Wrench wrench_msg(const Eigen::Vector3d& f, const Eigen::Vector3d& t) {
  geometry_msgs::Wrench w;
  tf2::toMsg(f, w.force);
  tf2::toMsg(t, w.torque);
  return w;
}

shape_msgs::Mesh shape_mesh(const GFModel& model) {
  shape_msgs::Mesh m;
  m.vertices = points_msg(model.length_scale_m * model.mesh.vertices);
  m.triangles.resize(model.mesh.num_faces());
  for (int f = 0; f < model.mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) m.triangles[f].vertex_indices[k] = model.mesh.faces(k, f);
  return m;
}

std::optional<Eigen::Isometry3d> pose_from_msg(const geometry_msgs::Pose& p) {
  return pose_from_quaternion(Eigen::Vector3d(p.position.x, p.position.y, p.position.z),
                              Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z));
}

YAML::Node yaml_from_xmlrpc(XmlRpc::XmlRpcValue& v) {
  using V = XmlRpc::XmlRpcValue;
  switch (v.getType()) {
    case V::TypeBoolean: return YAML::Node(static_cast<bool>(v));
    case V::TypeInt: return YAML::Node(static_cast<int>(v));
    case V::TypeDouble: return YAML::Node(static_cast<double>(v));
    case V::TypeString: return YAML::Node(static_cast<std::string>(v));
    case V::TypeArray: {
      YAML::Node n(YAML::NodeType::Sequence);
      for (int i = 0; i < v.size(); ++i) n.push_back(yaml_from_xmlrpc(v[i]));
      return n;
    }
    case V::TypeStruct: {
      YAML::Node n(YAML::NodeType::Map);
      for (auto& kv : v) n[kv.first] = yaml_from_xmlrpc(kv.second);
      return n;
    }
    default: return YAML::Node(YAML::NodeType::Null);
  }
}

}  // namespace deformable_gf
