// Constraint files for gf_solve and users' scripts (YAML; JSON is valid YAML too).
//
//   shear_modulus: 1.0e4            # [Pa], required
//   density: 1100                   # [kg/m^3], optional: gravity as body force
//   gravity: [0, 0, -9.81]          # [m/s^2], optional (this default)
//   displacements:                  # prescribed vertex displacements [m]
//     - {vertex: 12, u: [0, 0, -0.001]}
//   tractions:                      # applied vertex tractions [Pa]
//     - {vertex: 40, p: [0, 0, -100]}
//   point_loads:                    # force [N] at a point of a triangle (eq. 4.34)
//     - {triangle: 5, barycentric: [0.2, 0.3, 0.5], force: [0, 0, -1]}
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct PointLoad {
  int triangle = -1;
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< [N]
};

struct ConstraintFile {
  double shear_modulus = 0;                 ///< [Pa]
  double density = 0;                       ///< [kg/m^3], 0: no gravity
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);
  std::vector<int> displacement_ids;
  Eigen::Matrix3Xd displacements;           ///< [m]
  std::vector<int> traction_ids;
  Eigen::Matrix3Xd tractions;               ///< [Pa]
  std::vector<PointLoad> point_loads;
};

/// Reads and checks a constraint file against `model`: vertex ids and triangle ids in
/// range, barycentric coordinates non-negative and summing to 1, all numbers finite,
/// shear modulus positive. Throws std::runtime_error naming the file and the entry.
ConstraintFile read_constraint_file(const std::string& path, const GFModel& model);

/// Vertex tractions [Pa] equivalent to the applied tractions plus the point loads: a
/// point load F at barycentric w on a triangle puts nodal force w_i F on its corners,
/// i.e. traction w_i F / a_i (eq. 2.5). Returns merged, unique ids.
void applied_tractions(const ConstraintFile& c, const GFModel& model, std::vector<int>& ids,
                       Eigen::Matrix3Xd& tractions);

}  // namespace deformable_gf
