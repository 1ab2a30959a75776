// The "real object" of the measured-model tests: an FEM model of the nodule whose GFs
// are the truth, and a synthetic probing session on it (presses with known forces, the
// displacements the FEM model predicts, noise, occlusion).
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <random>

#include "deformable_gf/measured/measured_model.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/precompute/fem_precompute.h"

namespace deformable_gf::test {

constexpr double kShearModulus = 1e4;  // [Pa] of the synthetic object

/// FEM nodule with `levels` Loop steps, bottom 15% fixed, nu = 0.4, float64 GFs.
inline std::shared_ptr<const GFModel> truth_model(int levels) {
  static std::map<int, std::shared_ptr<const GFModel>> cache;
  auto& m = cache[levels];
  if (!m) {
    const TriangleMesh mesh = nodule(levels).mesh;
    FemOptions opt;
    opt.precision = GFPrecision::Float64;
    m = std::make_shared<const GFModel>(precompute_fem(mesh, nodule_fixed_vertices(mesh), 0.4, opt));
  }
  return m;
}

/// The truth's rest surface in metres.
inline TriangleMesh rest_mesh(const GFModel& truth) {
  TriangleMesh r = truth.mesh;
  r.vertices *= truth.length_scale_m;
  return r;
}

struct SessionOptions {
  std::vector<int> pressed;         ///< vertices pressed (empty: every free vertex)
  int repeats = 1;                  ///< presses per direction
  double force_n = 1.0;             ///< |F| [N]
  double force_noise = 0;           ///< sigma of each force component as a fraction of |F|
  double displacement_noise_m = 0;  ///< sigma of each displacement component [m]
  double occluded = 0;              ///< fraction of the free vertices unseen in all presses at a vertex
  bool random_directions = false;   ///< three random independent directions per repeat instead of x, y, z
  unsigned seed = 7;
};

/// The displacement [m] of every vertex when force f [N] acts at vertex j (truth).
inline Eigen::Matrix3Xd truth_displacement(const GFModel& t, const Eigen::MatrixXd& pp, int j, const Eigen::Vector3d& f) {
  const double L = t.length_scale_m;
  const Eigen::Vector3d p = f / (kShearModulus * L * L * t.areas(j));  // nondimensional traction
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, t.num_vertices());
  const Eigen::Index c = t.free_index()[j];
  for (size_t r = 0; r < t.free.size(); ++r) u.col(t.free[r]) = L * pp.block<3, 3>(3 * r, 3 * c) * p;
  return u;
}

/// Presses on the truth with what a robot would record.
inline ProbeMeasurements probe_session(const GFModel& t, const SessionOptions& s) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::vector<int> pressed = s.pressed.empty() ? t.free : s.pressed;
  const Eigen::MatrixXd pp = t.xi_pp.to_double();
  ProbeMeasurements m;
  int id = 0;
  for (int j : pressed) {
    std::vector<char> seen(t.num_vertices(), 1);
    for (int v : t.free)
      if (uni(rng) < s.occluded) seen[v] = 0;
    for (int r = 0; r < s.repeats; ++r)
      for (int d = 0; d < 3; ++d) {
        Eigen::Vector3d dir = Eigen::Vector3d::Unit(d);
        if (s.random_directions) dir = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
        const Eigen::Vector3d f = s.force_n * dir;
        const Eigen::Matrix3Xd u = truth_displacement(t, pp, j, f);
        ProbePress p;
        p.id = id++;
        p.vertex = j;
        p.force_n = f + s.force_noise * s.force_n * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
        for (int v = 0; v < t.num_vertices(); ++v)
          if (seen[v])
            p.displacements.push_back(
                {v, u.col(v) + s.displacement_noise_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng))});
        m.presses.push_back(std::move(p));
      }
  }
  return m;
}

inline MeasuredModelOptions estimate_options(const GFModel& t) {
  MeasuredModelOptions o;
  o.shear_modulus_pa = kShearModulus;
  o.fixed = t.fixed;
  return o;
}

/// RMS difference of the GF columns of `vertices` between two models (all-vertex layout,
/// every row), and the RMS of the truth's entries there.
struct ColumnError {
  double rms = 0, truth_rms = 0;
};
inline ColumnError column_error(const GFModel& est, const GFModel& truth, const std::vector<int>& vertices,
                                const std::vector<int>& rows = {}) {
  const Eigen::MatrixXd a = all_vertex_gf(est), b = all_vertex_gf(truth);
  const std::vector<int>& rs = rows.empty() ? truth.free : rows;
  double e = 0, t = 0;
  long count = 0;
  for (int j : vertices)
    for (int i : rs) {
      e += (a.block<3, 3>(3 * i, 3 * j) - b.block<3, 3>(3 * i, 3 * j)).squaredNorm();
      t += b.block<3, 3>(3 * i, 3 * j).squaredNorm();
      count += 9;
    }
  return {std::sqrt(e / count), std::sqrt(t / count)};
}

/// Peak displacement [m] of a press of `force_n` at the top vertex: the noise scale.
inline double peak_displacement(const GFModel& t, double force_n) {
  Eigen::Index top;
  t.mesh.vertices.row(2).maxCoeff(&top);
  return truth_displacement(t, t.xi_pp.to_double(), static_cast<int>(top), Eigen::Vector3d(0, 0, -force_n)).colwise().norm().maxCoeff();
}

}  // namespace deformable_gf::test
