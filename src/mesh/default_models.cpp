#include "deformable_gf/mesh/default_models.h"

#include <cmath>

#include "deformable_gf/mesh/vertex_selection.h"

namespace deformable_gf {

TriangleMesh octahedron() {
  TriangleMesh m;
  m.vertices.resize(3, 6);
  m.vertices << 1, -1, 0, 0, 0, 0,  //
      0, 0, 1, -1, 0, 0,            //
      0, 0, 0, 0, 1, -1;
  // +x=0 -x=1 +y=2 -y=3 +z=4 -z=5
  m.faces.resize(3, 8);
  m.faces << 0, 2, 1, 3, 2, 1, 3, 0,  //
      2, 1, 3, 0, 0, 2, 1, 3,         //
      4, 4, 4, 4, 5, 5, 5, 5;
  return m;
}

TriangleMesh icosahedron() {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh m;
  m.vertices.resize(3, 12);
  m.vertices << -1, 1, -1, 1, 0, 0, 0, 0, t, t, -t, -t,  //
      t, t, -t, -t, -1, 1, -1, 1, 0, 0, 0, 0,            //
      0, 0, 0, 0, t, t, -t, -t, -1, 1, -1, 1;
  m.vertices /= std::sqrt(1.0 + t * t);
  m.faces.resize(3, 20);
  m.faces << 0, 0, 0, 0, 0, 1, 5, 11, 10, 7, 3, 3, 3, 3, 3, 4, 2, 6, 8, 9,  //
      11, 5, 1, 7, 10, 5, 11, 10, 7, 1, 9, 4, 2, 6, 8, 9, 4, 2, 6, 8,       //
      5, 1, 7, 10, 11, 9, 4, 2, 6, 8, 4, 2, 6, 8, 9, 5, 11, 10, 7, 1;
  return m;
}

SubdivisionHierarchy nodule(int levels, double radius) {
  TriangleMesh control = octahedron();
  control.vertices *= radius;
  return loop_subdivide(control, levels);
}

std::vector<int> nodule_fixed_vertices(const TriangleMesh& nodule_mesh) {
  return select_bottom_fraction(nodule_mesh, 2, 0.15);
}

}  // namespace deformable_gf
