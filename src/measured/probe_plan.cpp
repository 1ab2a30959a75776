#include "deformable_gf/measured/probe_plan.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "deformable_gf/common/atomic_file.h"

namespace deformable_gf {
namespace {

double dist(const Eigen::Matrix3Xd& p, int a, int b) { return (p.col(a) - p.col(b)).norm(); }

// 2-opt on an open path: reversing order[i..j] replaces the moves into i and out of j
// (either may not exist at the ends of the path). Repeats until no reversal shortens
// the path by more than round-off.
void two_opt(const Eigen::Matrix3Xd& p, std::vector<int>& order) {
  const int n = static_cast<int>(order.size());
  const double eps = 1e-12 * (path_length(p, order) + 1e-300);
  for (bool improved = true; improved;) {
    improved = false;
    for (int i = 0; i < n - 1; ++i)
      for (int j = i + 1; j < n; ++j) {
        const double before = (i > 0 ? dist(p, order[i - 1], order[i]) : 0) +
                              (j + 1 < n ? dist(p, order[j], order[j + 1]) : 0);
        const double after = (i > 0 ? dist(p, order[i - 1], order[j]) : 0) +
                             (j + 1 < n ? dist(p, order[i], order[j + 1]) : 0);
        if (after < before - eps) {
          std::reverse(order.begin() + i, order.begin() + j + 1);
          improved = true;
        }
      }
  }
}

std::vector<int> nearest_neighbour(const Eigen::Matrix3Xd& p) {
  const int n = static_cast<int>(p.cols());
  std::vector<int> order{0};
  std::vector<char> used(n, 0);
  used[0] = 1;
  for (int k = 1; k < n; ++k) {
    int best = -1;
    double bd = std::numeric_limits<double>::infinity();
    for (int c = 0; c < n; ++c)
      if (!used[c] && dist(p, order.back(), c) < bd) bd = dist(p, order.back(), c), best = c;
    used[best] = 1;
    order.push_back(best);
  }
  return order;
}

[[noreturn]] void bad_file(const std::string& path, const std::string& what) {
  throw std::runtime_error("probe plan '" + path + "': " + what);
}

template <class T>
T field(const YAML::Node& n, const std::string& key, const std::string& path) {
  if (!n[key]) bad_file(path, "missing '" + key + "'");
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception&) {
    bad_file(path, "'" + key + "' has the wrong type");
  }
}

Eigen::Vector3d vec3(const YAML::Node& n, const std::string& key, const std::string& path) {
  const auto v = field<std::vector<double>>(n, key, path);
  if (v.size() != 3) bad_file(path, "'" + key + "' must have 3 numbers");
  return {v[0], v[1], v[2]};
}

}  // namespace

std::vector<int> probe_vertices(const SubdivisionHierarchy& h, int level, const std::vector<int>& held) {
  if (level < 0 || level > h.levels())
    throw std::invalid_argument("constraint level " + std::to_string(level) + " is outside the mesh's levels 0.." +
                                std::to_string(h.levels()));
  const int n = h.mesh.num_vertices();
  std::vector<char> is_held(n, 0);
  for (int v : held) {
    if (v < 0 || v >= n)
      throw std::invalid_argument("held vertex " + std::to_string(v) + " is outside [0, " + std::to_string(n) + ")");
    is_held[v] = 1;
  }
  std::vector<int> out;
  for (int v = 0; v < h.level_vertex_count[level]; ++v)
    if (!is_held[v]) out.push_back(v);
  if (out.empty())
    throw std::invalid_argument("every vertex of level " + std::to_string(level) +
                                " is held: nothing to probe (hold less, or take a finer level)");
  return out;
}

double path_length(const Eigen::Matrix3Xd& points, const std::vector<int>& order) {
  double s = 0;
  for (size_t k = 1; k < order.size(); ++k) s += dist(points, order[k - 1], order[k]);
  return s;
}

std::vector<int> short_path(const Eigen::Matrix3Xd& points) {
  if (points.cols() == 0) return {};
  std::vector<int> nn = nearest_neighbour(points), given(points.cols());
  std::iota(given.begin(), given.end(), 0);
  two_opt(points, nn);
  two_opt(points, given);
  return path_length(points, nn) <= path_length(points, given) ? nn : given;
}

std::vector<Eigen::Vector3d> press_directions(const Eigen::Vector3d& approach, int directions, double tilt_rad) {
  if (directions != 1 && directions != 3) throw std::invalid_argument("directions must be 1 or 3");
  const Eigen::Vector3d n = approach.normalized();
  if (directions == 1) return {n};
  if (!(tilt_rad > 0 && tilt_rad < M_PI / 2)) throw std::invalid_argument("the tilt must be in (0, pi/2)");
  const Eigen::Vector3d a = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d t1 = n.cross(a).normalized(), t2 = n.cross(t1);
  return {n, std::cos(tilt_rad) * n + std::sin(tilt_rad) * t1, std::cos(tilt_rad) * n + std::sin(tilt_rad) * t2};
}

ProbePlan plan_probes(const SubdivisionHierarchy& h, double length_scale_m, int level, const std::vector<int>& held,
                      const PressSpec& press, int directions, double tilt_rad) {
  press_directions(Eigen::Vector3d::UnitZ(), directions, tilt_rad);  // refuses bad counts and tilts before any work
  if (!(length_scale_m > 0) || !std::isfinite(length_scale_m))
    throw std::invalid_argument("the length scale must be positive");
  if (!(press.value > 0) || !std::isfinite(press.value))
    throw std::invalid_argument(std::string("the press ") + (press.kind == PressSpec::Kind::Depth ? "depth" : "force") +
                                " must be positive");
  const std::vector<int> ids = probe_vertices(h, level, held);
  const Eigen::Matrix3Xd normals = vertex_normals(h.mesh);
  Eigen::Matrix3Xd x(3, ids.size());
  for (size_t k = 0; k < ids.size(); ++k) x.col(k) = h.mesh.vertices.col(ids[k]) * length_scale_m;
  ProbePlan plan;
  plan.level = level;
  plan.directions = directions;
  plan.tilt_rad = directions == 3 ? tilt_rad : 0;
  plan.num_vertices = h.mesh.num_vertices();
  plan.length_scale_m = length_scale_m;
  plan.held = held;
  std::sort(plan.held.begin(), plan.held.end());
  plan.held.erase(std::unique(plan.held.begin(), plan.held.end()), plan.held.end());
  plan.press = press;
  const std::vector<int> order = short_path(x);
  std::vector<int> identity(ids.size());
  std::iota(identity.begin(), identity.end(), 0);
  plan.tour_length_m = path_length(x, order);
  plan.input_order_length_m = path_length(x, identity);
  for (int k : order) {
    if (!(normals.col(ids[k]).norm() > 0.5))
      throw std::invalid_argument("vertex " + std::to_string(ids[k]) + " has no normal (no incident face)");
    for (const Eigen::Vector3d& d : press_directions(-normals.col(ids[k]), directions, tilt_rad)) {
      ProbeTarget t;
      t.vertex = ids[k];
      t.position_m = x.col(k);
      t.approach = d;
      plan.probes.push_back(t);
    }
  }
  return plan;
}

Eigen::Quaterniond approach_orientation(const Eigen::Vector3d& approach) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), approach.normalized());
}

void write_probe_plan(const std::string& path, const ProbePlan& plan, const std::string& source) {
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  auto seq3 = [&](const Eigen::Vector3d& v) { y << YAML::Flow << YAML::BeginSeq << v(0) << v(1) << v(2) << YAML::EndSeq; };
  y << YAML::BeginMap;
  y << YAML::Key << "format" << YAML::Value << "deformable_gf probe plan";
  y << YAML::Key << "version" << YAML::Value << 1;
  y << YAML::Key << "source" << YAML::Value << source;
  y << YAML::Key << "level" << YAML::Value << plan.level;
  y << YAML::Key << "directions" << YAML::Value << plan.directions;
  y << YAML::Key << "tilt_rad" << YAML::Value << plan.tilt_rad;
  y << YAML::Key << "num_vertices" << YAML::Value << plan.num_vertices;
  y << YAML::Key << "length_scale_m" << YAML::Value << plan.length_scale_m;
  y << YAML::Key << (plan.press.kind == PressSpec::Kind::Depth ? "press_depth_m" : "press_force_n") << YAML::Value
    << plan.press.value;
  y << YAML::Key << "tour_length_m" << YAML::Value << plan.tour_length_m;
  y << YAML::Key << "input_order_length_m" << YAML::Value << plan.input_order_length_m;
  y << YAML::Key << "held_vertices" << YAML::Value << YAML::Flow << plan.held;
  y << YAML::Key << "probes" << YAML::Value << YAML::BeginSeq;
  for (const ProbeTarget& t : plan.probes) {
    y << YAML::Flow << YAML::BeginMap << YAML::Key << "vertex" << YAML::Value << t.vertex;
    y << YAML::Key << "position" << YAML::Value;
    seq3(t.position_m);
    y << YAML::Key << "approach" << YAML::Value;
    seq3(t.approach);
    y << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << y.c_str() << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp);
  });
}

ProbePlan read_probe_plan(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error("cannot read probe plan '" + path + "'");
  } catch (const YAML::Exception& e) {
    bad_file(path, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap() || field<std::string>(root, "format", path) != "deformable_gf probe plan")
    bad_file(path, "not a probe plan (format: deformable_gf probe plan)");
  if (field<int>(root, "version", path) != 1) bad_file(path, "unknown version (this build reads version 1)");
  ProbePlan p;
  p.level = field<int>(root, "level", path);
  p.directions = field<int>(root, "directions", path);
  p.tilt_rad = field<double>(root, "tilt_rad", path);
  if (p.directions != 1 && p.directions != 3) bad_file(path, "'directions' must be 1 or 3");
  p.num_vertices = field<int>(root, "num_vertices", path);
  p.length_scale_m = field<double>(root, "length_scale_m", path);
  if (root["press_depth_m"].IsDefined() == root["press_force_n"].IsDefined())
    bad_file(path, "needs exactly one of press_depth_m and press_force_n");
  p.press.kind = root["press_depth_m"] ? PressSpec::Kind::Depth : PressSpec::Kind::Force;
  p.press.value = field<double>(root, root["press_depth_m"] ? "press_depth_m" : "press_force_n", path);
  p.tour_length_m = field<double>(root, "tour_length_m", path);
  p.input_order_length_m = field<double>(root, "input_order_length_m", path);
  p.held = field<std::vector<int>>(root, "held_vertices", path);
  const YAML::Node probes = root["probes"];
  if (!probes || !probes.IsSequence()) bad_file(path, "missing the list 'probes'");
  for (size_t i = 0; i < probes.size(); ++i) {
    ProbeTarget t;
    t.vertex = field<int>(probes[i], "vertex", path);
    if (t.vertex < 0 || t.vertex >= p.num_vertices)
      bad_file(path, "probes[" + std::to_string(i) + "].vertex is outside [0, num_vertices)");
    t.position_m = vec3(probes[i], "position", path);
    t.approach = vec3(probes[i], "approach", path);
    if (std::abs(t.approach.norm() - 1) > 1e-6) bad_file(path, "probes[" + std::to_string(i) + "].approach is not a unit vector");
    p.probes.push_back(t);
  }
  return p;
}

}  // namespace deformable_gf
