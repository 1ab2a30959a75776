#include "deformable_gf/simulation/node_parameters.h"

#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>

namespace deformable_gf {
namespace {

template <class T>
const char* kind();
template <> const char* kind<double>() { return "a number"; }
template <> const char* kind<int>() { return "an integer"; }
template <> const char* kind<bool>() { return "true or false"; }
template <> const char* kind<std::string>() { return "a string"; }
template <> const char* kind<std::vector<double>>() { return "a list of numbers"; }
template <> const char* kind<std::vector<int>>() { return "a list of integers"; }

// Reads entries of one map and remembers which names were asked for.
class Reader {
 public:
  explicit Reader(const YAML::Node& p) : p_(p) {
    if (p_ && !p_.IsNull() && !p_.IsMap()) throw std::invalid_argument("the node's parameters must be a map of names to values");
  }

  YAML::Node node(const std::string& name) {
    used_.insert(name);
    if (!p_ || p_.IsNull()) return YAML::Node();
    return p_[name];
  }

  template <class T>
  T get(const std::string& name, const T& fallback) {
    const YAML::Node n = node(name);
    if (!n || n.IsNull()) return fallback;
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument("parameter ~" + name + " must be " + kind<T>() + ", got " + YAML::Dump(n));
    }
  }

  double positive(const std::string& name, double fallback, bool allow_zero, const char* unit) {
    const double v = get<double>(name, fallback);
    if (!std::isfinite(v) || v < 0 || (!allow_zero && v == 0))
      throw std::invalid_argument("parameter ~" + name + " must be " + (allow_zero ? ">= 0" : "> 0") + " " + unit +
                                  ", got " + std::to_string(v));
    return v;
  }

  template <class E>
  E choice(const std::string& name, const std::string& fallback, const std::vector<std::pair<std::string, E>>& options) {
    const std::string v = get<std::string>(name, fallback);
    std::string names;
    for (const auto& [key, value] : options) {
      if (v == key) return value;
      names += (names.empty() ? "'" : ", '") + key + "'";
    }
    throw std::invalid_argument("parameter ~" + name + " must be one of " + names + ", got '" + v + "'");
  }

  std::vector<std::string> unknown() const {
    std::vector<std::string> out;
    if (!p_ || !p_.IsMap()) return out;
    for (const auto& kv : p_) {
      const std::string key = kv.first.as<std::string>();
      if (!used_.count(key)) out.push_back(key);
    }
    return out;
  }

 private:
  YAML::Node p_;
  std::set<std::string> used_;
};

}  // namespace

NodeParameters read_node_parameters(const YAML::Node& params, const PathResolver& resolve) {
  Reader r(params);
  NodeParameters p;
  SimulationConfig& c = p.simulation;
  p.model_path = r.get<std::string>("model_path", "");
  p.zones_path = r.get<std::string>("zones", "");
  if (!p.model_path.empty() && !p.zones_path.empty())
    throw std::invalid_argument("parameters ~model_path and ~zones: give one model or one zone file, not both");
  p.zone_update_rate = r.positive("zone_update_rate", 2.0, true, "Hz (0: the zones' frames are read once)");
  p.frame_id = r.get<std::string>("frame_id", p.frame_id);
  if (p.frame_id.empty()) throw std::invalid_argument("parameter ~frame_id must not be empty");
  p.cost_model_file = r.get<std::string>("cost_model_file", "");
  p.publish_rate = r.positive("publish_rate", 30.0, true, "Hz (0: publish every solve)");
  p.contact_rate = r.positive("contact_rate", 100.0, false, "Hz");
  p.haptic_rate = r.positive("haptic_rate", 1000.0, true, "Hz (0: no haptic loop)");
  p.tf_timeout = r.positive("tf_timeout", 0.5, false, "s");
  // what stands between the contact force and a hand (docs/ros_api.md, "Safety")
  p.haptic.safety.max_force = r.positive("haptic_max_force", 3.0, false, "N");
  p.haptic.safety.max_force_rate = r.positive("haptic_max_force_rate", 200.0, false, "N/s");
  p.haptic.safety.passivity = r.get<bool>("haptic_passivity", true);
  p.max_extrapolation = r.positive("haptic_max_extrapolation", 0.0, true, "m (0: the model's mean edge length)");
  p.haptic.blend_time = r.positive("haptic_blend_time", 0.005, true, "s");
  p.haptic.pose_timeout = r.positive("pose_timeout", 0.1, false, "s");
  p.haptic.stale_fade_time = r.positive("stale_fade_time", 0.05, true, "s");
  p.broadcast_tool_frames = r.get<bool>("broadcast_tool_frames", true);
  p.blas_threads = r.get<int>("blas_threads", 1);
  if (p.blas_threads < 1) throw std::invalid_argument("parameter ~blas_threads must be >= 1, got " + std::to_string(p.blas_threads));
  p.solve_on_pose = r.get<bool>("solve_on_pose", false);

  // the simulation's own parameters: ranges checked by SimulationConfig::validate
  c.shear_modulus = r.get<double>("shear_modulus", c.shear_modulus);
  c.density = r.get<double>("density", c.density);
  const std::vector<double> g = r.get<std::vector<double>>("gravity", {0.0, 0.0, -9.81});
  if (g.size() != 3) throw std::invalid_argument("parameter ~gravity must be a list of 3 numbers [m/s^2]");
  c.gravity << g[0], g[1], g[2];
  c.haptic_max_stiffness = r.get<double>("haptic_max_stiffness", 0.0);
  c.max_penetration = r.get<double>("max_penetration", 0.0);
  c.probe_radius = r.get<double>("probe_radius", c.probe_radius);
  c.rigid_stiffness = r.get<double>("rigid_stiffness", c.rigid_stiffness);
  c.max_contact_vertices = r.get<int>("max_contact_vertices", c.max_contact_vertices);
  c.max_update_seconds = r.get<double>("max_update_seconds", 0.0);
  c.contact_mode = r.choice<ContactMode>("contact_mode", "frictionless",
                                         {{"frictionless", ContactMode::Frictionless}, {"sticking", ContactMode::Sticking}});
  c.max_passes = r.get<int>("max_passes", 30);
  c.region_of_interest = r.get<std::vector<int>>("region_of_interest", {});
  try {
    c.indefinite_model = parse_indefinite_policy(r.get<std::string>("indefinite_model", "refuse"));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~indefinite_model ") + e.what());
  }
  c.decompress_wavelet = r.get<bool>("decompress_wavelet_models", false);
  // Deterministic replay (~solve_on_pose) never drops a tool on wall time; the haptic
  // loop still fades a stale tool's force.
  c.pose_timeout = p.solve_on_pose ? 0.0 : p.haptic.pose_timeout;

  UrdfToolOptions uopt;
  uopt.mesh = r.choice<MeshCollision>("mesh_collision", "auto",
                                      {{"hull", MeshCollision::ConvexHull}, {"decompose", MeshCollision::Decompose},
                                       {"auto", MeshCollision::Auto}});
  const std::string urdf = r.get<std::string>("tool_description", "");
  p.tools = parse_tools(r.node("tools"), urdf, uopt, resolve, p.tool_problems);
  for (const ToolSpec& t : p.tools) c.tools.push_back(t.tool);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("parameter ~") + e.what());
  }
  p.unknown = r.unknown();
  return p;
}

std::string resolve_models_path(const std::string& path, const std::string& models_dir) {
  const std::string prefix = "models://";
  if (path.compare(0, prefix.size(), prefix) != 0) return path;
  return models_dir + "/" + path.substr(prefix.size());
}

std::string default_model_file(const std::string& share_dir, const std::string& built) {
  const std::string installed = share_dir + "/models/nodule.h5";
  if (!share_dir.empty() && std::ifstream(installed).good()) return installed;
  return built;
}

void resolve_model_paths(NodeParameters& p, const std::string& default_model) {
  const std::string models = default_model.substr(0, default_model.rfind('/'));
  p.model_path = p.model_path.empty() ? default_model : resolve_models_path(p.model_path, models);
  p.zones_path = resolve_models_path(p.zones_path, models);
}

std::string cost_model_path(const NodeParameters& p, const char* ros_home, const char* home) {
  if (!p.cost_model_file.empty()) return p.cost_model_file;
  const std::string dir = ros_home ? ros_home : std::string(home ? home : "/tmp") + "/.ros";
  return dir + "/deformable_gf_cost_model";
}

}  // namespace deformable_gf
