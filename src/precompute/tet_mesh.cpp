#include "deformable_gf/precompute/tet_mesh.h"

#include "deformable_gf/precompute/child_process.h"

#define TETLIBRARY
#include <tetgen.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf {

namespace {

// The surface as a TetGen PLC: one triangle facet per face; `sizes` (one per vertex, or
// none) as its isotropic point metric for -m.
void fill_plc(const TriangleMesh& surface, tetgenio& in, const std::vector<double>& sizes = {}) {
  in.firstnumber = 0;
  in.numberofpoints = surface.num_vertices();
  in.pointlist = new REAL[3 * in.numberofpoints];
  for (int i = 0; i < surface.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = surface.vertices(k, i);
  if (!sizes.empty()) {
    in.numberofpointmtrs = 1;
    in.pointmtrlist = new REAL[in.numberofpoints];
    std::copy(sizes.begin(), sizes.end(), in.pointmtrlist);
  }
  in.numberoffacets = surface.num_faces();
  in.facetlist = new tetgenio::facet[in.numberoffacets];
  in.facetmarkerlist = nullptr;
  for (int f = 0; f < surface.num_faces(); ++f) {
    tetgenio::facet& fc = in.facetlist[f];
    fc.numberofpolygons = 1;
    fc.polygonlist = new tetgenio::polygon[1];
    fc.numberofholes = 0;
    fc.holelist = nullptr;
    tetgenio::polygon& p = fc.polygonlist[0];
    p.numberofvertices = 3;
    p.vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) p.vertexlist[k] = surface.faces(k, f);
  }
}


// What the parent needs of TetGen's output.
struct TetgenOut {
  std::vector<double> points;  // 3 per point
  int corners = 4;             // nodes per tetrahedron (10 with -o2)
  std::vector<int> tets;       // `corners` per tetrahedron
  int trifaces = 0;            // -d: intersecting faces found
  int first_triface[3] = {0, 0, 0};
};

template <class T>
void put(std::vector<char>& b, const T* p, size_t n) {
  const char* c = reinterpret_cast<const char*>(p);
  b.insert(b.end(), c, c + n * sizeof(T));
}
template <class T>
void get(const std::vector<char>& b, size_t& at, T* p, size_t n) {
  if (at + n * sizeof(T) > b.size()) throw std::runtime_error("TetGen's child process returned a truncated result");
  std::memcpy(p, b.data() + at, n * sizeof(T));
  at += n * sizeof(T);
}

// Runs tetrahedralize() with `switches` in a child process (see child_process.h: Debian's
// libtet crashes on its own error path), so every TetGen failure becomes an error that
// names TetGen's code or, if it crashed, quotes what TetGen printed.
TetgenOut run_tetgen(const TriangleMesh& surface, const std::string& switches, const char* what,
                     const std::vector<double>& sizes = {}) {
  std::vector<char> bytes;
  try {
    bytes = run_in_child([&] {
      tetgenio in, out;
      fill_plc(surface, in, sizes);
      std::string sw = switches;
      try {
        tetrahedralize(&sw[0], &in, &out);
      } catch (int code) {
        throw std::runtime_error("TetGen failed with code " + std::to_string(code) + " (" + tetgen_reason(code) +
                                 ") while " + what);
      }
      const int corners = out.numberofcorners > 0 ? out.numberofcorners : 4;
      const int head[4] = {out.numberofpoints, out.numberoftetrahedra, out.numberoftrifaces, corners};
      std::vector<char> b;
      put(b, head, 4);
      put(b, out.pointlist, 3 * static_cast<size_t>(std::max(out.numberofpoints, 0)));
      put(b, out.tetrahedronlist, corners * static_cast<size_t>(std::max(out.numberoftetrahedra, 0)));
      if (out.numberoftrifaces > 0) put(b, out.trifacelist, 3);
      return b;
    });
  } catch (const ChildCrashed& e) {
    throw std::runtime_error(std::string("TetGen ") + e.what() + " while " + what);
  }
  TetgenOut r;
  size_t at = 0;
  int head[4];
  get(bytes, at, head, 4);
  r.corners = head[3];
  r.points.resize(3 * static_cast<size_t>(std::max(head[0], 0)));
  get(bytes, at, r.points.data(), r.points.size());
  r.tets.resize(r.corners * static_cast<size_t>(std::max(head[1], 0)));
  get(bytes, at, r.tets.data(), r.tets.size());
  r.trifaces = head[2];
  if (r.trifaces > 0) get(bytes, at, r.first_triface, 3);
  return r;
}

// Puts TetGen's six -o2 nodes of each tetrahedron into TetMesh::midsides' edge order by
// position (each is its edge's midpoint), so that no node-numbering convention is assumed.
void sort_midsides(TetMesh& mesh, const Eigen::Ref<const Eigen::MatrixXi>& extra) {
  mesh.midsides.resize(6, extra.cols());
  for (Eigen::Index t = 0; t < extra.cols(); ++t) {
    bool taken[6] = {false, false, false, false, false, false};
    for (int e = 0; e < 6; ++e) {
      const Eigen::Vector3d a = mesh.nodes.col(mesh.tets(kTetEdges[e][0], t)), b = mesh.nodes.col(mesh.tets(kTetEdges[e][1], t));
      const Eigen::Vector3d mid = 0.5 * (a + b);
      int best = -1;
      for (int k = 0; k < 6; ++k)
        if (!taken[k] && (best < 0 || (mesh.nodes.col(extra(k, t)) - mid).squaredNorm() <
                                          (mesh.nodes.col(extra(best, t)) - mid).squaredNorm()))
          best = k;
      if ((mesh.nodes.col(extra(best, t)) - mid).norm() > 1e-9 * (b - a).norm())
        throw std::runtime_error("TetGen's second-order node of tetrahedron " + std::to_string(t) +
                                 " is not at the midpoint of its edge");
      taken[best] = true;
      mesh.midsides(e, t) = extra(best, t);
    }
  }
}

}  // namespace

std::string tetgen_reason(int code) {
  // terminatetetgen() in tetgen.h: the library throws the code it would exit with.
  switch (code) {
    case 1: return "out of memory";
    case 2: return "internal error";
    case 3: return "the surface self-intersects";
    case 4: return "a very small input feature size was detected (features below TetGen's tolerance)";
    case 5: return "two very close input facets were detected";
    case 10: return "input error";
    default: return "unknown error";
  }
}

std::string find_self_intersections(const TriangleMesh& surface) {
  // -d: detect intersecting facets only, output them as trifaces
  const TetgenOut out = run_tetgen(surface, "dQ", "checking the surface for self-intersections");
  if (out.trifaces <= 0) return {};
  std::ostringstream m;
  m << out.trifaces << " faces intersect others, e.g. the triangle with vertices (" << out.first_triface[0] << ", "
    << out.first_triface[1] << ", " << out.first_triface[2] << ")";
  return m.str();
}

std::vector<double> graded_interior_sizes(const TriangleMesh& surface, const std::vector<int>& region,
                                          double grading) {
  const int n = surface.num_vertices();
  if (region.empty()) throw std::invalid_argument("graded interior: the region is empty");
  if (!(grading > 0 && std::isfinite(grading)))
    throw std::invalid_argument("graded interior: the grading must be a positive number");
  std::vector<char> in(n, 0);
  for (int v : region) {
    if (v < 0 || v >= n) throw std::invalid_argument("graded interior: vertex " + std::to_string(v) + " is not on the surface");
    in[v] = 1;
  }
  double sum = 0;
  long count = 0;
  for (int f = 0; f < surface.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = surface.faces(k, f), b = surface.faces((k + 1) % 3, f);
      if (in[a] || in[b]) sum += (surface.vertices.col(a) - surface.vertices.col(b)).norm(), ++count;
    }
  // TetGen's sizing meets the uniform default's accuracy at the contact with 0.6 of the
  // region's edge length there (measured in test_fem_graded.cpp)
  const double h0 = 0.6 * sum / std::max(count, 1L);
  const double cap = std::max(h0, 0.25 * (surface.vertices.rowwise().maxCoeff() - surface.vertices.rowwise().minCoeff()).maxCoeff());
  std::vector<double> sizes(n);
  for (int i = 0; i < n; ++i) {
    double d = std::numeric_limits<double>::infinity();
    for (int v : region) d = std::min(d, (surface.vertices.col(i) - surface.vertices.col(v)).norm());
    sizes[i] = std::min(cap, h0 + grading * d);
  }
  return sizes;
}

TetMesh tetrahedralize_surface(const TriangleMesh& surface, const TetOptions& options) {
  const std::string problem = check_closed_manifold(surface);
  if (!problem.empty())
    throw std::runtime_error("cannot tetrahedralise: surface is not closed and manifold: " + problem);
  // Checked first, for a message naming the faces ("pYq" would only fail with code 3).
  const std::string crossing = find_self_intersections(surface);
  if (!crossing.empty())
    throw std::runtime_error("cannot tetrahedralise: the surface self-intersects (TetGen -d): " + crossing);

  const std::vector<double>& sizes = options.surface_sizes;
  if (!sizes.empty()) {
    if (sizes.size() != static_cast<size_t>(surface.num_vertices()))
      throw std::invalid_argument("tetrahedralise: " + std::to_string(sizes.size()) + " surface sizes for " +
                                  std::to_string(surface.num_vertices()) + " vertices");
    for (size_t i = 0; i < sizes.size(); ++i)
      if (!(std::isfinite(sizes[i]) && sizes[i] > 0))
        throw std::invalid_argument("tetrahedralise: the size at surface vertex " + std::to_string(i) +
                                    " is not a positive number");
  }
  std::ostringstream sw;
  sw << "pYQq" << options.max_radius_edge_ratio;
  if (options.max_volume > 0) sw << "a" << options.max_volume;
  if (!sizes.empty()) sw << "m";
  if (options.second_order) sw << "o2";
  const TetgenOut out = run_tetgen(surface, sw.str(), "tetrahedralising the surface", sizes);
  const int expected_corners = options.second_order ? 10 : 4;
  if (out.corners != expected_corners)
    throw std::runtime_error("TetGen returned " + std::to_string(out.corners) + " nodes per tetrahedron, expected " +
                             std::to_string(expected_corners));
  const int points = static_cast<int>(out.points.size() / 3), tets = static_cast<int>(out.tets.size() / out.corners);
  if (tets <= 0 || points < surface.num_vertices())
    throw std::runtime_error("TetGen produced no tetrahedra for the surface");

  TetMesh mesh;
  mesh.num_surface_nodes = surface.num_vertices();
  mesh.nodes = Eigen::Map<const Eigen::Matrix3Xd>(out.points.data(), 3, points);
  // -Y must have kept the input points first and unmoved; the GF rows rely on it.
  const double tol = 1e-12 * (surface.vertices.cwiseAbs().maxCoeff() + 1.0);
  if ((mesh.nodes.leftCols(surface.num_vertices()) - surface.vertices).cwiseAbs().maxCoeff() > tol)
    throw std::runtime_error("TetGen reordered or moved surface vertices (duplicate vertices in the input?)");
  const Eigen::Map<const Eigen::MatrixXi> all(out.tets.data(), out.corners, tets);
  mesh.tets = all.topRows<4>();
  if (options.second_order) sort_midsides(mesh, all.bottomRows<6>());
  return mesh;
}

}  // namespace deformable_gf
