// The layers of docs/architecture.md form a line: a file in one folder includes only its
// own folder and the folders declared below it, and only the folders declared `ros` may
// include ROS headers. The declaration is read from the document itself, so the document
// and the code cannot drift apart.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <unistd.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Layer {
  std::string folder;
  bool ros = false;
};

// The fenced block ```layers of architecture.md: one folder per line, lowest first, each
// "<folder> <ros-free|ros> <what it holds>".
std::vector<Layer> declared_layers(const std::string& markdown) {
  std::istringstream in(markdown);
  std::string line;
  bool inside = false, found = false;
  std::vector<Layer> layers;
  while (std::getline(in, line)) {
    if (!inside) {
      if (line.rfind("```layers", 0) == 0) inside = found = true;
      continue;
    }
    if (line.rfind("```", 0) == 0) break;
    std::istringstream words(line);
    Layer l;
    std::string kind;
    if (!(words >> l.folder)) continue;
    if (!(words >> kind) || (kind != "ros" && kind != "ros-free"))
      throw std::runtime_error("layers block: line '" + line + "' needs 'ros' or 'ros-free' after the folder");
    l.ros = kind == "ros";
    layers.push_back(l);
  }
  if (!found || layers.empty()) throw std::runtime_error("no ```layers block found");
  return layers;
}

bool is_ros_header(const std::string& path) {
  static const std::regex ros(
      R"(^(ros|rosbag|roscpp|rospack|tf|tf2_[a-z_]+|nodelet|pluginlib|actionlib|dynamic_reconfigure|urdf|)"
      R"(image_transport|message_filters|rostest|[a-z0-9_]+_msgs|[a-z0-9_]+_srvs)/)");
  static const std::regex own_message(R"(^deformable_gf/[A-Z][A-Za-z]*\.h$)");  // generated messages/services
  return std::regex_search(path, ros) || std::regex_match(path, own_message);
}

// Every file of include/deformable_gf/<folder> and src/<folder> against the declared line.
std::vector<std::string> layering_violations(const fs::path& repo, const std::vector<Layer>& layers) {
  std::map<std::string, int> rank;
  std::map<std::string, bool> ros;
  for (size_t i = 0; i < layers.size(); ++i) {
    rank[layers[i].folder] = static_cast<int>(i);
    ros[layers[i].folder] = layers[i].ros;
  }
  static const std::regex include(R"(^\s*#\s*include\s*[<"]([^>"]+)[>"])");
  static const std::regex own_folder(R"(^deformable_gf/([a-z0-9_]+)/)");
  std::vector<std::string> out;
  for (const fs::path& root : {repo / "include" / "deformable_gf", repo / "src"}) {
    if (!fs::is_directory(root)) continue;
    for (const auto& dir : fs::directory_iterator(root)) {
      if (!dir.is_directory()) continue;
      const std::string folder = dir.path().filename().string();
      const std::string where = fs::relative(dir.path(), repo).string();
      if (!rank.count(folder)) {
        out.push_back(where + ": folder not declared in the layers of docs/architecture.md");
        continue;
      }
      for (const auto& f : fs::recursive_directory_iterator(dir.path())) {
        const std::string ext = f.path().extension().string();
        if (!f.is_regular_file() || (ext != ".h" && ext != ".hpp" && ext != ".cpp")) continue;
        std::ifstream in(f.path());
        std::string line;
        for (int no = 1; std::getline(in, line); ++no) {
          std::smatch m;
          if (!std::regex_search(line, m, include)) continue;
          const std::string target = m[1];
          const std::string at = fs::relative(f.path(), repo).string() + ":" + std::to_string(no) + ": ";
          std::smatch g;
          if (target.find("../") != std::string::npos)
            out.push_back(at + "relative include '" + target + "' crosses folders unseen");
          else if (!ros[folder] && is_ros_header(target))
            out.push_back(at + "ROS header '" + target + "' in the ROS-free layer " + folder);
          else if (std::regex_search(target, g, own_folder)) {
            const auto it = rank.find(g[1]);
            if (it == rank.end())
              out.push_back(at + "includes undeclared folder '" + std::string(g[1]) + "'");
            else if (it->second > rank[folder])
              out.push_back(at + folder + " includes " + std::string(g[1]) + ", which is declared above it");
          }
        }
      }
    }
  }
  return out;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_file(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(Layering, IncludesFollowTheDeclaredLine) {
  const fs::path repo = DGF_SOURCE_DIR;
  const auto layers = declared_layers(read_file(repo / "docs" / "architecture.md"));
  const auto bad = layering_violations(repo, layers);
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  EXPECT_TRUE(bad.empty()) << all;
}

// The check itself finds each kind of violation (an upward include, a ROS header in a
// ROS-free folder, a relative include, an undeclared folder) and accepts a clean tree.
TEST(Layering, CheckFindsEachKindOfViolation) {
  const fs::path repo = fs::temp_directory_path() / ("dgf_layering_" + std::to_string(::getpid()));
  fs::remove_all(repo);
  const auto layers = declared_layers("text\n```layers\nlow  ros-free  below\nhigh ros-free  above\nnode ros  adapter\n```\n");
  ASSERT_EQ(layers.size(), 3u);
  write_file(repo / "include/deformable_gf/low/a.h", "#include <vector>\n");
  write_file(repo / "src/high/b.cpp", "#include \"deformable_gf/low/a.h\"\n");
  write_file(repo / "src/node/n.cpp", "#include <ros/ros.h>\n#include <deformable_gf/Msg.h>\n#include \"deformable_gf/high/b.h\"\n");
  EXPECT_TRUE(layering_violations(repo, layers).empty());

  write_file(repo / "src/low/up.cpp", "#include \"deformable_gf/high/b.h\"\n");
  write_file(repo / "src/high/ros.cpp", "#include <geometry_msgs/Pose.h>\n #include \"deformable_gf/Msg.h\"\n");
  write_file(repo / "src/high/rel.cpp", "#include \"../low/private.h\"\n");
  write_file(repo / "src/stray/s.cpp", "\n");
  const auto bad = layering_violations(repo, layers);
  fs::remove_all(repo);
  std::string all;
  for (const auto& b : bad) all += b + "\n";
  ASSERT_EQ(bad.size(), 5u) << all;
  EXPECT_NE(all.find("src/low/up.cpp:1: low includes high"), std::string::npos) << all;
  EXPECT_NE(all.find("src/high/ros.cpp:1: ROS header 'geometry_msgs/Pose.h'"), std::string::npos) << all;
  EXPECT_NE(all.find("src/high/ros.cpp:2: ROS header 'deformable_gf/Msg.h'"), std::string::npos) << all;
  EXPECT_NE(all.find("relative include '../low/private.h'"), std::string::npos) << all;
  EXPECT_NE(all.find("src/stray: folder not declared"), std::string::npos) << all;
  EXPECT_THROW(declared_layers("no block here"), std::runtime_error);
  EXPECT_THROW(declared_layers("```layers\nmesh maybe\n```\n"), std::runtime_error);
}
