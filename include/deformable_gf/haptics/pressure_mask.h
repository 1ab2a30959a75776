// Vertex pressure masks for distributed point-like contacts (thesis 4.2.1, App. C).
//
// A point force f is spread as the traction p_j = rho_j f over the masked free
// vertices M (eq. 4.17, 4.27). The discrete density rho is collocated from a scalar
// functional, zero on the support (eq. 4.22), and normalised so that a^T rho = 1
// (eq. 4.21, 4.23): the tractions then add up to exactly f. Without a mask (a single
// vertex) the contact stiffness vanishes as the mesh is refined (Fig. 4.2, Table 4.1);
// a mask of fixed physical radius keeps it mesh-independent.
//
// Units: positions and radius in metres, rho in 1/m^2 (areas a_j in m^2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct PressureMask {
  std::vector<int> vertices;  ///< M: masked free vertex ids, ascending
  Eigen::VectorXd density;    ///< rho_j [1/m^2] for vertices[j]; sum_j a_j rho_j = 1
};

/// Linear spherical functional rho(x) = 1 - |x - c| / r for |x - c| < r, else 0 (eq. 4.24),
/// collocated at the free vertices (4.22) and normalised (4.23). `center_m` in the
/// model frame [m]. Throws std::invalid_argument for a non-finite center, radius <= 0 or
/// non-finite, or when no free vertex lies within the radius.
PressureMask spherical_pressure_mask(const GFModel& model, const Eigen::Vector3d& center_m, double radius_m);

/// The vertex mask rho^i: the spherical mask centred at free vertex i (4.2.1). It always
/// contains i. Throws std::invalid_argument if i is out of range or fixed, or radius <= 0.
PressureMask vertex_pressure_mask(const GFModel& model, int vertex, double radius_m);

/// The single-vertex limit M_i = {i}, rho_i = 1 / a_i (end of 4.2.2). Throws like
/// vertex_pressure_mask.
PressureMask single_vertex_mask(const GFModel& model, int vertex);

}  // namespace deformable_gf
