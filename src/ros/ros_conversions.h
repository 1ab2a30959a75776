// Conversions between deformable_gf messages and the ROS-free core.
#pragma once

#include <deformable_gf/ContactConstraints.h>
#include <deformable_gf/DeformedSurface.h>
#include <deformable_gf/SurfaceTopology.h>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Wrench.h>
#include <shape_msgs/Mesh.h>
#include <visualization_msgs/Marker.h>
#include <xmlrpcpp/XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"

namespace deformable_gf {

/// Contact constraints unpacked from a message (SI units, object frame).
struct ContactInput {
  std::vector<int> constrained;
  Eigen::Matrix3Xd displacements;
  std::vector<int> traction_ids;
  Eigen::Matrix3Xd tractions;
};

/// Unpacks `msg`; returns an empty string on success, else what is wrong with it (an array
/// length mismatch). Values and ids are checked by Simulation::set_prescribed_contacts.
std::string contacts_from_msg(const ContactConstraints& msg, ContactInput& out);

SurfaceTopology topology_msg(const GFModel& model, const std::string& path, uint32_t generation);

/// Positions (3 x n) [m] as points.
std::vector<geometry_msgs::Point> points_msg(const Eigen::Matrix3Xd& x);

/// RViz TRIANGLE_LIST of the deformed surface.
void fill_marker(const GFModel& model, const std::vector<geometry_msgs::Point>& positions,
                 visualization_msgs::Marker& marker);

geometry_msgs::Wrench wrench_msg(const ContactSolution& sol);
geometry_msgs::Wrench wrench_msg(const Eigen::Vector3d& force, const Eigen::Vector3d& torque);

/// The rest surface as a shape_msgs/Mesh [m].
shape_msgs::Mesh shape_mesh(const GFModel& model);

/// A pose message as an isometry, if pose_from_quaternion takes it.
std::optional<Eigen::Isometry3d> pose_from_msg(const geometry_msgs::Pose& msg);

/// A parameter-server value (e.g. a whole namespace) as a YAML tree, for
/// read_node_parameters; values of types YAML has no word for (date, binary) are null.
YAML::Node yaml_from_xmlrpc(XmlRpc::XmlRpcValue& v);

}  // namespace deformable_gf
