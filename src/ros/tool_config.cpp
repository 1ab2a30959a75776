#include "tool_config.h"

#include <ros/package.h>

#include <set>
#include <stdexcept>

namespace deformable_gf {
namespace {

double number(XmlRpc::XmlRpcValue& v, const std::string& what) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble) return static_cast<double>(v);
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return static_cast<int>(v);
  throw std::invalid_argument(what + " must be a number");
}

std::string text(XmlRpc::XmlRpcValue& entry, const char* key, const std::string& fallback) {
  if (!entry.hasMember(key)) return fallback;
  if (entry[key].getType() != XmlRpc::XmlRpcValue::TypeString)
    throw std::invalid_argument(std::string("'") + key + "' must be a string");
  return static_cast<std::string>(entry[key]);
}

RigidTool inline_shape(XmlRpc::XmlRpcValue& s) {
  if (s.getType() != XmlRpc::XmlRpcValue::TypeStruct) throw std::invalid_argument("'shape' must be a dict");
  const std::string type = text(s, "type", "");
  auto need = [&](const char* k) {
    if (!s.hasMember(k)) throw std::invalid_argument("shape '" + type + "' needs '" + k + "'");
    return number(s[k], std::string("shape.") + k);
  };
  if (type == "sphere") return RigidTool::sphere(need("radius"));
  if (type == "cylinder") return RigidTool::cylinder(need("radius"), 0.5 * need("length"));
  if (type == "box") {
    if (!s.hasMember("size") || s["size"].getType() != XmlRpc::XmlRpcValue::TypeArray || s["size"].size() != 3)
      throw std::invalid_argument("shape 'box' needs 'size: [x, y, z]' (full edge lengths, m)");
    Eigen::Vector3d h;
    for (int i = 0; i < 3; ++i) h(i) = 0.5 * number(s["size"][i], "shape.size");
    return RigidTool::box(h);
  }
  throw std::invalid_argument("shape type '" + type + "' is not sphere, box, cylinder or point");
}

// package://pkg/path through rospack, as robot_state_publisher and RViz resolve meshes.
std::string resolve_package(const std::string& uri) {
  const std::string prefix = "package://";
  if (uri.compare(0, prefix.size(), prefix) != 0) return "";  // another scheme: cannot resolve
  const std::string rest = uri.substr(prefix.size());
  const size_t slash = rest.find('/');
  const std::string pkg = rest.substr(0, slash);
  const std::string dir = ros::package::getPath(pkg);
  if (dir.empty()) return "";  // tools_from_urdf names the URI it could not resolve
  return dir + (slash == std::string::npos ? "" : rest.substr(slash));
}

}  // namespace

std::vector<ToolSpec> parse_tools(XmlRpc::XmlRpcValue tools, const std::string& urdf_xml,
                                  const UrdfToolOptions& urdf_options, std::vector<std::string>& problems) {
  std::vector<ToolSpec> out;
  if (tools.getType() == XmlRpc::XmlRpcValue::TypeInvalid) return out;  // no tools: contacts topic only
  if (tools.getType() != XmlRpc::XmlRpcValue::TypeArray)
    throw std::invalid_argument("~tools must be a list of tool entries");
  std::set<std::string> names;
  for (int i = 0; i < tools.size(); ++i) {
    XmlRpc::XmlRpcValue& e = tools[i];
    const std::string where = "~tools[" + std::to_string(i) + "]";
    try {
      if (e.getType() != XmlRpc::XmlRpcValue::TypeStruct) throw std::invalid_argument("must be a dict");
      ToolSpec spec;
      SimulationTool& t = spec.tool;
      t.name = text(e, "name", "");
      std::string name_error;
      if (t.name.empty() || !ros::names::validate(t.name, name_error) || t.name.find('/') != std::string::npos)
        throw std::invalid_argument("needs a 'name' that is a plain ROS name (letters, digits, _)");
      if (!names.insert(t.name).second) throw std::invalid_argument("name '" + t.name + "' is used twice");
      const std::string link = text(e, "urdf_link", "");
      if (e.hasMember("shape") == !link.empty())
        throw std::invalid_argument("give exactly one of 'shape' or 'urdf_link'");
      if (!link.empty()) {
        if (urdf_xml.empty())
          throw std::invalid_argument("uses urdf_link '" + link + "' but ~tool_description (URDF) is empty");
        std::vector<ToolLink> links = tools_from_urdf(urdf_xml, {link}, resolve_package, urdf_options);
        t.parts = links.at(0).parts;
      } else if (e["shape"].getType() == XmlRpc::XmlRpcValue::TypeStruct && e["shape"].hasMember("type") &&
                 e["shape"]["type"].getType() == XmlRpc::XmlRpcValue::TypeString &&
                 static_cast<std::string>(e["shape"]["type"]) == "point") {
        t.point = true;
        if (e.hasMember("static_friction")) t.static_friction = number(e["static_friction"], "static_friction");
        if (e.hasMember("kinetic_friction")) t.kinetic_friction = number(e["kinetic_friction"], "kinetic_friction");
      } else {
        t.parts.push_back(ToolPart{inline_shape(e["shape"]), Eigen::Isometry3d::Identity(), "tool '" + t.name + "' shape"});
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
      out.push_back(std::move(spec));
    } catch (const std::exception& ex) {
      problems.push_back(where + ": " + ex.what());
    }
  }
  return out;
}

}  // namespace deformable_gf
