#include "deformable_gf/mesh/off_file.h"

#include "deformable_gf/common/atomic_file.h"

// CGAL's OFF reader only (header-only; no CGAL library or GMP is linked for it).
#include <CGAL/IO/OFF.h>
#include <CGAL/Simple_cartesian.h>

#include <cstdio>
#include <memory>
#include <stdexcept>

namespace deformable_gf {

void write_off(const std::string& path, const TriangleMesh& mesh, const std::vector<std::string>& comments) {
  write_atomically(path, [&](const std::string& tmp) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(tmp.c_str(), "w"), &std::fclose);
    if (!f) throw std::runtime_error("cannot write OFF file '" + path + "'");
    std::fprintf(f.get(), "OFF\n");
    for (const std::string& c : comments) std::fprintf(f.get(), "# %s\n", c.c_str());
    std::fprintf(f.get(), "%d %d 0\n", mesh.num_vertices(), mesh.num_faces());
    for (int v = 0; v < mesh.num_vertices(); ++v)
      std::fprintf(f.get(), "%.17g %.17g %.17g\n", mesh.vertices(0, v), mesh.vertices(1, v), mesh.vertices(2, v));
    for (int t = 0; t < mesh.num_faces(); ++t)
      std::fprintf(f.get(), "3 %d %d %d\n", mesh.faces(0, t), mesh.faces(1, t), mesh.faces(2, t));
    const bool failed = std::ferror(f.get()) != 0;
    if (std::fclose(f.release()) != 0 || failed)
      throw std::runtime_error("cannot write OFF file '" + path + "': write error (disk full?)");
  });
}

TriangleMesh read_off(const std::string& path) {
  std::vector<CGAL::Simple_cartesian<double>::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_OFF(path, points, polygons))
    throw std::runtime_error("cannot read OFF file '" + path + "' (missing, or not valid OFF)");
  TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t v = 0; v < points.size(); ++v) m.vertices.col(v) << points[v].x(), points[v].y(), points[v].z();
  m.faces.resize(3, static_cast<Eigen::Index>(polygons.size()));
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    if (polygons[f].size() != 3)
      throw std::runtime_error("OFF file '" + path + "': face " + std::to_string(f) + " has " +
                               std::to_string(polygons[f].size()) + " vertices, not 3");
    for (int k = 0; k < 3; ++k) {
      if (polygons[f][k] >= points.size())
        throw std::runtime_error("OFF file '" + path + "': face " + std::to_string(f) + " names vertex " +
                                 std::to_string(polygons[f][k]) + " of " + std::to_string(points.size()));
      m.faces(k, f) = static_cast<int>(polygons[f][k]);
    }
  }
  return m;
}

}  // namespace deformable_gf
