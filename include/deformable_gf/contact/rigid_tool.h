// Rigid tools (manipulanda) as convex collision shapes; every geometric query goes
// through Bullet (GJK/EPA signed distance), kept behind this Eigen-only interface.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <optional>

namespace deformable_gf {

/// Closest point of a tool's surface to a query point.
struct ToolQuery {
  double signed_distance = 0;                             ///< [m], negative inside the tool
  Eigen::Vector3d surface_point = Eigen::Vector3d::Zero();  ///< on the tool surface [m]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();         ///< outward unit normal of the tool there
};

class RigidTool {
 public:
  /// Shapes in the tool frame; the cylinder's axis is z. Throw std::invalid_argument for
  /// non-positive or non-finite sizes, or fewer than 4 hull points.
  static RigidTool sphere(double radius);
  static RigidTool box(const Eigen::Vector3d& half_extents);
  static RigidTool cylinder(double radius, double half_height);
  static RigidTool convex_hull(const Eigen::Matrix3Xd& points);

  void set_pose(const Eigen::Isometry3d& tool_to_object) { pose_ = tool_to_object; }
  const Eigen::Isometry3d& pose() const { return pose_; }

  /// Signed distance, closest surface point and normal for a point in the object frame.
  ToolQuery query(const Eigen::Vector3d& point) const;

  /// Distance t >= 0 along the unit direction `dir` from `origin` at which the ray first
  /// touches the tool, if it does within `max_t` [m] (0 for an origin inside). Newton's
  /// method on the signed distance (Bullet GJK/EPA), which is convex along a line for a
  /// convex shape, so the iterates approach the first root from below and never skip it.
  std::optional<double> ray_entry(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_t) const;

  /// Signed gap of a point along the unit direction `dir`: for a point outside, the
  /// distance it must move along `dir` to touch the tool (if within `max_gap`); for a
  /// point inside, minus the distance it must move against `dir` to leave it. This is
  /// the gap of node-based contact with a constraint direction (the object's outward
  /// normal): never the far side of the tool, however deep the point is.
  std::optional<double> gap_along(const Eigen::Vector3d& point, const Eigen::Vector3d& dir, double max_gap) const;

  /// Axis-aligned bounds in the object frame, for culling before exact queries.
  void bounds(Eigen::Vector3d& lo, Eigen::Vector3d& hi) const;

  struct Shape;  ///< the Bullet shape (opaque)

 private:
  std::optional<double> ray_entry_from(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double max_t,
                                       ToolQuery at_origin) const;
  explicit RigidTool(std::shared_ptr<const Shape> shape) : shape_(std::move(shape)) {}
  std::shared_ptr<const Shape> shape_;
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();
};

}  // namespace deformable_gf
