// Models and reference solutions shared by the suite's benches: a FEM GF model together
// with its stiffness matrix (so a bench can re-solve the same BVP directly), and the
// direct sparse solve of "support held, S prescribed" that every CMA result is checked
// against.
#pragma once

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/multires/wavelet_gf.h"
#include "deformable_gf/mesh/default_models.h"
#include "deformable_gf/mesh/loop_subdivision.h"
#include "deformable_gf/mesh/off_file.h"
#include "deformable_gf/mesh/vertex_selection.h"
#include "deformable_gf/precompute/fem_precompute.h"
#include "deformable_gf/precompute/linear_elasticity.h"

namespace deformable_gf::bench {

struct FemScene {
  std::shared_ptr<const GFModel> model;
  FemSetup setup;
  double precompute_seconds = 0;
};

/// FEM precompute of `mesh` [m] with the bottom 15% (z) held unless `fixed` is given;
/// GF columns for the free vertices `contactable` only if not empty (thesis 2.1.6).
inline FemScene fem_scene(const TriangleMesh& mesh, double nu, GFPrecision precision,
                          std::vector<int> fixed = {}, std::vector<int> contactable = {}) {
  if (fixed.empty()) fixed = select_bottom_fraction(mesh, 2, 0.15);
  FemOptions opt;
  // linear tets: the direct-solve references and the FEM baseline hold vertices as nodal
  // Dirichlet conditions and load them with lumped nodal forces, linear tets' hat loads
  opt.element = ElementOrder::Linear;
  opt.precision = precision;
  opt.columns.vertices = std::move(contactable);
  FemScene s;
  const auto t0 = std::chrono::steady_clock::now();
  s.model = std::make_shared<const GFModel>(precompute_fem(mesh, fixed, nu, opt, nullptr, &s.setup));
  s.precompute_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

/// The remeshed bunny (data/bunny_remeshed_10242.off, 10,242 vertices, subdivision
/// connectivity) in metres (x 0.01, as gf_precompute --scale 0.01), turned about x so
/// that its up axis y becomes z and moved so that its topmost vertex is at x = y = 0 (a
/// rigid motion: the benches' sequences are about the origin and the top). `fixed`
/// receives its bottom 5% along the up axis (gf_precompute --fix-bottom 0.05 --axis y).
inline TriangleMesh bunny_10k(std::vector<int>& fixed) {
#ifdef DGF_SOURCE_DIR
  TriangleMesh m = read_off(std::string(DGF_SOURCE_DIR) + "/data/bunny_remeshed_10242.off");
#else
  TriangleMesh m;
  throw std::logic_error("bunny_10k: the bench was built without DGF_SOURCE_DIR (cmake/suite.cmake)");
#endif
  const Eigen::Matrix3Xd v = 0.01 * m.vertices;
  m.vertices.row(0) = v.row(0);
  m.vertices.row(1) = -v.row(2);
  m.vertices.row(2) = v.row(1);
  Eigen::Index top = 0;
  m.vertices.row(2).maxCoeff(&top);
  const Eigen::Vector2d xy = m.vertices.col(top).head<2>();
  m.vertices.topRows<2>().colwise() -= xy;
  fixed = select_bottom_fraction(m, 2, 0.05);
  return m;
}

/// Free vertices of `mesh` [m] within `margin` of any of the balls of radius r centred at
/// `centres`: the vertices a ball sequence can touch (a contactable subset, thesis 2.1.6).
inline std::vector<int> near_balls(const TriangleMesh& mesh, std::vector<int> fixed,
                                   const std::vector<Eigen::Vector3d>& centres, double r, double margin) {
  std::sort(fixed.begin(), fixed.end());
  std::vector<int> out;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (std::binary_search(fixed.begin(), fixed.end(), v)) continue;
    for (const Eigen::Vector3d& c : centres)
      if ((mesh.vertices.col(v) - c).norm() < r + margin) {
        out.push_back(v);
        break;
      }
  }
  return out;
}

/// The FEM scene (float32 GFs, nu = 0.4) of `mesh` [m] held at `fixed`, with GF columns
/// only for the vertices balls of radius r at `centres` can reach (within 1% of the
/// size) and the vertices `extra`: the benches' contactable subsets (thesis 2.1.6).
inline FemScene contactable_scene(const TriangleMesh& mesh, const std::vector<int>& fixed,
                                  const std::vector<Eigen::Vector3d>& centres, double r,
                                  const std::vector<int>& extra = {}) {
  const double size = (mesh.vertices.rowwise().maxCoeff() - mesh.vertices.rowwise().minCoeff()).maxCoeff();
  std::vector<int> cols = near_balls(mesh, fixed, centres, r, 0.01 * size);
  cols.insert(cols.end(), extra.begin(), extra.end());
  std::sort(cols.begin(), cols.end());
  cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
  return fem_scene(mesh, 0.4, GFPrecision::Float32, fixed, cols);
}

/// The `count` of `ids` nearest to the topmost (largest z) of them, positions `x`.
inline std::vector<int> nearest_to_top(const Eigen::Matrix3Xd& x, std::vector<int> ids, int count) {
  const int top = *std::max_element(ids.begin(), ids.end(), [&](int a, int b) { return x(2, a) < x(2, b); });
  std::sort(ids.begin(), ids.end(), [&](int a, int b) {
    return (x.col(a) - x.col(top)).squaredNorm() < (x.col(b) - x.col(top)).squaredNorm();
  });
  ids.resize(std::min<size_t>(count, ids.size()));
  return ids;
}

/// The `count` free vertices of `mesh` nearest to its topmost free vertex (before a precompute).
inline std::vector<int> nearest_top(const TriangleMesh& mesh, std::vector<int> fixed, int count) {
  std::sort(fixed.begin(), fixed.end());
  std::vector<int> ids;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (!std::binary_search(fixed.begin(), fixed.end(), v)) ids.push_back(v);
  return nearest_to_top(mesh.vertices, ids, count);
}

/// A model with wavelet GFs at threshold eps (thesis 3.2; compress_gf, default basis):
/// its Xi are the decompressed values, for FastSummationSolver over `hierarchy`.
struct WaveletScene {
  std::string name;  ///< "wavelet eps=0.05"
  double eps = 0, compress_seconds = 0, compression = 0;
  std::shared_ptr<const GFModel> model;
};

inline std::vector<WaveletScene> wavelet_scenes(const GFModel& m, const SubdivisionHierarchy& h,
                                                const std::vector<double>& eps_list) {
  std::vector<WaveletScene> out;
  const int stored = static_cast<int>(m.columns.empty() ? m.free.size() : m.columns.size());
  for (double eps : eps_list) {
    CompressOptions o;
    o.epsilon = eps;
    WaveletScene w;
    w.eps = eps;
    char b[48];
    std::snprintf(b, sizeof b, "wavelet eps=%g", eps);
    w.name = b;
    const auto t0 = std::chrono::steady_clock::now();
    const std::shared_ptr<WaveletGF> gf = compress_gf(m, h, o);
    // float32 decompression of the stored columns only (a subset's), chunk by chunk
    w.model = std::make_shared<const GFModel>(with_wavelet_gf(m, h, gf, GFPrecision::Float32));
    w.compress_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    w.compression = compression_ratio(*gf, stored);
    out.push_back(std::move(w));
  }
  return out;
}

/// Icosphere of `levels` Loop steps, radius 5 cm.
inline TriangleMesh icosphere(int levels) {
  TriangleMesh ico = icosahedron();
  ico.vertices *= 0.05;
  return loop_subdivide(ico, levels).mesh;
}

/// Vertices of `mesh` not in `fixed` whose z is in the top `fraction` of the height.
inline std::vector<int> top_region(const TriangleMesh& mesh, std::vector<int> fixed, double fraction) {
  std::sort(fixed.begin(), fixed.end());
  const double z1 = mesh.vertices.row(2).maxCoeff(), z0 = mesh.vertices.row(2).minCoeff();
  std::vector<int> out;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (mesh.vertices(2, v) >= z1 - fraction * (z1 - z0) && !std::binary_search(fixed.begin(), fixed.end(), v))
      out.push_back(v);
  return out;
}

/// The model's rest bounding box [m] and its largest extent.
struct Bounds {
  Eigen::Vector3d lo, hi;
  double size;
};
inline Bounds bounds(const GFModel& m) {
  const Eigen::Vector3d lo = m.length_scale_m * m.mesh.vertices.rowwise().minCoeff();
  const Eigen::Vector3d hi = m.length_scale_m * m.mesh.vertices.rowwise().maxCoeff();
  return {lo, hi, (hi - lo).maxCoeff()};
}

/// Contact options as a running loop keeps them: `mode`, a broadphase built once for the
/// model, and only vertices that have GF columns eligible.
inline ContactOptions loop_contact_options(const GFModel& m, ContactMode mode) {
  ContactOptions opt;
  opt.mode = mode;
  opt.broadphase = std::make_shared<const VertexBroadphase>(m);
  if (!m.columns.empty()) opt.allowed = m.column_mask();
  return opt;
}

/// Direct FEM solution [SI] of the support held and vertices S displaced by uS [m]:
/// surface displacements u (3 x n) and the nodal reaction forces at S (3 x s) [N].
struct DirectSolution {
  Eigen::Matrix3Xd u, fS;
};

inline DirectSolution direct_solve(const FemScene& sc, double G, const std::vector<int>& S,
                                   const Eigen::Matrix3Xd& uS) {
  const GFModel& m = *sc.model;
  const double L = m.length_scale_m;
  std::vector<int> dir = m.fixed;
  dir.insert(dir.end(), S.begin(), S.end());
  Eigen::Matrix3Xd vals = Eigen::Matrix3Xd::Zero(3, dir.size());
  vals.rightCols(S.size()) = uS / L;
  const Eigen::Matrix3Xd forces = Eigen::Matrix3Xd::Zero(3, sc.setup.tets.nodes.cols());
  Eigen::Matrix3Xd reactions;
  const Eigen::Matrix3Xd u = solve_dirichlet(sc.setup.K, dir, vals, forces, &reactions);
  return {u.leftCols(m.num_vertices()) * L, reactions.rightCols(S.size()) * G * L * L};
}

/// The `count` free vertices with GF columns closest to vertex `centre` (a contact patch).
inline std::vector<int> patch_around(const GFModel& m, int centre, int count) {
  std::vector<int> ids = m.columns.empty() ? m.free : m.columns;  // vertices with GF columns
  const Eigen::Vector3d c = m.mesh.vertices.col(centre);
  const size_t k = std::min<size_t>(count, ids.size());
  std::partial_sort(ids.begin(), ids.begin() + k, ids.end(), [&](int a, int b) {
    return (m.mesh.vertices.col(a) - c).squaredNorm() < (m.mesh.vertices.col(b) - c).squaredNorm();
  });
  ids.resize(k);
  return ids;
}

/// The `count` free vertices with GF columns closest to the topmost one.
inline std::vector<int> top_patch(const GFModel& m, int count) {
  const std::vector<int>& ids = m.columns.empty() ? m.free : m.columns;
  int top = ids[0];
  for (int v : ids)
    if (m.mesh.vertices(2, v) > m.mesh.vertices(2, top)) top = v;
  return patch_around(m, top, count);
}

}  // namespace deformable_gf::bench
