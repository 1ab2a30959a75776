#include "deformable_gf/contact/haptic_buffer.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "deformable_gf/haptics/haptic_clamp.h"

namespace deformable_gf {

HapticBuffer make_haptic_buffer(const CapacitanceSolver& solver, const ContactSolution& contact,
                                const std::vector<int>& tool_of_vertex,
                                const std::vector<Eigen::Vector3d>& tool_origins, double k_max) {
  const int nt = static_cast<int>(tool_origins.size());
  if (nt > kMaxHapticTools)
    throw std::invalid_argument("haptic buffer: " + std::to_string(nt) + " tools, at most " +
                                std::to_string(kMaxHapticTools));
  if (!(k_max >= 0) || !std::isfinite(k_max))
    throw std::invalid_argument("haptic buffer: k_max must be a finite stiffness >= 0 N/m");
  if (tool_of_vertex.size() != contact.constrained.size())
    throw std::invalid_argument("haptic buffer: " + std::to_string(tool_of_vertex.size()) + " tool ids for " +
                                std::to_string(contact.constrained.size()) + " constrained vertices");
  for (int t : tool_of_vertex)
    if (t < -1 || t >= nt) throw std::invalid_argument("haptic buffer: tool index " + std::to_string(t) + " out of range");
  HapticBuffer b;
  b.num_tools = nt;
  for (auto& k : b.K) k.setZero();
  const GFModel& m = solver.model();
  for (int t = 0; t < nt; ++t) b.tool[t].p0 = tool_origins[t];
  Eigen::Matrix3Xd lever = Eigen::Matrix3Xd::Zero(3, contact.constrained.size());
  for (size_t i = 0; i < contact.constrained.size(); ++i) {
    const int t = tool_of_vertex[i];
    if (t < 0) continue;
    const Eigen::Vector3d f = -contact.nodal_forces.col(i);  // on the tool
    lever.col(i) = m.length_scale_m * m.mesh.vertices.col(contact.constrained[i]) - b.tool[t].p0;
    b.tool[t].f0 += f;
    b.tool[t].tau0 += lever.col(i).cross(f);
    b.tool[t].in_contact = true;
  }
  for (auto& k : b.KT) k.setZero();
  if (!contact.constrained.empty() && nt > 0) {
    const Eigen::MatrixXd K = solver.translation_stiffness(tool_of_vertex, nt);
    const Eigen::MatrixXd KT = solver.translation_stiffness(tool_of_vertex, nt, lever);
    for (int t = 0; t < nt; ++t)
      for (int u = 0; u < nt; ++u) {
        Eigen::Matrix3d blk = K.block<3, 3>(3 * t, 3 * u), tblk = KT.block<3, 3>(3 * t, 3 * u);
        if (k_max > 0) {  // the torque blocks scale with their force blocks
          const double a = haptic_stiffness_scale(blk, k_max);
          blk *= a;
          tblk *= a;
        }
        b.K[t * kMaxHapticTools + u] = blk;
        b.KT[t * kMaxHapticTools + u] = tblk;
      }
  }
  return b;
}

HapticBuffer make_haptic_buffer(const CapacitanceSolver& solver, const ContactResult& contact,
                                const std::vector<RigidTool>& tools, double k_max) {
  std::vector<Eigen::Vector3d> origins;
  for (const RigidTool& t : tools) origins.push_back(t.pose().translation());
  return make_haptic_buffer(solver, contact.solution, contact.tool_of_vertex, origins, k_max);
}

void render_haptic_buffer(const HapticBuffer& b, const Eigen::Vector3d* p, Eigen::Vector3d* force,
                          Eigen::Vector3d* torque) {
  for (int t = 0; t < b.num_tools; ++t) {
    const HapticToolState& s = b.tool[t];
    force[t].setZero();
    torque[t].setZero();
    if (!s.in_contact) continue;
    Eigen::Vector3d df = Eigen::Vector3d::Zero(), dtau = Eigen::Vector3d::Zero();
    for (int u = 0; u < b.num_tools; ++u)
      if (b.tool[u].in_contact) {
        df -= b.K[t * kMaxHapticTools + u] * (p[u] - b.tool[u].p0);
        dtau -= b.KT[t * kMaxHapticTools + u] * (p[u] - b.tool[u].p0);
      }
    const Eigen::Vector3d f = s.f0 + df;
    if (f.dot(s.f0) <= 0) continue;  // the tool has left: contact cannot pull (unilateral)
    force[t] = f;
    // about the moved origin: sum (x_i - p) x f_i = [sum (x_i - p0) x f_i] - (p - p0) x f
    torque[t] = s.tau0 + dtau - (p[t] - s.p0).cross(f);
  }
}

}  // namespace deformable_gf
