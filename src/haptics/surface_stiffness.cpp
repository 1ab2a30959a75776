#include "deformable_gf/haptics/surface_stiffness.h"

#include <map>
#include <stdexcept>
#include <string>

#include "deformable_gf/haptics/haptic_clamp.h"
#include "deformable_gf/haptics/input_checks.h"
#include "deformable_gf/haptics/vertex_stiffness.h"

namespace deformable_gf {

Eigen::Matrix3d interpolate_stiffness(const TriangleMesh& mesh, const std::vector<Eigen::Matrix3d>& K,
                                      const SurfacePoint& x) {
  if (static_cast<int>(K.size()) != mesh.num_vertices())
    throw std::invalid_argument("interpolate_stiffness: got " + std::to_string(K.size()) + " vertex stiffnesses for " +
                                std::to_string(mesh.num_vertices()) + " vertices");
  check_surface_point(mesh, x, "interpolate_stiffness");
  const auto f = mesh.faces.col(x.triangle);
  return x.bary(0) * K[f(0)] + x.bary(1) * K[f(1)] + x.bary(2) * K[f(2)];  // eq. 4.33
}

Eigen::Matrix3Xd point_load_displacements(const GFModel& m, double G, const std::vector<PressureMask>& masks,
                                          const SurfacePoint& x, const Eigen::Vector3d& force) {
  const char* what = "point_load_displacements";
  haptics_checks::positive(G, what, "shear modulus [Pa]");
  if (static_cast<int>(masks.size()) != m.num_vertices())
    throw std::invalid_argument("point_load_displacements: got " + std::to_string(masks.size()) + " masks for " +
                                std::to_string(m.num_vertices()) + " vertices");
  check_surface_point(m.mesh, x, what);
  if (!force.allFinite()) throw std::invalid_argument("point_load_displacements: force is not finite");
  // One combined mask sum_k b_k rho^{i_k}: the three masked loads of eq. 4.34 superposed.
  std::map<int, double> density;
  for (int k = 0; k < 3; ++k) {
    const int v = m.mesh.faces(k, x.triangle);
    if (!m.is_free(v) || x.bary(k) == 0) continue;  // support share: no deformation
    const PressureMask& mk = masks[v];
    if (mk.vertices.empty()) continue;  // held through its coarse patch: a support share
    if (mk.density.size() != static_cast<Eigen::Index>(mk.vertices.size()))
      throw std::invalid_argument("point_load_displacements: mask of vertex " + std::to_string(v) +
                                  " has mismatched sizes");
    for (size_t j = 0; j < mk.vertices.size(); ++j) density[mk.vertices[j]] += x.bary(k) * mk.density(j);
  }
  if (density.empty()) return Eigen::Matrix3Xd::Zero(3, m.num_vertices());  // all on the support
  PressureMask combined;
  combined.density.resize(density.size());
  for (const auto& [v, rho] : density) {
    combined.density(combined.vertices.size()) = rho;
    combined.vertices.push_back(v);
  }
  return mask_load_displacements(m, G, combined, force);
}

namespace {

const GFModel& checked(const std::shared_ptr<const GFModel>& model, double G, double radius, double k_rigid) {
  const char* what = "SurfaceStiffnessModel";
  if (!model) throw std::invalid_argument("SurfaceStiffnessModel: null model");
  haptics_checks::positive(G, what, "shear modulus [Pa]");
  haptics_checks::positive(radius, what, "mask radius [m]");
  haptics_checks::positive(k_rigid, what, "rigid stiffness [N/m]");
  const std::string problem = model->validate();
  if (!problem.empty()) throw std::invalid_argument("SurfaceStiffnessModel: invalid model: " + problem);
  return *model;
}

}  // namespace

SurfaceStiffnessModel::SurfaceStiffnessModel(std::shared_ptr<const GFModel> model, double G, double mask_radius_m,
                                             double rigid_stiffness)
    : SurfaceStiffnessModel(model, G,
                            vertex_pressure_masks(checked(model, G, mask_radius_m, rigid_stiffness), mask_radius_m),
                            mask_radius_m, rigid_stiffness) {}

SurfaceStiffnessModel::SurfaceStiffnessModel(std::shared_ptr<const GFModel> model, double G, std::vector<PressureMask> masks,
                                             double mask_radius_m, double rigid_stiffness)
    : model_(std::move(model)), G_(G), radius_(mask_radius_m), k_rigid_(rigid_stiffness), masks_(std::move(masks)) {
  checked(model_, G_, radius_, k_rigid_);
  K_ = vertex_stiffnesses(*model_, G_, masks_, k_rigid_);
  KH_ = clamp_stiffnesses(K_, k_rigid_);
}

}  // namespace deformable_gf
