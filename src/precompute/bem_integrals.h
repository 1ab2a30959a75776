// Element integrals of the Kelvin fundamental solution (thesis eq. A.8) against the
// linear shape functions of one flat triangle, for one collocation point (private to
// the BEM backend). Shear modulus G = 1 (thesis footnote 9).
#pragma once

#include <Eigen/Core>

namespace deformable_gf::bem {

/// Kelvin displacement u*_ij(x, y) / traction p*_ij(x, y) (eq. A.8) for r = y - x and
/// outward unit normal n at y; row i is the load direction at x.
Eigen::Matrix3d kelvin_u(const Eigen::Vector3d& r, double nu);
Eigen::Matrix3d kelvin_p(const Eigen::Vector3d& r, const Eigen::Vector3d& n, double nu);

struct ElementIntegrals {
  Eigen::Matrix3d g[3];  ///< int_e u*(x, y) phi_a(y) dGamma_y, a = local vertex (eq. B.2 g_ij)
  Eigen::Matrix3d h[3];  ///< int_e p*(x, y) phi_a(y) dGamma_y (eq. B.2 hhat_ij)
};

/// Integrates over triangle (q0, q1, q2) (counter-clockwise seen from outside) for the
/// collocation point x. `singular_vertex` in {0, 1, 2} says x == q_singular: then the
/// weakly singular u* integrals use a Duffy transform (the 1/r singularity cancels
/// against the Jacobian), and h[singular_vertex] is left zero because the strongly
/// singular term comes from the rigid-body identity (eq. B.6). The other h[a] are
/// regular there: phi_a vanishes at x. -1: regular Gauss quadrature, subdividing the
/// triangle adaptively while x is close compared with its size. `with_h` false skips
/// the traction kernel (right-hand sides need only g).
ElementIntegrals integrate_element(const Eigen::Vector3d& x, const Eigen::Vector3d& q0,
                                   const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                                   int singular_vertex, double nu, bool with_h = true);

}  // namespace deformable_gf::bem
