// gf_probe_poses: a probe plan (gf_probe_plan) as a geometry_msgs/PoseArray for a robot
// program, in a bag and/or as the message's YAML (what `rostopic pub -f` reads). Each pose
// is a planned press: the rest vertex, the probe's z axis along the approach.
#include <geometry_msgs/PoseArray.h>
#include <rosbag/bag.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <iostream>

#include "cli_args.h"
#include "probe_bag.h"
#include "deformable_gf/measured/probe_plan.h"

using namespace deformable_gf;

namespace {

const char* kUsage = R"(usage: gf_probe_poses PLAN.yaml (--bag FILE | --yaml FILE)... [options]
  --bag FILE            write the PoseArray into a bag (one message on --topic)
  --yaml FILE           write the PoseArray message as YAML
  --frame F             frame of the poses: the object's rest frame (default deformable_object)
  --topic T             topic in the bag (default /probe_plan)
)";

geometry_msgs::PoseArray poses(const ProbePlan& plan, const std::string& frame) {
  geometry_msgs::PoseArray a;
  a.header.frame_id = frame;
  for (const ProbeTarget& t : plan.probes) {
    const Eigen::Quaterniond q = approach_orientation(t.approach);
    geometry_msgs::Pose p;
    p.position.x = t.position_m.x();
    p.position.y = t.position_m.y();
    p.position.z = t.position_m.z();
    p.orientation.x = q.x();
    p.orientation.y = q.y();
    p.orientation.z = q.z();
    p.orientation.w = q.w();
    a.poses.push_back(p);
  }
  return a;
}

std::string yaml(const geometry_msgs::PoseArray& a) {
  YAML::Emitter y;
  y.SetDoublePrecision(17);
  y << YAML::BeginMap << YAML::Key << "header" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "seq" << YAML::Value << 0 << YAML::Key << "stamp" << YAML::Value << YAML::Flow << YAML::BeginMap
    << YAML::Key << "secs" << YAML::Value << 0 << YAML::Key << "nsecs" << YAML::Value << 0 << YAML::EndMap;
  y << YAML::Key << "frame_id" << YAML::Value << a.header.frame_id << YAML::EndMap;
  y << YAML::Key << "poses" << YAML::Value << YAML::BeginSeq;
  for (const auto& p : a.poses) {
    y << YAML::BeginMap << YAML::Key << "position" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x"
      << YAML::Value << p.position.x << YAML::Key << "y" << YAML::Value << p.position.y << YAML::Key << "z" << YAML::Value
      << p.position.z << YAML::EndMap;
    y << YAML::Key << "orientation" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value
      << p.orientation.x << YAML::Key << "y" << YAML::Value << p.orientation.y << YAML::Key << "z" << YAML::Value
      << p.orientation.z << YAML::Key << "w" << YAML::Value << p.orientation.w << YAML::EndMap << YAML::EndMap;
  }
  y << YAML::EndSeq << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  try {
    auto args = cli::parse(argc, argv, {"--help"}, {"--bag", "--yaml", "--frame", "--topic"});
    if (args.count("--help") || argc == 1) {
      std::cout << kUsage;
      return args.count("--help") ? 0 : 2;
    }
    if (args.positional.size() != 1) throw std::invalid_argument("give exactly one plan file");
    if (!args.count("--bag") && !args.count("--yaml")) throw std::invalid_argument("give --bag FILE and/or --yaml FILE");
    const std::string plan_file = args.positional[0];
    for (const char* k : {"--bag", "--yaml"})
      if (args.count(k)) cli::check_output(args[k], {plan_file}, false);
    if (args.count("--bag") && args.count("--yaml") && args["--bag"] == args["--yaml"])
      throw std::invalid_argument("--bag and --yaml name the same file");
    const ProbePlan plan = read_probe_plan(plan_file);
    const geometry_msgs::PoseArray a = poses(plan, args.count("--frame") ? args["--frame"] : probe_bag::kObjectFrame);
    if (args.count("--yaml"))
      write_atomically(args["--yaml"], [&](const std::string& tmp) {
        std::ofstream out(tmp);
        out << yaml(a);
        if (!out) throw std::runtime_error("cannot write " + tmp);
      });
    if (args.count("--bag"))
      write_atomically(args["--bag"], [&](const std::string& tmp) {
        rosbag::Bag bag(tmp, rosbag::bagmode::Write);
        bag.write(args.count("--topic") ? args["--topic"] : "/probe_plan", ros::Time(1.0), a);
        bag.close();
      });
    std::printf("gf_probe_poses: %zu poses\n", a.poses.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_probe_poses: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
