// Writing a solved boundary-value problem for users' scripts: CSV or HDF5 by extension.
#pragma once

#include <string>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

/// Everything gf_solve reports, in SI units, per vertex and for the contact.
struct SolutionReport {
  Eigen::Matrix3Xd rest;          ///< [m] rest positions (3 x n)
  Eigen::Matrix3Xd displacement;  ///< [m]
  Eigen::Matrix3Xd traction;      ///< [Pa]: contact traction (constrained), applied (loaded), support (fixed), 0 (free)
  std::vector<std::string> kind;  ///< "constrained", "loaded", "fixed" or "free"
  Eigen::Vector3d contact_force = Eigen::Vector3d::Zero();   ///< [N] on the object (eq. 4.11)
  Eigen::Vector3d contact_torque = Eigen::Vector3d::Zero();  ///< [N m] about the origin
  Eigen::Matrix3d contact_stiffness = Eigen::Matrix3d::Zero();  ///< [N/m] d force / d (rigid patch translation)
};

/// .csv: one row per vertex (vertex,kind,x,y,z,ux,uy,uz,px,py,pz) after '#' comment lines
/// with the contact force, torque and stiffness; .h5: datasets of the same names.
/// Throws std::runtime_error naming the file on failure or an unknown extension.
void write_solution(const std::string& path, const SolutionReport& r);

}  // namespace deformable_gf
