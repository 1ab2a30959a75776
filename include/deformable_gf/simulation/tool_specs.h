// Tools from the node's ~tools list: each entry names a tool, its collision geometry (an
// inline shape or a link of the URDF in ~tool_description) and where its pose comes from
// (a PoseStamped topic such as a haptic driver's <device>/pose, a PointStamped topic for
// point probes, or tf2: the tool frame in the object frame).
#pragma once

#include <yaml-cpp/yaml.h>

#include <functional>
#include <string>
#include <vector>

#include "deformable_gf/simulation/simulation_config.h"

namespace deformable_gf {

struct ToolSpec {
  SimulationTool tool;      ///< name (used in topic names: ~<name>/wrench), geometry or point probe
  std::string frame;        ///< the tool frame (tf child frame, frame of its wrench)
  std::string pose_topic;   ///< geometry_msgs/PoseStamped; empty: the pose comes from tf2 (or point_topic)
  std::string point_topic;  ///< geometry_msgs/PointStamped (point probes)
  bool from_tf() const { return pose_topic.empty() && point_topic.empty(); }
};

/// "tool '<name>' (point probe | N convex piece(s)), frame '<frame>', pose from <topic | tf2>".
std::string describe(const ToolSpec& t);

/// A PathResolver for package://<package>/<path> URIs (URDF meshes): the folder
/// `package_dir` gives for the package (rospack's in the node; "" if it does not know
/// it) and the path within it. Any other scheme, or an unknown package, resolves to "".
PathResolver package_resolver(std::function<std::string(const std::string& package)> package_dir);

/// Parses `tools` (a list of maps; null: no tools) with `urdf_xml` (may be empty when no
/// entry uses urdf_link). A bad entry (e.g. a URDF link without collision geometry) is
/// left out and its problem, naming the entry, appended to `problems`; a value that is not
/// a list throws std::invalid_argument.
std::vector<ToolSpec> parse_tools(const YAML::Node& tools, const std::string& urdf_xml,
                                  const UrdfToolOptions& urdf_options, const PathResolver& resolve,
                                  std::vector<std::string>& problems);

}  // namespace deformable_gf
