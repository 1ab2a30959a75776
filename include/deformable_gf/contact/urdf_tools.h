// Rigid tools described by URDF (parsed by urdfdom): every collision element of a link
// becomes one or more convex RigidTool parts. Meshes (any format assimp reads) become
// their convex hull, or, when they are not convex, a convex decomposition by Bullet's
// HACD. No ROS headers: links are posed by the caller (from tf2 or a PoseStamped).
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/contact/rigid_tool.h"

namespace deformable_gf {

/// One convex piece of a link's collision geometry.
struct ToolPart {
  RigidTool shape;                ///< in the part frame (a cylinder's axis is the part's z)
  Eigen::Isometry3d part_to_link; ///< the collision element's <origin>: part frame -> link frame
  std::string name;               ///< "link 'L' collision 'C'" (C = "collision[i]" when unnamed), "#k" appended per decomposition hull
};

struct ToolLink {
  std::string link;
  std::vector<ToolPart> parts;
};

enum class MeshCollision {
  ConvexHull,  ///< the convex hull of the mesh's vertices
  Decompose,   ///< a HACD convex decomposition, one part per hull
  Auto,        ///< the hull when the mesh is (nearly) convex, else the decomposition
};

struct UrdfToolOptions {
  MeshCollision mesh = MeshCollision::Auto;
  /// Auto: a closed mesh whose hull exceeds its own volume by more than this fraction of
  /// the hull volume is decomposed. (An open mesh encloses no volume: Auto takes its hull.)
  double concavity_tolerance = 0.02;
  /// HACD's concavity limit, as a fraction of the mesh's bounding-box diagonal.
  double decomposition_concavity = 0.01;
  /// At most this many hulls per mesh: HACD is rerun to merge down to it when it made more.
  int max_hulls = 32;
};

/// Maps a mesh URI that is not a file path (package://pkg/..., or any other scheme://)
/// to a file path. file:// URIs and plain paths are handled without it. An empty
/// result means "cannot resolve".
using PathResolver = std::function<std::string(const std::string& uri)>;

/// The collision geometry of every link that has some (sorted by link name), or of
/// exactly `links`, in that order, if non-empty. Relative mesh paths are relative to the
/// working directory. Throws std::invalid_argument naming the problem for: URDF that
/// urdfdom cannot parse (with its reason), a requested link that is missing or has no
/// collision geometry, a URDF with no collision geometry at all, a mesh file that is
/// missing, unreadable or flat, a package:// (or other scheme) URI without a resolver or
/// that the resolver cannot resolve, non-positive or non-finite sizes, scales or origins,
/// and invalid options.
std::vector<ToolLink> tools_from_urdf(const std::string& urdf_xml, const std::vector<std::string>& links = {},
                                      const PathResolver& resolve = {}, const UrdfToolOptions& options = {});

/// As tools_from_urdf, read from a file; relative mesh paths are relative to the file's
/// directory. A file that cannot be read is an std::invalid_argument too.
std::vector<ToolLink> tools_from_urdf_file(const std::string& path, const std::vector<std::string>& links = {},
                                           const PathResolver& resolve = {}, const UrdfToolOptions& options = {});

/// Poses every part of the link: part tool_to_object = link_to_object * part_to_link.
void set_link_pose(ToolLink& link, const Eigen::Isometry3d& link_to_object);

/// Sums per-part wrenches (force, and torque about the part origin, both in the part
/// frame, as solve_unilateral_contact reports them per tool) into one wrench about the
/// link origin in the link frame. Throws std::invalid_argument when the vectors do not
/// have one entry per part.
void link_wrench(const ToolLink& link, const std::vector<Eigen::Vector3d>& part_force,
                 const std::vector<Eigen::Vector3d>& part_torque, Eigen::Vector3d& force, Eigen::Vector3d& torque);

}  // namespace deformable_gf
