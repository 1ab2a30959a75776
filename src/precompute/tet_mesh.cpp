#include "deformable_gf/precompute/tet_mesh.h"

#define TETLIBRARY
#include <tetgen.h>

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf {

namespace {

// The surface as a TetGen PLC: one triangle facet per face.
void fill_plc(const TriangleMesh& surface, tetgenio& in) {
  in.firstnumber = 0;
  in.numberofpoints = surface.num_vertices();
  in.pointlist = new REAL[3 * in.numberofpoints];
  for (int i = 0; i < surface.num_vertices(); ++i)
    for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = surface.vertices(k, i);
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
  tetgenio in, out;
  fill_plc(surface, in);
  char switches[] = "dQ";  // -d: detect intersecting facets only, output them as trifaces
  try {
    tetrahedralize(switches, &in, &out);
  } catch (int code) {
    return "TetGen's intersection check failed with code " + std::to_string(code) + " (" + tetgen_reason(code) + ")";
  }
  if (out.numberoftrifaces <= 0) return {};
  std::ostringstream m;
  m << out.numberoftrifaces << " faces intersect others, e.g. the triangle with vertices ("
    << out.trifacelist[0] << ", " << out.trifacelist[1] << ", " << out.trifacelist[2] << ")";
  return m.str();
}

TetMesh tetrahedralize_surface(const TriangleMesh& surface, const TetOptions& options) {
  const std::string problem = check_closed_manifold(surface);
  if (!problem.empty())
    throw std::runtime_error("cannot tetrahedralise: surface is not closed and manifold: " + problem);
  // Checked first: Debian's libtet 1.5 frees its mesh twice when it throws (terminatetetgen
  // frees, then the tetgenmesh destructor), so a self-intersection must not reach "pYq".
  const std::string crossing = find_self_intersections(surface);
  if (!crossing.empty())
    throw std::runtime_error("cannot tetrahedralise: the surface self-intersects (TetGen -d): " + crossing);

  tetgenio in, out;
  fill_plc(surface, in);
  std::ostringstream sw;
  sw << "pYQq" << options.max_radius_edge_ratio;
  if (options.max_volume > 0) sw << "a" << options.max_volume;
  std::string switches = sw.str();
  try {
    tetrahedralize(&switches[0], &in, &out);
  } catch (int code) {
    // TetGen reports errors by throwing an int (1: out of memory, 2: internal error,
    // 3: self-intersecting input, 4: very small feature, 5: very close facets...).
    throw std::runtime_error("TetGen failed with code " + std::to_string(code) + " (" + tetgen_reason(code) +
                             ") while tetrahedralising the surface");
  }
  if (out.numberoftetrahedra <= 0 || out.numberofpoints < surface.num_vertices())
    throw std::runtime_error("TetGen produced no tetrahedra for the surface");

  TetMesh mesh;
  mesh.num_surface_nodes = surface.num_vertices();
  mesh.nodes.resize(3, out.numberofpoints);
  for (int i = 0; i < out.numberofpoints; ++i)
    for (int k = 0; k < 3; ++k) mesh.nodes(k, i) = out.pointlist[3 * i + k];
  // -Y must have kept the input points first and unmoved; the GF rows rely on it.
  const double tol = 1e-12 * (surface.vertices.cwiseAbs().maxCoeff() + 1.0);
  if ((mesh.nodes.leftCols(surface.num_vertices()) - surface.vertices).cwiseAbs().maxCoeff() > tol)
    throw std::runtime_error("TetGen reordered or moved surface vertices (duplicate vertices in the input?)");
  mesh.tets.resize(4, out.numberoftetrahedra);
  for (int t = 0; t < out.numberoftetrahedra; ++t)
    for (int k = 0; k < 4; ++k) mesh.tets(k, t) = out.tetrahedronlist[out.numberofcorners * t + k];
  return mesh;
}

}  // namespace deformable_gf
