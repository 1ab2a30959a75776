#include "deformable_gf/simulation/tool_specs.h"

#include <regex>
#include <set>
#include <stdexcept>

namespace deformable_gf {
namespace {

double number(const YAML::Node& v, const std::string& what) {
  try {
    if (v.IsScalar()) return v.as<double>();
  } catch (const YAML::Exception&) {
  }
  throw std::invalid_argument("'" + what + "' must be a number");
}

std::string text(const YAML::Node& entry, const char* key, const std::string& fallback) {
  const YAML::Node v = entry[key];
  if (!v || v.IsNull()) return fallback;
  if (!v.IsScalar()) throw std::invalid_argument(std::string("'") + key + "' must be a string");
  return v.as<std::string>();
}

RigidTool inline_shape(const YAML::Node& s) {
  if (!s.IsMap()) throw std::invalid_argument("'shape' must be a dict");
  const std::string type = text(s, "type", "");
  auto need = [&](const char* k) {
    if (!s[k]) throw std::invalid_argument("shape '" + type + "' needs '" + k + "'");
    return number(s[k], std::string("shape.") + k);
  };
  if (type == "sphere") return RigidTool::sphere(need("radius"));
  if (type == "cylinder") return RigidTool::cylinder(need("radius"), 0.5 * need("length"));
  if (type == "box") {
    const YAML::Node size = s["size"];
    if (!size || !size.IsSequence() || size.size() != 3)
      throw std::invalid_argument("shape 'box' needs 'size: [x, y, z]' (full edge lengths, m)");
    Eigen::Vector3d h;
    for (int i = 0; i < 3; ++i) h(i) = 0.5 * number(size[i], "shape.size");
    return RigidTool::box(h);
  }
  throw std::invalid_argument("shape type '" + type + "' is not sphere, box, cylinder or point");
}

// A name usable as one segment of a ROS topic name (~<name>/wrench).
bool plain_name(const std::string& name) {
  static const std::regex re("[A-Za-z][A-Za-z0-9_]*");
  return std::regex_match(name, re);
}

ToolSpec parse_entry(const YAML::Node& e, const std::string& urdf_xml, const UrdfToolOptions& urdf_options,
                     const PathResolver& resolve) {
  if (!e.IsMap()) throw std::invalid_argument("must be a dict");
  ToolSpec spec;
  SimulationTool& t = spec.tool;
  t.name = text(e, "name", "");
  if (!plain_name(t.name)) throw std::invalid_argument("needs a 'name' that is a plain ROS name (letters, digits, _)");
  const std::string link = text(e, "urdf_link", "");
  const YAML::Node shape = e["shape"];
  if (static_cast<bool>(shape) == !link.empty()) throw std::invalid_argument("give exactly one of 'shape' or 'urdf_link'");
  if (!link.empty()) {
    if (urdf_xml.empty()) throw std::invalid_argument("uses urdf_link '" + link + "' but ~tool_description (URDF) is empty");
    t.parts = tools_from_urdf(urdf_xml, {link}, resolve, urdf_options).at(0).parts;
  } else if (shape.IsMap() && text(shape, "type", "") == "point") {
    t.point = true;
    if (e["static_friction"]) t.static_friction = number(e["static_friction"], "static_friction");
    if (e["kinetic_friction"]) t.kinetic_friction = number(e["kinetic_friction"], "kinetic_friction");
  } else {
    t.parts.push_back(ToolPart{inline_shape(shape), Eigen::Isometry3d::Identity(), "tool '" + t.name + "' shape"});
  }
  spec.frame = text(e, "frame", link.empty() ? t.name : link);
  const std::string device = text(e, "device", "");
  spec.pose_topic = text(e, "pose_topic", device.empty() ? "" : device + "/pose");
  spec.point_topic = text(e, "point_topic", "");
  if (!spec.point_topic.empty() && !t.point) throw std::invalid_argument("'point_topic' is for shape type 'point' only");
  if (!spec.point_topic.empty() && !spec.pose_topic.empty())
    throw std::invalid_argument("give one of 'point_topic' and 'pose_topic'/'device'");
  if (t.parts.size() > 64) throw std::invalid_argument("has more than 64 convex pieces");
  t.validate();
  return spec;
}

}  // namespace

std::string describe(const ToolSpec& t) {
  return "tool '" + t.tool.name + "' (" + (t.tool.point ? "point probe" : std::to_string(t.tool.parts.size()) + " convex piece(s)") +
         "), frame '" + t.frame + "', pose from " + (!t.pose_topic.empty() ? t.pose_topic : !t.point_topic.empty() ? t.point_topic : "tf2");
}

std::vector<ToolSpec> parse_tools(const YAML::Node& tools, const std::string& urdf_xml,
                                  const UrdfToolOptions& urdf_options, const PathResolver& resolve,
                                  std::vector<std::string>& problems) {
  std::vector<ToolSpec> out;
  if (!tools || tools.IsNull()) return out;  // no tools: the contacts topic only
  if (!tools.IsSequence()) throw std::invalid_argument("~tools must be a list of tool entries");
  std::set<std::string> names;
  for (size_t i = 0; i < tools.size(); ++i) {
    try {
      ToolSpec spec = parse_entry(tools[i], urdf_xml, urdf_options, resolve);
      if (!names.insert(spec.tool.name).second)
        throw std::invalid_argument("name '" + spec.tool.name + "' is used twice");
      out.push_back(std::move(spec));
    } catch (const std::exception& ex) {
      problems.push_back("~tools[" + std::to_string(i) + "]: " + ex.what());
    }
  }
  return out;
}

PathResolver package_resolver(std::function<std::string(const std::string& package)> package_dir) {
  return [package_dir = std::move(package_dir)](const std::string& uri) -> std::string {
    const std::string prefix = "package://";
    if (uri.compare(0, prefix.size(), prefix) != 0) return "";  // another scheme: cannot resolve
    const std::string rest = uri.substr(prefix.size());
    const size_t slash = rest.find('/');
    const std::string dir = package_dir(rest.substr(0, slash));
    if (dir.empty()) return "";  // tools_from_urdf names the URI it could not resolve
    return dir + (slash == std::string::npos ? "" : rest.substr(slash));
  };
}

}  // namespace deformable_gf
