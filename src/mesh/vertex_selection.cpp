#include "deformable_gf/mesh/vertex_selection.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace deformable_gf {

std::vector<int> select_below_plane(const TriangleMesh& mesh, const Eigen::Vector3d& normal,
                                    double offset) {
  std::vector<int> ids;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (normal.dot(mesh.vertices.col(v)) <= offset) ids.push_back(v);
  return ids;
}

std::vector<int> select_in_box(const TriangleMesh& mesh, const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi) {
  std::vector<int> ids;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d p = mesh.vertices.col(v);
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) ids.push_back(v);
  }
  return ids;
}

std::vector<int> select_bottom_fraction(const TriangleMesh& mesh, int axis, double fraction) {
  if (axis < 0 || axis > 2) throw std::invalid_argument("axis must be 0, 1 or 2");
  Eigen::Vector3d lo, hi;
  bounding_box(mesh, lo, hi);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n(axis) = 1.0;
  return select_below_plane(mesh, n, lo(axis) + fraction * (hi(axis) - lo(axis)));
}

std::vector<int> read_vertex_list(const std::string& path, int num_vertices) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open vertex list '" + path + "'");
  std::vector<int> ids;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    line = line.substr(0, line.find('#'));
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::string tok;
    while (ls >> tok) {
      size_t used = 0;
      long id = -1;
      try {
        id = std::stol(tok, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != tok.size())
        throw std::runtime_error("vertex list '" + path + "' line " + std::to_string(line_no) +
                                 ": '" + tok + "' is not a vertex id");
      if (id < 0 || id >= num_vertices)
        throw std::runtime_error("vertex list '" + path + "' line " + std::to_string(line_no) +
                                 ": vertex id " + tok + " is outside [0, " +
                                 std::to_string(num_vertices) + ")");
      ids.push_back(static_cast<int>(id));
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace deformable_gf
