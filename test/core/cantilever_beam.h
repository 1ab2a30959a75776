// A slender cantilever [0, 1] x [0, h] x [0, h], clamped at x = 0 (every vertex there
// held), loaded through the GF columns of its tip-face vertices by the traction hats
// phi_j e_z: total P = sum a_j, partly on the side faces within one cell of the tip, so
// acting at the mean lever arm a = sum_j int phi_j x dA / P. Shared by the quadratic
// tetrahedron tests and bench_element_order.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "deformable_gf/mesh/box_surface.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf::test {

struct CantileverBeam {
  double h = 0.1;
  TriangleMesh surface;
  std::vector<int> fixed, tip;
  double P = 0, lever = 0;

  /// Timoshenko tip deflection for G = 1: P a^2 (3 - a) / (6 E I) + P a / (kappa G A),
  /// kappa = 10 (1 + nu) / (12 + 11 nu) (rectangle).
  double beam_deflection(double nu) const {
    const double E = 2 * (1 + nu), I = h * h * h * h / 12, kappa = 10 * (1 + nu) / (12 + 11 * nu);
    return P * lever * lever * (3 - lever) / (6 * E * I) + P * lever / (kappa * h * h);
  }

  /// The mean z displacement of the tip-face vertices under the hats of all of them.
  double tip_deflection(const GFModel& m) const {
    const Eigen::MatrixXd xi = m.xi_pp.to_double();
    Eigen::VectorXd load = Eigen::VectorXd::Zero(xi.cols());
    for (int j : tip) load(3 * m.free_index()[j] + 2) = 1;
    const Eigen::VectorXd u = xi * load;
    double uz = 0;
    for (int j : tip) uz += u(3 * m.free_index()[j] + 2);
    return uz / tip.size();
  }
};

inline CantileverBeam cantilever_beam(const Eigen::Vector3i& cells, double h = 0.1) {
  CantileverBeam c;
  c.h = h;
  c.surface = box_surface({1, h, h}, cells);
  const TriangleMesh& s = c.surface;
  for (int v = 0; v < s.num_vertices(); ++v) {
    if (s.vertices(0, v) < 1e-9) c.fixed.push_back(v);
    if (s.vertices(0, v) > 1 - 1e-9) c.tip.push_back(v);
  }
  double moment = 0;
  const Eigen::VectorXd a = vertex_areas(s);
  for (int j : c.tip) c.P += a(j);
  for (int f = 0; f < s.num_faces(); ++f) {  // int phi_j x dA = A/12 (2 x_j + x_k + x_l)
    const Eigen::Vector3d p0 = s.vertices.col(s.faces(0, f));
    const double A = 0.5 * (s.vertices.col(s.faces(1, f)) - p0).cross(s.vertices.col(s.faces(2, f)) - p0).norm();
    double xs = 0;
    for (int k = 0; k < 3; ++k) xs += s.vertices(0, s.faces(k, f));
    for (int k = 0; k < 3; ++k)
      if (s.vertices(0, s.faces(k, f)) > 1 - 1e-9) moment += A / 12 * (xs + s.vertices(0, s.faces(k, f)));
  }
  c.lever = moment / c.P;
  return c;
}

}  // namespace deformable_gf::test
