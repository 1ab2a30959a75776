#include "deformable_gf/contact/urdf_tools.h"

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-copy"  // in HACD's own headers
#include <HACD/hacdHACD.h>
#pragma GCC diagnostic pop
#include <LinearMath/btConvexHullComputer.h>
#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/mesh/triangle_mesh.h"

namespace deformable_gf {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

/// Collects urdfdom's console_bridge errors while it parses, so the exception can say why.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors += (errors.empty() ? "" : "; ") + text;
  }
  std::string errors;
};

urdf::ModelInterfaceSharedPtr parse(const std::string& xml) {
  static std::mutex mutex;  // the output handler is process-wide
  std::lock_guard<std::mutex> lock(mutex);
  CaptureErrors capture;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // urdfdom throws for some malformed numbers
    thrown = e.what();
  }
  console_bridge::useOutputHandler(previous);
  std::string reason = capture.errors;
  if (!thrown.empty()) reason += (reason.empty() ? "" : "; ") + thrown;
  if (!model) fail("URDF could not be parsed: " + (reason.empty() ? std::string("urdfdom gave no reason") : reason));
  // urdfdom logs an element it cannot parse (a NaN radius, an unknown geometry) and drops
  // it: a tool silently missing geometry is worse than a refusal.
  if (!reason.empty()) fail("URDF has elements urdfdom could not parse (it would drop them): " + reason);
  return model;
}

void check_finite(double v, const std::string& what) {
  if (!std::isfinite(v)) fail(what + " is not finite");
}

void check_positive(double v, const std::string& what) {
  check_finite(v, what);
  if (!(v > 0)) fail(what + " must be positive, got " + std::to_string(v));
}

Eigen::Isometry3d to_isometry(const urdf::Pose& p, const std::string& where) {
  const double v[7] = {p.position.x, p.position.y, p.position.z, p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w};
  for (double x : v) check_finite(x, where + " <origin>");
  Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (!(q.norm() > 0)) fail(where + " <origin> has a zero rotation");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() << p.position.x, p.position.y, p.position.z;
  return T;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

/// The mesh file of a URDF filename: file:// and plain paths directly, other schemes
/// (package://) through the resolver.
std::string mesh_path(const std::string& uri, const std::string& base_dir, const PathResolver& resolve,
                      const std::string& where) {
  if (uri.empty()) fail(where + ": mesh has an empty filename");
  std::string path;
  if (starts_with(uri, "file://")) {
    path = uri.substr(7);
  } else if (uri.find("://") != std::string::npos) {
    if (!resolve) fail(where + ": unresolved mesh URI '" + uri + "' (no PathResolver given for package:// URIs)");
    path = resolve(uri);
    if (path.empty()) fail(where + ": the PathResolver could not resolve mesh URI '" + uri + "'");
  } else {
    path = uri;
  }
  if (fs::path(path).is_relative() && !base_dir.empty()) path = (fs::path(base_dir) / path).string();
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(where + ": mesh file not found: '" + path + "' (from '" + uri + "')");
  return path;
}

/// Volume of Bullet's convex hull of `points`.
double hull_volume(const Eigen::Matrix3Xd& points) {
  btConvexHullComputer hull;
  hull.compute(points.data(), 3 * sizeof(double), static_cast<int>(points.cols()), 0, 0);
  double volume = 0;
  for (int f = 0; f < hull.faces.size(); ++f) {  // divergence theorem over fan triangles
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btVector3& a = hull.vertices[first->getSourceVertex()];
    const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace();
    while (e->getNextEdgeOfFace() != first) {
      const btVector3& b = hull.vertices[e->getSourceVertex()];
      const btVector3& c = hull.vertices[e->getTargetVertex()];
      volume += a.dot(b.cross(c)) / 6;
      e = e->getNextEdgeOfFace();
    }
  }
  return std::abs(volume);
}

/// Vertices of the mesh that some face uses (isolated vertices are not geometry).
Eigen::Matrix3Xd used_vertices(const TriangleMesh& mesh, const std::vector<int>& faces) {
  std::set<int> ids;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) ids.insert(mesh.faces(k, f));
  Eigen::Matrix3Xd pts(3, ids.size());
  int i = 0;
  for (int v : ids) pts.col(i++) = mesh.vertices.col(v);
  return pts;
}

std::vector<int> all_faces(const TriangleMesh& mesh) {
  std::vector<int> f(mesh.num_faces());
  for (int i = 0; i < mesh.num_faces(); ++i) f[i] = i;
  return f;
}

/// HACD clusters of the mesh's triangles, as lists of face indices.
/// `mesh` is outward-oriented.
std::vector<std::vector<int>> hacd_clusters(const TriangleMesh& mesh, double concavity, size_t min_clusters) {
  static std::mutex mutex;  // HACD keeps a global cancel flag
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<HACD::Vec3<HACD::Real>> points;  // HACD normalises these in place
  points.reserve(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    points.emplace_back(mesh.vertices(0, v), mesh.vertices(1, v), mesh.vertices(2, v));
  std::vector<HACD::Vec3<long>> triangles;
  triangles.reserve(mesh.num_faces());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    triangles.emplace_back(mesh.faces(0, f), mesh.faces(1, f), mesh.faces(2, f));
  }
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(triangles.data());
  hacd.SetNTriangles(triangles.size());
  hacd.SetNClusters(min_clusters);
  hacd.SetConcavity(concavity * 2 * hacd.GetScaleFactor());  // HACD scales the bbox diagonal to 2 * scale
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNVerticesPerCH(1000);
  // Distance points on the far side and in neighbouring clusters keep a cluster's hull
  // from bridging a notch; both cost O(triangles^2) but matter on box-like tools.
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddNeighboursDistPoints(true);
  hacd.SetAddFacesPoints(true);
  if (!hacd.Compute(true)) fail("HACD failed");
  std::vector<std::vector<int>> clusters(hacd.GetNClusters());
  const long* partition = hacd.GetPartition();
  for (int f = 0; f < mesh.num_faces(); ++f) clusters.at(partition[f]).push_back(f);
  return clusters;
}

/// The decomposition's hulls with volume (flat clusters, which lie on another's
/// surface, are dropped), at most max_hulls of them.
std::vector<Eigen::Matrix3Xd> decompose(const TriangleMesh& mesh, const UrdfToolOptions& opt,
                                        double mesh_hull_volume, const std::string& where) {
  auto solid_hulls = [&](const std::vector<std::vector<int>>& clusters) {
    std::vector<Eigen::Matrix3Xd> hulls;
    for (const auto& faces : clusters) {
      if (faces.empty()) continue;
      Eigen::Matrix3Xd pts = used_vertices(mesh, faces);
      if (pts.cols() >= 4 && hull_volume(pts) > 1e-9 * mesh_hull_volume) hulls.push_back(std::move(pts));
    }
    return hulls;
  };
  std::vector<Eigen::Matrix3Xd> hulls = solid_hulls(hacd_clusters(mesh, opt.decomposition_concavity, 1));
  if (static_cast<int>(hulls.size()) > opt.max_hulls)  // merge regardless of concavity down to the budget
    hulls = solid_hulls(hacd_clusters(mesh, 1e30, opt.max_hulls));
  if (hulls.empty()) fail(where + ": the convex decomposition produced no solid piece");
  return hulls;
}

void add_mesh(const urdf::Mesh& m, const Eigen::Isometry3d& origin, const std::string& name, const std::string& base_dir,
              const PathResolver& resolve, const UrdfToolOptions& opt, std::vector<ToolPart>& parts) {
  const Eigen::Vector3d scale(m.scale.x, m.scale.y, m.scale.z);
  for (int k = 0; k < 3; ++k) check_positive(scale(k), name + ": mesh scale");
  const std::string path = mesh_path(m.filename, base_dir, resolve, name);
  TriangleMesh mesh;
  try {
    mesh = read_mesh(path);
  } catch (const std::exception& e) {
    fail(name + ": mesh file unreadable: " + e.what());
  }
  mesh.vertices = scale.asDiagonal() * mesh.vertices;
  if (!mesh.vertices.allFinite()) fail(name + ": mesh '" + path + "' has non-finite vertices");
  const Eigen::Matrix3Xd all = used_vertices(mesh, all_faces(mesh));
  const double hull_vol = all.cols() >= 4 ? hull_volume(all) : 0.0;
  const Eigen::Vector3d lo = all.rowwise().minCoeff(), hi = all.rowwise().maxCoeff();
  if (!(hull_vol > 1e-12 * std::pow((hi - lo).norm(), 3)))
    fail(name + ": mesh '" + path + "' is flat or degenerate (its convex hull has no volume)");

  // An inward-oriented closed mesh is turned outward (HACD measures along outward normals).
  const double volume = enclosed_volume(mesh);
  if (volume < 0) mesh.faces.row(1).swap(mesh.faces.row(2));
  const bool closed = check_closed_manifold(mesh).empty();
  bool split = opt.mesh == MeshCollision::Decompose;
  if (opt.mesh == MeshCollision::Auto && closed)
    split = (hull_vol - std::abs(volume)) > opt.concavity_tolerance * hull_vol;
  if (!split) {
    parts.push_back({RigidTool::convex_hull(all), origin, name});
    return;
  }
  const std::vector<Eigen::Matrix3Xd> hulls = decompose(mesh, opt, hull_vol, name);
  for (size_t i = 0; i < hulls.size(); ++i)
    parts.push_back({RigidTool::convex_hull(hulls[i]), origin, name + "#" + std::to_string(i)});
}

std::vector<ToolPart> link_parts(const urdf::Link& link, const std::string& base_dir, const PathResolver& resolve,
                                 const UrdfToolOptions& opt) {
  std::vector<urdf::CollisionSharedPtr> collisions = link.collision_array;
  if (collisions.empty() && link.collision) collisions.push_back(link.collision);
  std::vector<ToolPart> parts;
  for (size_t i = 0; i < collisions.size(); ++i) {
    const urdf::Collision& c = *collisions[i];
    const std::string name = "link '" + link.name + "' collision '" +
                             (c.name.empty() ? "collision[" + std::to_string(i) + "]" : c.name) + "'";
    if (!c.geometry) fail(name + " has no geometry");
    const Eigen::Isometry3d origin = to_isometry(c.origin, name);
    const urdf::Geometry& g = *c.geometry;
    switch (g.type) {
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(g);
        const Eigen::Vector3d size(b.dim.x, b.dim.y, b.dim.z);
        for (int k = 0; k < 3; ++k) check_positive(size(k), name + ": box size");
        parts.push_back({RigidTool::box(size / 2), origin, name});
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(g);
        check_positive(s.radius, name + ": sphere radius");
        parts.push_back({RigidTool::sphere(s.radius), origin, name});
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& y = static_cast<const urdf::Cylinder&>(g);
        check_positive(y.radius, name + ": cylinder radius");
        check_positive(y.length, name + ": cylinder length");
        parts.push_back({RigidTool::cylinder(y.radius, y.length / 2), origin, name});
        break;
      }
      case urdf::Geometry::MESH:
        add_mesh(static_cast<const urdf::Mesh&>(g), origin, name, base_dir, resolve, opt, parts);
        break;
      default:
        fail(name + " has an unsupported geometry type");
    }
  }
  return parts;
}

std::vector<ToolLink> tools(const std::string& xml, const std::vector<std::string>& links, const PathResolver& resolve,
                            const UrdfToolOptions& opt, const std::string& base_dir) {
  if (!(opt.concavity_tolerance >= 0) || !std::isfinite(opt.concavity_tolerance))
    fail("UrdfToolOptions::concavity_tolerance must be finite and >= 0");
  if (!(opt.decomposition_concavity > 0) || !std::isfinite(opt.decomposition_concavity))
    fail("UrdfToolOptions::decomposition_concavity must be finite and positive");
  if (opt.max_hulls < 1) fail("UrdfToolOptions::max_hulls must be at least 1");
  const urdf::ModelInterfaceSharedPtr model = parse(xml);
  std::vector<ToolLink> out;
  if (links.empty()) {
    for (const auto& [name, link] : model->links_) {  // std::map: sorted by name
      if (!link || (link->collision_array.empty() && !link->collision)) continue;
      out.push_back({name, link_parts(*link, base_dir, resolve, opt)});
    }
    if (out.empty()) fail("URDF robot '" + model->getName() + "' has no link with collision geometry");
    return out;
  }
  std::set<std::string> seen;
  for (const std::string& name : links) {
    if (!seen.insert(name).second) fail("link '" + name + "' is requested twice");
    const urdf::LinkConstSharedPtr link = model->getLink(name);
    if (!link) fail("URDF robot '" + model->getName() + "' has no link '" + name + "'");
    if (link->collision_array.empty() && !link->collision) fail("link '" + name + "' has no collision geometry");
    out.push_back({name, link_parts(*link, base_dir, resolve, opt)});
  }
  return out;
}

}  // namespace

std::vector<ToolLink> tools_from_urdf(const std::string& urdf_xml, const std::vector<std::string>& links,
                                      const PathResolver& resolve, const UrdfToolOptions& options) {
  return tools(urdf_xml, links, resolve, options, "");
}

std::vector<ToolLink> tools_from_urdf_file(const std::string& path, const std::vector<std::string>& links,
                                           const PathResolver& resolve, const UrdfToolOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read URDF file '" + path + "'");
  std::ostringstream xml;
  xml << in.rdbuf();
  return tools(xml.str(), links, resolve, options, fs::absolute(path).parent_path().string());
}

void set_link_pose(ToolLink& link, const Eigen::Isometry3d& link_to_object) {
  for (ToolPart& p : link.parts) p.shape.set_pose(link_to_object * p.part_to_link);
}

void link_wrench(const ToolLink& link, const std::vector<Eigen::Vector3d>& part_force,
                 const std::vector<Eigen::Vector3d>& part_torque, Eigen::Vector3d& force, Eigen::Vector3d& torque) {
  if (part_force.size() != link.parts.size() || part_torque.size() != link.parts.size())
    fail("link_wrench: link '" + link.link + "' has " + std::to_string(link.parts.size()) + " parts but " +
         std::to_string(part_force.size()) + " forces and " + std::to_string(part_torque.size()) + " torques");
  force.setZero();
  torque.setZero();
  for (size_t i = 0; i < link.parts.size(); ++i) {
    const Eigen::Isometry3d& T = link.parts[i].part_to_link;
    const Eigen::Vector3d f = T.linear() * part_force[i];
    force += f;
    torque += T.linear() * part_torque[i] + T.translation().cross(f);
  }
}

}  // namespace deformable_gf
