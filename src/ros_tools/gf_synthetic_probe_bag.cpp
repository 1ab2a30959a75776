// gf_synthetic_probe_bag: the presses of gf_synthetic_probe (same options, same random
// draws) written as what a probing robot records (probe_bag.h): per press the probe's
// WrenchStamped, its pose on /tf, and each camera's PointCloud2 (frames camera, camera_1,
// ...); the registered rest pose and the cameras as static transforms.
#include <geometry_msgs/WrenchStamped.h>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include <cstdio>
#include <iostream>

#include "cli_args.h"
#include "probe_bag.h"
#include "synthetic_args.h"
#include "deformable_gf/io/model_file.h"

using namespace deformable_gf;

int main(int argc, char** argv) {
  try {
    std::vector<std::string> options = cli::synthetic_options();
    for (const char* o : {"--output", "--wrench-topic", "--cloud-topic", "--cloud-lag"}) options.push_back(o);
    auto args = cli::parse(argc, argv, {"--help"}, options);
    if (args.count("--help") || argc == 1) {
      std::cout << "usage: gf_synthetic_probe_bag --model FILE --plan FILE --output FILE.bag [options]\n\n"
                << cli::kSyntheticUsage
                << "Output\n  --output FILE         the bag\n"
                   "  --wrench-topic T      (default " << probe_bag::kWrenchTopic << ")\n"
                   "  --cloud-topic T       (default " << probe_bag::kCloudTopic << ")\n"
                   "  --cloud-lag S         the clouds are stamped S seconds after the wrench (camera latency;\n"
                   "                        the probe holds its pose on tf meanwhile; default 0)\n";
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    for (const char* k : {"--model", "--plan", "--output"})
      if (!args.count(k)) throw std::invalid_argument(std::string(k) + " FILE is required");
    cli::check_output(args["--output"], {args["--model"], args["--plan"]}, false);
    const std::string wrench_topic = args.count("--wrench-topic") ? args["--wrench-topic"] : probe_bag::kWrenchTopic;
    const std::string cloud_topic = args.count("--cloud-topic") ? args["--cloud-topic"] : probe_bag::kCloudTopic;
    const double lag = args.count("--cloud-lag") ? cli::to_double("--cloud-lag", args["--cloud-lag"]) : 0.0;
    const GFModel model = load_model(args["--model"]);
    const ProbePlan plan = read_probe_plan(args["--plan"]);
    const SyntheticSession s = simulate_probing(model, plan, cli::synthetic_probing_options(args, model));
    if (!(lag >= 0) || !(lag < 0.5 * (s.presses.size() > 1 ? s.presses[1].time_s - s.presses[0].time_s : 1.0)))
      throw std::invalid_argument("--cloud-lag must be >= 0 and below half the press period");

    write_atomically(args["--output"], [&](const std::string& tmp) {
      rosbag::Bag bag(tmp, rosbag::bagmode::Write);
      const double t0 = s.rest_time_s;
      tf2_msgs::TFMessage statics;
      statics.transforms.push_back(probe_bag::to_transform(s.registered_in_world, probe_bag::kWorldFrame, probe_bag::kObjectFrame, t0));
      auto camera_frame = [](size_t c) {
        return c == 0 ? std::string(probe_bag::kCameraFrame) : std::string(probe_bag::kCameraFrame) + "_" + std::to_string(c);
      };
      for (size_t c = 0; c < s.camera_in_world.size(); ++c)
        statics.transforms.push_back(probe_bag::to_transform(s.camera_in_world[c], probe_bag::kWorldFrame, camera_frame(c), t0));
      bag.write("/tf_static", ros::Time(t0), statics);
      // One frame: the probe's pose and wrench (probe frame) and each camera's cloud.
      auto frame = [&](double time, const Eigen::Isometry3d& probe_in_world, const Eigen::Vector3d& force_world,
                       const std::vector<CameraView>& views) {
        const ros::Time t(time);
        tf2_msgs::TFMessage tf;
        tf.transforms.push_back(probe_bag::to_transform(probe_in_world, probe_bag::kWorldFrame, probe_bag::kProbeFrame, time));
        bag.write("/tf", t, tf);
        if (lag > 0) {  // still there when the camera's frame is taken
          tf.transforms[0].header.stamp = ros::Time(time + lag);
          bag.write("/tf", ros::Time(time + lag), tf);
        }
        geometry_msgs::WrenchStamped w;
        w.header.stamp = t;
        w.header.frame_id = probe_bag::kProbeFrame;
        const Eigen::Vector3d f = probe_in_world.linear().transpose() * force_world;
        w.wrench.force.x = f.x();
        w.wrench.force.y = f.y();
        w.wrench.force.z = f.z();
        bag.write(wrench_topic, t, w);
        for (size_t k = 0; k < views.size(); ++k) {  // one topic: the bag keeps their order
          sensor_msgs::PointCloud2 c = probe_bag::make_cloud(
              views[k].points_m, s.observation == Observation::Markers ? views[k].vertex : std::vector<int>{});
          c.header.stamp = ros::Time(time + lag);
          c.header.frame_id = camera_frame(k);
          bag.write(cloud_topic, c.header.stamp, c);
        }
      };
      // At rest before the first press: the probe off the surface, no force.
      if (!s.presses.empty()) {
        Eigen::Isometry3d standoff = s.presses.front().probe_in_world;
        standoff.translate(Eigen::Vector3d(0, 0, -0.05));
        frame(t0, standoff, Eigen::Vector3d::Zero(), s.rest_views);
      }
      for (const SyntheticPress& p : s.presses) frame(p.time_s, p.probe_in_world, p.force_world_n, p.views);
      bag.close();
    });
    std::printf("gf_synthetic_probe_bag: %zu presses written to %s\n", s.presses.size(), args["--output"].c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_synthetic_probe_bag: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
