// Probe planning for measured Green's functions (thesis 6.2.1): a robot presses the
// vertices of the constraint level l of a semi-regular mesh that are not held by the
// support, one at a time, along the inward vertex normal; the measured displacement
// responses give the free-surface GF block of that level. The order of the presses is
// chosen to keep the robot's travel between them short.
//
// Units: the plan is in metres (mesh coordinates times the length scale).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "deformable_gf/mesh/loop_subdivision.h"

namespace deformable_gf {

/// How hard each press goes: to a depth along the approach direction, or to a force.
struct PressSpec {
  enum class Kind { Depth, Force };
  Kind kind = Kind::Force;
  double value = 0;  ///< depth [m] or force magnitude [N], > 0
};

/// One press: where, and from which direction.
struct ProbeTarget {
  int vertex = -1;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< rest position [m]
  Eigen::Vector3d approach = Eigen::Vector3d::Zero();    ///< unit inward vertex normal (probe motion)
};

struct ProbePlan {
  int level = 0;             ///< constraint level l whose vertices are pressed
  int directions = 1;        ///< presses per vertex (press_directions)
  double tilt_rad = 0;       ///< their tilt from the approach (directions = 3)
  int num_vertices = 0;      ///< of the mesh the plan was made for (finest level)
  double length_scale_m = 1; ///< metres per mesh unit of that mesh
  std::vector<int> held;     ///< vertices held by the support (sorted), never pressed
  PressSpec press;
  std::vector<ProbeTarget> probes;  ///< in the order to press them (a vertex's directions in a row)
  double tour_length_m = 0;         ///< straight moves between consecutive probes, in plan order
  double input_order_length_m = 0;  ///< the same in ascending vertex order
};

/// The level-`level` vertices (ids [0, level_vertex_count[level])) that are not in
/// `held`, ascending. Throws std::invalid_argument for a level outside [0, levels()], a
/// held id outside the mesh, or when every vertex of the level is held.
std::vector<int> probe_vertices(const SubdivisionHierarchy& h, int level, const std::vector<int>& held);

/// Length of the open path through the columns of `points` in `order`.
double path_length(const Eigen::Matrix3Xd& points, const std::vector<int>& order);

/// A short open path through the columns of `points`: nearest neighbour from the first
/// point, and the given (identity) order, each improved by 2-opt segment reversals until
/// none shortens it; the shorter of the two. So it is never longer than the identity order.
std::vector<int> short_path(const Eigen::Matrix3Xd& points);

/// The directions a vertex is pressed in: its approach (directions = 1), or also the
/// approach tilted by `tilt_rad` towards two perpendicular tangents (directions = 3:
/// forces that span 3-space, so that all three GF columns of the vertex are measured,
/// the "spanning tractions" of thesis 6.2). Unit vectors. Throws std::invalid_argument for
/// another count or a tilt outside (0, pi/2) with 3 directions.
std::vector<Eigen::Vector3d> press_directions(const Eigen::Vector3d& approach, int directions, double tilt_rad);

/// The plan for level `level` of `h` (coordinates times `length_scale_m` are metres):
/// probe_vertices in short_path order, each pressed along press_directions of its inward
/// area-weighted vertex normal of the finest mesh. Throws std::invalid_argument for a
/// non-positive length scale or press value, and as probe_vertices and press_directions.
ProbePlan plan_probes(const SubdivisionHierarchy& h, double length_scale_m, int level, const std::vector<int>& held,
                      const PressSpec& press, int directions = 1, double tilt_rad = 0.3);

/// The probe orientation for a robot: the rotation taking the probe's z axis onto the
/// (unit) approach direction.
Eigen::Quaterniond approach_orientation(const Eigen::Vector3d& approach);

/// Writes the plan as YAML (format in docs/file_format.md, "Probe plans"), atomically.
/// `source` names the mesh or model it was made from.
void write_probe_plan(const std::string& path, const ProbePlan& plan, const std::string& source);

/// Reads a file written by write_probe_plan. Throws std::runtime_error naming the file
/// and the entry that is missing or wrong.
ProbePlan read_probe_plan(const std::string& path);

}  // namespace deformable_gf
