#include "bem_integrals.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

namespace deformable_gf::bem {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Gauss-Legendre nodes / weights on [0, 1] (Newton on P_n, computed once per order).
struct GaussLegendre {
  std::array<double, 16> x{}, w{};
  int n = 0;
  explicit GaussLegendre(int order) : n(order) {
    for (int i = 0; i < n; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (n + 0.5)), dp = 0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1, p1 = z;
        for (int k = 2; k <= n; ++k) {
          const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-15) break;
      }
      x[i] = 0.5 * (1 - z);
      w[i] = 1.0 / ((1 - z * z) * dp * dp);  // = 2/((1-z^2)P'^2) / 2 for [0, 1]
    }
  }
};

// Strang-Fix / Dunavant 7-point rule, degree 5: barycentric points, weights sum to 1.
const double kTriA1 = 0.0597158717897698, kTriB1 = 0.4701420641051151, kTriW1 = 0.1323941527885062;
const double kTriA2 = 0.7974269853530873, kTriB2 = 0.1012865073234563, kTriW2 = 0.1259391805448271;

// Rule thresholds in rho = centroid distance / diameter (see regular()).
constexpr double kThreePoint = 30;  // degree 2 at and beyond
constexpr double kSevenPoint = 4;   // degree 5 at and beyond, the Gauss product below
constexpr double kSubdivide = 1.5;  // split below
// Depth bound only: the split stops by itself once sub-triangles are smaller than about
// d / 1.5 (d = distance from x to the element), i.e. at depth log2(1.5 h / d). 30 levels
// reach d / h ~ 1e-9; a fixed bound of 10 levels (h / 1024) stopped too early below
// d / h ~ 1.5e-3, leaving errors of up to tens of percent in H at d / h = 1e-4.
constexpr int kMaxDepth = 30;
constexpr int kProductOrder = 6;    // points per direction of the product rule

struct Accumulator {
  const Eigen::Vector3d& x;
  Eigen::Vector3d n;
  double nu;
  bool with_h;
  ElementIntegrals out;
  // One quadrature point y with weight w (area element included) and shape values phi.
  void add(const Eigen::Vector3d& y, double w, const Eigen::Vector3d& phi) {
    const Eigen::Vector3d r = y - x;
    const Eigen::Matrix3d u = kelvin_u(r, nu) * w;
    for (int a = 0; a < 3; ++a) out.g[a] += phi(a) * u;
    if (with_h) {
      const Eigen::Matrix3d p = kelvin_p(r, n, nu) * w;
      for (int a = 0; a < 3; ++a) out.h[a] += phi(a) * p;
    }
  }
};

// Collapsed Gauss product rule (the Duffy map of the square onto the sub-triangle, here
// with no singularity to cancel): n x n points, exact for polynomials of degree 2n - 2.
void gauss_product(Accumulator& acc, const Eigen::Matrix3d& Q, const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                   const Eigen::Vector3d& b2, double area) {
  static const GaussLegendre gl(kProductOrder);
  for (int i = 0; i < gl.n; ++i)
    for (int j = 0; j < gl.n; ++j) {
      const double s = gl.x[i], t = gl.x[j];
      const Eigen::Vector3d bary = (1 - s) * b0 + s * (1 - t) * b1 + s * t * b2;
      acc.add(Q * bary, gl.w[i] * gl.w[j] * 2 * s * area, bary);
    }
}

// Regular rule on the sub-triangle with barycentric corners b0, b1, b2 of the parent
// (q0, q1, q2), chosen by rho = (distance from x to the sub-triangle's centroid) / (its
// diameter). Relative errors of the element integrals (both kernels, all three shape
// functions, worst over directions of x, against a fine reference), measured:
//   rho             1.5     2       4       6       8       12      24      30
//   3-point deg 2   1.2e-2  6.3e-3  1.4e-3  6.1e-4  3.4e-4  1.5e-4  3.6e-5  ~2.3e-5
//   7-point deg 5   2.7e-4  6.2e-5  2.0e-6  2.6e-7  6.3e-8
//   6x6 product     1.6e-8  5.1e-10 3.2e-13
// so the 3-point rule (error falling only like rho^-2) is kept for rho >= 30, the 7-point
// for 4 <= rho < 30, the product rule for 1.5 <= rho < 4, and below 1.5 the triangle is
// split into four (midpoints), recursively: the nearly singular integrals of close,
// non-adjacent elements (the two faces of a thin part), whose peak of width d at
// distance d from x needs sub-triangles of that size, so the split goes about
// log2(1.5 h / d) levels deep, and only the sub-triangles near x split (a bounded number
// per level). The centroid distance is a safe stand-in for the distance from x to the
// sub-triangle: every point of a triangle lies within 2/3 of its diameter of its
// centroid, so rho >= 1.5 keeps x at least 0.83 diameters from every point of it, also
// for x near an edge or corner of a large element whose centroid is far.
void regular(Accumulator& acc, const Eigen::Matrix3d& Q, const Eigen::Vector3d& b0,
             const Eigen::Vector3d& b1, const Eigen::Vector3d& b2, double parent_area, int depth) {
  const Eigen::Vector3d p0 = Q * b0, p1 = Q * b1, p2 = Q * b2;
  const double diam = std::max({(p1 - p0).norm(), (p2 - p1).norm(), (p0 - p2).norm()});
  const double rho = ((p0 + p1 + p2) / 3.0 - acc.x).norm() / diam;
  if (rho < kSubdivide && depth < kMaxDepth) {
    const Eigen::Vector3d m01 = 0.5 * (b0 + b1), m12 = 0.5 * (b1 + b2), m20 = 0.5 * (b2 + b0);
    regular(acc, Q, b0, m01, m20, parent_area / 4, depth + 1);
    regular(acc, Q, m01, b1, m12, parent_area / 4, depth + 1);
    regular(acc, Q, m20, m12, b2, parent_area / 4, depth + 1);
    regular(acc, Q, m01, m12, m20, parent_area / 4, depth + 1);
    return;
  }
  if (rho < kSevenPoint) {
    gauss_product(acc, Q, b0, b1, b2, parent_area);
    return;
  }
  auto point = [&](double l0, double l1, double l2, double w) {
    const Eigen::Vector3d bary = l0 * b0 + l1 * b1 + l2 * b2;  // parent shape functions
    acc.add(Q * bary, w * parent_area, bary);
  };
  if (rho >= kThreePoint) {  // far: degree-2 rule
    for (int k = 0; k < 3; ++k) {
      double l[3] = {2.0 / 3, 1.0 / 6, 1.0 / 6};
      point(l[k], l[(k + 1) % 3], l[(k + 2) % 3], 1.0 / 3);
    }
    return;
  }
  point(1.0 / 3, 1.0 / 3, 1.0 / 3, 0.225);
  for (int k = 0; k < 3; ++k) {
    double l1[3] = {kTriA1, kTriB1, kTriB1}, l2[3] = {kTriA2, kTriB2, kTriB2};
    point(l1[k], l1[(k + 1) % 3], l1[(k + 2) % 3], kTriW1);
    point(l2[k], l2[(k + 1) % 3], l2[(k + 2) % 3], kTriW2);
  }
}

}  // namespace

Eigen::Matrix3d kelvin_u(const Eigen::Vector3d& r, double nu) {
  const double d = r.norm();
  const double c = 1.0 / (16.0 * kPi * (1.0 - nu) * d);
  return c * ((3.0 - 4.0 * nu) * Eigen::Matrix3d::Identity() + r * r.transpose() / (d * d));
}

Eigen::Matrix3d kelvin_p(const Eigen::Vector3d& r, const Eigen::Vector3d& n, double nu) {
  const double d = r.norm();
  const Eigen::Vector3d e = r / d;
  const double drdn = e.dot(n);
  const double c = -1.0 / (8.0 * kPi * (1.0 - nu) * d * d);
  // p*_ij = c [dr/dn ((1-2nu) delta_ij + 3 r,i r,j) - (1-2nu)(r,i n_j - r,j n_i)]  (A.8)
  return c * (drdn * ((1.0 - 2.0 * nu) * Eigen::Matrix3d::Identity() + 3.0 * e * e.transpose()) -
              (1.0 - 2.0 * nu) * (e * n.transpose() - n * e.transpose()));
}

ElementIntegrals integrate_element(const Eigen::Vector3d& x, const Eigen::Vector3d& q0,
                                   const Eigen::Vector3d& q1, const Eigen::Vector3d& q2,
                                   int singular_vertex, double nu, bool with_h) {
  const Eigen::Vector3d cr = (q1 - q0).cross(q2 - q0);
  const double area = 0.5 * cr.norm();
  Accumulator acc{x, cr / (2 * area), nu, with_h, {}};
  for (int a = 0; a < 3; ++a) acc.out.g[a].setZero(), acc.out.h[a].setZero();
  if (singular_vertex < 0) {
    Eigen::Matrix3d Q;
    Q << q0, q1, q2;
    regular(acc, Q, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(), area, 0);
    return acc.out;
  }
  // Duffy: y = P0 + s (P1 - P0) + s t (P2 - P1), (s, t) in [0,1]^2, dGamma = 2A s ds dt,
  // with P0 = x the singular corner; barycentrics (1 - s, s (1 - t), s t).
  static const GaussLegendre gl(10);
  const Eigen::Vector3d* q[3] = {&q0, &q1, &q2};
  const int a0 = singular_vertex, a1 = (a0 + 1) % 3, a2 = (a0 + 2) % 3;
  const Eigen::Vector3d& P0 = *q[a0];
  const Eigen::Vector3d& P1 = *q[a1];
  const Eigen::Vector3d& P2 = *q[a2];
  for (int i = 0; i < gl.n; ++i)
    for (int j = 0; j < gl.n; ++j) {
      const double s = gl.x[i], t = gl.x[j];
      Eigen::Vector3d phi;
      phi(a0) = 1 - s;
      phi(a1) = s * (1 - t);
      phi(a2) = s * t;
      acc.add(P0 + s * (P1 - P0) + s * t * (P2 - P1), gl.w[i] * gl.w[j] * 2 * area * s, phi);
    }
  acc.out.h[a0].setZero();  // from the rigid-body identity instead (eq. B.6)
  return acc.out;
}

}  // namespace deformable_gf::bem
