#include "deformable_gf/haptics/vertex_stiffness.h"

#include <Eigen/LU>
#include <stdexcept>
#include <string>

#include "deformable_gf/haptics/input_checks.h"

namespace deformable_gf {
namespace {

void check_mask(const GFModel& m, const PressureMask& mask, const char* what) {
  if (mask.vertices.empty()) throw std::invalid_argument(std::string(what) + ": empty pressure mask");
  if (mask.density.size() != static_cast<Eigen::Index>(mask.vertices.size()))
    throw std::invalid_argument(std::string(what) + ": pressure mask has " + std::to_string(mask.vertices.size()) +
                                " vertices but " + std::to_string(mask.density.size()) + " densities");
  if (!mask.density.allFinite()) throw std::invalid_argument(std::string(what) + ": pressure mask density is not finite");
  for (int v : mask.vertices) haptics_checks::free_vertex(m, v, what);
}

// Scalar columns of Xi_pp (free-block positions) of the mask's vertices.
void mask_columns(const GFModel& m, const PressureMask& mask, std::vector<Eigen::Index>& cols) {
  std::vector<int> pos;
  for (int v : mask.vertices) pos.push_back(m.free_index()[v]);
  cols = scalar_indices(pos);
}

}  // namespace

Eigen::Matrix3d mask_compliance(const GFModel& m, double G, int vertex, const PressureMask& mask) {
  const char* what = "mask_compliance";
  haptics_checks::positive(G, what, "shear modulus [Pa]");
  haptics_checks::free_row(m, vertex, what);  // the masked vertices need columns, the row does not
  check_mask(m, mask, what);
  std::vector<Eigen::Index> cols;
  mask_columns(m, mask, cols);
  const std::vector<Eigen::Index> rows = scalar_indices({m.free_index()[vertex]});
  const Eigen::MatrixXd xi = m.xi_pp.gather(rows, cols);  // 3 x 3|M|: blocks Xi_ij
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (size_t j = 0; j < mask.vertices.size(); ++j) c += mask.density(j) * xi.middleCols<3>(3 * j);
  // u = L u^, u^ = sum rho^_j Xi_ij f^ with rho^ = L^2 rho, f^ = f / (G L^2): u = (L / G) sum rho_j Xi_ij f.
  return c * (m.length_scale_m / G);
}

Eigen::Matrix3d elastic_vertex_stiffness(const GFModel& m, double G, int vertex, const PressureMask& mask) {
  const Eigen::Matrix3d c = mask_compliance(m, G, vertex, mask);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(c);
  if (!lu.isInvertible() || lu.rcond() < 1e-12)
    throw std::invalid_argument("elastic_vertex_stiffness: masked compliance of vertex " + std::to_string(vertex) +
                                " is singular (rcond " + std::to_string(lu.rcond()) + ")");
  return lu.inverse();  // eq. 4.29
}

Eigen::Matrix3d rigid_vertex_stiffness(double k_rigid) {
  haptics_checks::positive(k_rigid, "rigid_vertex_stiffness", "rigid stiffness k_rigid [N/m]");
  return k_rigid * Eigen::Matrix3d::Identity();  // eq. 4.31
}

std::vector<PressureMask> vertex_pressure_masks(const GFModel& m, double radius_m) {
  haptics_checks::positive(radius_m, "vertex_pressure_masks", "radius [m]");
  std::vector<PressureMask> masks(m.num_vertices());
  for (int v : m.free) masks[v] = vertex_pressure_mask(m, v, radius_m);
  return masks;
}

std::vector<Eigen::Matrix3d> vertex_stiffnesses(const GFModel& m, double G, const std::vector<PressureMask>& masks,
                                                double k_rigid) {
  if (static_cast<int>(masks.size()) != m.num_vertices())
    throw std::invalid_argument("vertex_stiffnesses: got " + std::to_string(masks.size()) + " masks for " +
                                std::to_string(m.num_vertices()) + " vertices");
  const Eigen::Matrix3d KR = rigid_vertex_stiffness(k_rigid);
  std::vector<Eigen::Matrix3d> K(m.num_vertices(), KR);  // eq. 4.32 at the support
  for (int v : m.free)
    if (!masks[v].vertices.empty()) K[v] = elastic_vertex_stiffness(m, G, v, masks[v]);  // empty: held (coarse patch)
  return K;
}

Eigen::Matrix3Xd mask_load_displacements(const GFModel& m, double G, const PressureMask& mask,
                                         const Eigen::Vector3d& force) {
  const char* what = "mask_load_displacements";
  haptics_checks::positive(G, what, "shear modulus [Pa]");
  check_mask(m, mask, what);
  if (!force.allFinite()) throw std::invalid_argument("mask_load_displacements: force is not finite");
  std::vector<Eigen::Index> cols;
  mask_columns(m, mask, cols);
  const double L = m.length_scale_m;
  // p^_j = rho_j f / G (nondimensional traction), eq. 4.27.
  Eigen::VectorXd loads(cols.size());
  for (size_t j = 0; j < mask.vertices.size(); ++j) loads.segment<3>(3 * j) = mask.density(j) * force / G;
  const Eigen::VectorXd u_free = m.xi_pp.multiply_columns(cols, loads);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.num_vertices());
  for (size_t i = 0; i < m.free.size(); ++i) u.col(m.free[i]) = u_free.segment<3>(3 * i) * L;
  return u;
}

}  // namespace deformable_gf
