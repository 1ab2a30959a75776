// The node's parameters read from YAML trees as the parameter server holds them: the
// shipped files, defaults, refusals naming the parameter, and the ~tools list.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "deformable_gf/simulation/node_parameters.h"

namespace deformable_gf {
namespace {

const std::string kSource = DGF_SOURCE_DIR;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string refusal(const std::string& yaml) {
  try {
    read_node_parameters(YAML::Load(yaml));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(NodeParameters, ShippedConfigIsReadWholeAndStatesTheDefaults) {
  const NodeParameters file = read_node_parameters(YAML::LoadFile(kSource + "/config/deformable_sim.yaml"));
  EXPECT_TRUE(file.unknown.empty()) << "first unknown: " << file.unknown.front();
  const NodeParameters none = read_node_parameters(YAML::Node());
  // what the file says is what the node does without it
  EXPECT_EQ(file.frame_id, none.frame_id);
  EXPECT_EQ(file.simulation.shear_modulus, none.simulation.shear_modulus);
  EXPECT_EQ(file.simulation.gravity, none.simulation.gravity);
  EXPECT_EQ(file.simulation.max_contact_vertices, none.simulation.max_contact_vertices);
  EXPECT_EQ(file.simulation.max_passes, none.simulation.max_passes);
  EXPECT_EQ(file.simulation.probe_radius, none.simulation.probe_radius);
  EXPECT_EQ(file.simulation.rigid_stiffness, none.simulation.rigid_stiffness);
  EXPECT_EQ(file.publish_rate, none.publish_rate);
  EXPECT_EQ(file.contact_rate, none.contact_rate);
  EXPECT_EQ(file.haptic_rate, none.haptic_rate);
  EXPECT_EQ(file.haptic.safety.max_force, none.haptic.safety.max_force);
  EXPECT_EQ(file.haptic.safety.max_force_rate, none.haptic.safety.max_force_rate);
  EXPECT_EQ(file.haptic.pose_timeout, none.haptic.pose_timeout);
  EXPECT_EQ(file.simulation.pose_timeout, file.haptic.pose_timeout);
  EXPECT_EQ(file.zones_path, none.zones_path);
  EXPECT_EQ(file.zone_update_rate, none.zone_update_rate);
  EXPECT_TRUE(file.tools.empty());
}

TEST(NodeParameters, ShippedToolFilesGiveTheirTools) {
  YAML::Node probe = YAML::LoadFile(kSource + "/config/tools_probe.yaml");
  NodeParameters p = read_node_parameters(probe);
  ASSERT_EQ(p.tools.size(), 1u);
  EXPECT_TRUE(p.tool_problems.empty());
  EXPECT_EQ(p.tools[0].tool.name, "probe");
  EXPECT_EQ(p.tools[0].pose_topic, "phantom/pose");
  EXPECT_EQ(p.tools[0].frame, "probe_link");
  ASSERT_EQ(p.tools[0].tool.parts.size(), 1u);
  ASSERT_EQ(p.simulation.tools.size(), 1u);

  YAML::Node urdf = YAML::LoadFile(kSource + "/config/tools_urdf.yaml");
  urdf["tool_description"] = read_text(kSource + "/urdf/probe_tool.urdf");
  p = read_node_parameters(urdf);
  ASSERT_EQ(p.tools.size(), 1u) << (p.tool_problems.empty() ? "" : p.tool_problems.front());
  EXPECT_EQ(p.tools[0].frame, "probe_link");  // the link's name by default
  EXPECT_FALSE(p.tools[0].tool.parts.empty());

  YAML::Node finger = YAML::LoadFile(kSource + "/config/tools_finger.yaml");
  finger["tool_description"] = read_text(kSource + "/urdf/elastic_finger.urdf");
  p = read_node_parameters(finger);
  ASSERT_EQ(p.tools.size(), 1u) << (p.tool_problems.empty() ? "" : p.tool_problems.front());
  EXPECT_EQ(p.tools[0].frame, "obstacle");
  EXPECT_TRUE(p.tools[0].pose_topic.empty());  // from tf2: robot_state_publisher
}

TEST(NodeParameters, BadValuesAreRefusedNamingTheParameter) {
  EXPECT_NE(refusal("shear_modulus: soft").find("~shear_modulus must be a number"), std::string::npos);
  EXPECT_NE(refusal("shear_modulus: -3").find("shear_modulus"), std::string::npos);
  EXPECT_NE(refusal("contact_rate: 0").find("~contact_rate must be > 0"), std::string::npos);
  EXPECT_NE(refusal("haptic_max_force: .nan").find("~haptic_max_force"), std::string::npos);
  EXPECT_NE(refusal("contact_mode: slippery").find("'frictionless', 'sticking', got 'slippery'"), std::string::npos);
  EXPECT_NE(refusal("mesh_collision: voxel").find("~mesh_collision"), std::string::npos);
  EXPECT_NE(refusal("gravity: [0, -9.81]").find("~gravity must be a list of 3"), std::string::npos);
  EXPECT_NE(refusal("blas_threads: 0").find("~blas_threads must be >= 1"), std::string::npos);
  EXPECT_NE(refusal("max_passes: 2.5").find("~max_passes must be an integer"), std::string::npos);
  EXPECT_NE(refusal("solve_on_pose: maybe").find("~solve_on_pose must be true or false"), std::string::npos);
  EXPECT_NE(refusal("indefinite_model: ignore").find("~indefinite_model"), std::string::npos);
  EXPECT_NE(refusal("frame_id: ''").find("~frame_id must not be empty"), std::string::npos);
  EXPECT_NE(refusal("tools: {name: probe}").find("~tools must be a list"), std::string::npos);
  EXPECT_NE(refusal("[1, 2]").find("must be a map"), std::string::npos);
  EXPECT_NE(refusal("zone_update_rate: -1").find("~zone_update_rate"), std::string::npos);
  EXPECT_NE(refusal("model_path: a.h5\nzones: z.yaml").find("~model_path and ~zones"), std::string::npos);
  EXPECT_EQ(refusal("indefinite_model: symmetrise"), "");
}

TEST(NodeParameters, ModelsPathsAreInThePackagesModelsFolder) {
  EXPECT_EQ(resolve_models_path("models://finger/zones.yaml", "/opt/share/deformable_gf/models"),
            "/opt/share/deformable_gf/models/finger/zones.yaml");
  EXPECT_EQ(resolve_models_path("/data/zones.yaml", "/x"), "/data/zones.yaml");
  EXPECT_EQ(resolve_models_path("relative/models://a", "/x"), "relative/models://a");
  EXPECT_EQ(resolve_models_path("", "/x"), "");
}

TEST(NodeParameters, TheDefaultModelIsTheInstalledOneIfThereElseTheBuilt) {
  const std::string share = ::testing::TempDir() + "/dgf_share_" + std::to_string(::getpid());
  EXPECT_EQ(default_model_file(share, "/build/nodule.h5"), "/build/nodule.h5");  // nothing installed there
  EXPECT_EQ(default_model_file("", "/build/nodule.h5"), "/build/nodule.h5");     // no package folder known
  std::filesystem::create_directories(share + "/models");
  std::ofstream(share + "/models/nodule.h5") << "x";
  EXPECT_EQ(default_model_file(share, "/build/nodule.h5"), share + "/models/nodule.h5");
  std::filesystem::remove_all(share);
}

TEST(NodeParameters, ModelPathsDefaultToTheDefaultModelAndResolveModelsUris) {
  NodeParameters p = read_node_parameters(YAML::Node());
  resolve_model_paths(p, "/share/models/nodule.h5");
  EXPECT_EQ(p.model_path, "/share/models/nodule.h5");
  EXPECT_EQ(p.zones_path, "");
  p = read_node_parameters(YAML::Load("model_path: models://big.h5"));
  resolve_model_paths(p, "/share/models/nodule.h5");
  EXPECT_EQ(p.model_path, "/share/models/big.h5");
  p = read_node_parameters(YAML::Load("zones: models://finger/zones.yaml"));
  resolve_model_paths(p, "/share/models/nodule.h5");
  EXPECT_EQ(p.zones_path, "/share/models/finger/zones.yaml");
  p = read_node_parameters(YAML::Load("model_path: /data/part.h5"));
  resolve_model_paths(p, "/share/models/nodule.h5");
  EXPECT_EQ(p.model_path, "/data/part.h5");
}

TEST(NodeParameters, PackageUrisResolveThroughThePackagesFolder) {
  const PathResolver resolve = package_resolver([](const std::string& package) {
    return package == "probe_description" ? std::string("/opt/ros/share/probe_description") : std::string();
  });
  EXPECT_EQ(resolve("package://probe_description/meshes/tip.stl"), "/opt/ros/share/probe_description/meshes/tip.stl");
  EXPECT_EQ(resolve("package://probe_description"), "/opt/ros/share/probe_description");
  EXPECT_EQ(resolve("package://unknown_pkg/meshes/tip.stl"), "");  // the package is not known
  EXPECT_EQ(resolve("http://example.org/tip.stl"), "");            // another scheme
}

TEST(NodeParameters, UnknownNamesAreReportedNotRead) {
  const NodeParameters p = read_node_parameters(YAML::Load("shear_modulos: 3\nshear_modulus: 5000"));
  EXPECT_EQ(p.simulation.shear_modulus, 5000);
  ASSERT_EQ(p.unknown.size(), 1u);
  EXPECT_EQ(p.unknown[0], "shear_modulos");
}

TEST(NodeParameters, DeterministicReplayNeverDropsATool) {
  const NodeParameters p = read_node_parameters(YAML::Load("solve_on_pose: true\npose_timeout: 0.2"));
  EXPECT_EQ(p.simulation.pose_timeout, 0.0);
  EXPECT_EQ(p.haptic.pose_timeout, 0.2);  // the haptic loop still fades a stale tool
}

TEST(NodeParameters, BadToolEntriesAreLeftOutAndNamed) {
  const NodeParameters p = read_node_parameters(YAML::Load(R"(
tools:
  - {name: good, shape: {type: sphere, radius: 0.01}, device: phantom}
  - {name: good, shape: {type: sphere, radius: 0.01}}
  - {name: noradius, shape: {type: sphere}}
  - {name: linked, urdf_link: finger}
  - {name: both, urdf_link: finger, shape: {type: sphere, radius: 0.01}}
  - {name: 'bad/name', shape: {type: sphere, radius: 0.01}}
  - {name: pointy, shape: {type: box, size: [0.01, 0.01, 0.01]}, point_topic: p}
  - {name: pt, shape: {type: point}, point_topic: stylus, kinetic_friction: 0.1}
  - 42
)"));
  ASSERT_EQ(p.tools.size(), 2u);
  EXPECT_EQ(p.tools[0].tool.name, "good");
  EXPECT_TRUE(p.tools[1].tool.point);
  EXPECT_EQ(p.tools[1].point_topic, "stylus");
  EXPECT_EQ(p.tools[1].tool.kinetic_friction, 0.1);
  const std::vector<std::string> expect = {
      "~tools[1]: name 'good' is used twice",      "~tools[2]: shape 'sphere' needs 'radius'",
      "~tools[3]: uses urdf_link 'finger' but ~tool_description (URDF) is empty",
      "~tools[4]: give exactly one of 'shape' or 'urdf_link'",
      "~tools[5]: needs a 'name' that is a plain ROS name",
      "~tools[6]: 'point_topic' is for shape type 'point' only", "~tools[8]: must be a dict"};
  ASSERT_EQ(p.tool_problems.size(), expect.size());
  for (size_t i = 0; i < expect.size(); ++i)
    EXPECT_EQ(p.tool_problems[i].rfind(expect[i], 0), 0u) << p.tool_problems[i];
}

TEST(NodeParameters, CostModelPathIsTheGivenFileOrInRosHome) {
  NodeParameters p = read_node_parameters(YAML::Node());
  EXPECT_EQ(cost_model_path(p, "/r", "/h"), "/r/deformable_gf_cost_model");
  EXPECT_EQ(cost_model_path(p, nullptr, "/h"), "/h/.ros/deformable_gf_cost_model");
  EXPECT_EQ(cost_model_path(p, nullptr, nullptr), "/tmp/.ros/deformable_gf_cost_model");
  p = read_node_parameters(YAML::Load("cost_model_file: /data/cm"));
  EXPECT_EQ(cost_model_path(p, "/r", "/h"), "/data/cm");
}

TEST(NodeParameters, ToolDescriptionsSayWhatAndWhereFrom) {
  const NodeParameters p = read_node_parameters(YAML::Load(R"(
tools:
  - {name: ball, shape: {type: sphere, radius: 0.01}, frame: ball_link, pose_topic: dev/pose}
  - {name: pt, shape: {type: point}, point_topic: stylus}
  - {name: held, shape: {type: sphere, radius: 0.01}, frame: hand}
)"));
  ASSERT_EQ(p.tools.size(), 3u) << (p.tool_problems.empty() ? "" : p.tool_problems.front());
  EXPECT_EQ(describe(p.tools[0]), "tool 'ball' (1 convex piece(s)), frame 'ball_link', pose from dev/pose");
  EXPECT_EQ(describe(p.tools[1]), "tool 'pt' (point probe), frame 'pt', pose from stylus");  // frame: the name by default
  EXPECT_EQ(describe(p.tools[2]), "tool 'held' (1 convex piece(s)), frame 'hand', pose from tf2");
  EXPECT_TRUE(p.tools[2].from_tf());
}

}  // namespace
}  // namespace deformable_gf
