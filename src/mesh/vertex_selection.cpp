#include "deformable_gf/mesh/vertex_selection.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace deformable_gf {

bool RegionVolume::contains(const Eigen::Vector3d& x) const {
  if (box) return (x.array() >= lo.array()).all() && (x.array() <= hi.array()).all();
  return normal.dot(x) <= offset;
}

std::string RegionVolume::describe() const {
  std::ostringstream o;
  o.precision(17);
  const auto vec = [&](const Eigen::Vector3d& v) { o << "(" << v(0) << ", " << v(1) << ", " << v(2) << ")"; };
  if (box) {
    o << "box ";
    vec(lo);
    o << "-";
    vec(hi);
  } else {
    o << "n.x <= " << offset << ", n = ";
    vec(normal);
  }
  return o.str();
}

RegionVolume below_plane_volume(const Eigen::Vector3d& normal, double offset) {
  RegionVolume r;
  r.normal = normal;
  r.offset = offset;
  return r;
}

RegionVolume box_volume(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  RegionVolume r;
  r.box = true;
  r.lo = lo;
  r.hi = hi;
  return r;
}

RegionVolume bottom_fraction_volume(const TriangleMesh& mesh, int axis, double fraction) {
  if (axis < 0 || axis > 2) throw std::invalid_argument("axis must be 0, 1 or 2");
  Eigen::Vector3d lo, hi;
  bounding_box(mesh, lo, hi);
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n(axis) = 1.0;
  return below_plane_volume(n, lo(axis) + fraction * (hi(axis) - lo(axis)));
}

namespace {
std::vector<int> select_inside(const TriangleMesh& mesh, const RegionVolume& region) {
  std::vector<int> ids;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (region.contains(mesh.vertices.col(v))) ids.push_back(v);
  return ids;
}
}  // namespace

std::vector<int> select_below_plane(const TriangleMesh& mesh, const Eigen::Vector3d& normal,
                                    double offset) {
  return select_inside(mesh, below_plane_volume(normal, offset));
}

std::vector<int> select_in_box(const TriangleMesh& mesh, const Eigen::Vector3d& lo,
                               const Eigen::Vector3d& hi) {
  return select_inside(mesh, box_volume(lo, hi));
}

std::vector<int> select_bottom_fraction(const TriangleMesh& mesh, int axis, double fraction) {
  return select_inside(mesh, bottom_fraction_volume(mesh, axis, fraction));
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
