// The zones' responses to the solved seam and contact unknowns: each elastic zone's
// displacements and support forces from everything acting on it, and the seam forces of
// both seam kinds as each zone feels them (a rigid zone: the opposite of its neighbour's).
#include <string>

#include "deformable_gf/multizone/multizone_solver.h"
#include "deformable_gf/multizone/zone_response.h"
#include "multizone_checks.h"

namespace deformable_gf {

using namespace multizone_detail;

MultizoneSolution MultizoneSolver::respond(const std::vector<ZoneLoad>& loads, const std::vector<Eigen::Matrix3Xd>& ext,
                                           const Eigen::VectorXd& f_c, const Eigen::VectorXd& x_s) const {
  const size_t nz = zones_.size();
  MultizoneSolution sol;
  sol.zones.resize(nz);
  for (size_t k = 0; k < nz; ++k) {
    ZoneSolution& zs = sol.zones[k];
    if (is_rigid(zones_[k])) {
      zs.displacements = Eigen::Matrix3Xd::Zero(3, zones_[k].rigid_points.cols());
      continue;
    }
    const GFModel& m = *zones_[k].model;
    const Eigen::Matrix3d back = to_root(static_cast<int>(k)).transpose();  // assembly frame -> object frame
    zs.constrained = constrained_[k];
    zs.nodal_forces.resize(3, contact_inc_[k].size());
    for (size_t i = 0; i < contact_inc_[k].size(); ++i)
      zs.nodal_forces.col(i) = back * f_c.segment<3>(3 * contact_inc_[k][i].unknown);
    // Every load on the zone: tractions, constraint forces, traction seam forces, and the
    // motions of its held seam vertices (its own support stays put in its frame).
    std::vector<int> vertices = loads[k].traction_ids;
    vertices.insert(vertices.end(), zs.constrained.begin(), zs.constrained.end());
    std::vector<Eigen::Vector3d> forces;
    for (Eigen::Index i = 0; i < ext[k].cols(); ++i) forces.push_back(ext[k].col(i));
    for (Eigen::Index i = 0; i < zs.nodal_forces.cols(); ++i) forces.push_back(zs.nodal_forces.col(i));
    Eigen::Matrix3Xd D = Eigen::Matrix3Xd::Zero(3, m.fixed.size());
    for (const Incidence& e : seam_inc_[k]) {
      const Eigen::Vector3d x = e.sign * (back * x_s.segment<3>(3 * e.unknown));
      if (e.displacement) {
        D.col(m.fixed_index()[e.vertex]) += x / sigma_;
      } else {
        vertices.push_back(e.vertex);
        forces.push_back(x);
      }
    }
    for (const KnownMotion& km : known_[k]) D.col(m.fixed_index()[km.vertex]) += km.gap_sign * gap(km.seam, km.pair);
    Eigen::Matrix3Xd F(3, forces.size());
    for (size_t i = 0; i < forces.size(); ++i) F.col(i) = forces[i];
    zone_response(zones_[k], vertices, F, zs.displacements, zs.support_forces, m.has_fixed_columns() ? &D : nullptr);
  }
  // Seam forces, seam by seam in pair order. Traction pair: the unknown f on b, -f on a.
  // Held pair: each elastic side's support force there (F^a + F^b = 0 is its row); a
  // rigid side feels the opposite of its elastic neighbour's.
  std::vector<std::vector<Eigen::Vector3d>> felt(nz);
  for (size_t s = 0; s < seams_.size(); ++s) {
    const Seam& sm = seams_[s];
    Eigen::Matrix3Xd pair(3, sm.vertices_a.size());
    for (size_t j = 0; j < sm.vertices_a.size(); ++j) {
      Eigen::Vector3d on_a, on_b;
      if (sm.kind == SeamKind::Traction) {
        on_b = to_root(sm.zone_a).transpose() * x_s.segment<3>(3 * (seam_unknown_[s] + j));
        on_a = -on_b;
      } else {
        const int side[2] = {sm.zone_a, sm.zone_b};
        const int vert[2] = {sm.vertices_a[j], sm.vertices_b[j]};
        Eigen::Vector3d f[2];
        for (int i = 0; i < 2; ++i)
          if (!is_rigid(zones_[side[i]]))
            f[i] = sol.zones[side[i]].support_forces.col(zones_[side[i]].model->fixed_index()[vert[i]]);
        for (int i = 0; i < 2; ++i)
          if (is_rigid(zones_[side[i]])) f[i] = -f[1 - i];
        on_a = f[0];
        on_b = f[1];
      }
      pair.col(j) = on_b;
      felt[sm.zone_a].push_back(on_a);
      felt[sm.zone_b].push_back(on_b);
      sol.zones[sm.zone_a].seam_vertices.push_back(sm.vertices_a[j]);
      sol.zones[sm.zone_b].seam_vertices.push_back(sm.vertices_b[j]);
    }
    sol.seam_forces.push_back(pair);
  }
  for (size_t k = 0; k < nz; ++k) {
    ZoneSolution& zs = sol.zones[k];
    const Zone& z = zones_[k];
    zs.seam_forces.resize(3, felt[k].size());
    for (size_t i = 0; i < felt[k].size(); ++i) {
      zs.seam_forces.col(i) = felt[k][i];
      zs.seam_force += felt[k][i];
      zs.seam_torque += (zone_point(z, z.pose, zs.seam_vertices[i]) - z.pose.translation()).cross(felt[k][i]);
      // A held seam vertex's support force is its seam force, reported there only.
      if (!is_rigid(z) && !z.model->is_free(zs.seam_vertices[i]))
        zs.support_forces.col(z.model->fixed_index()[zs.seam_vertices[i]]).setZero();
    }
  }
  return sol;
}

}  // namespace deformable_gf
