// gf_bag_to_measurements: a probing session's bag (probe_bag.h; recorded from a robot with
// launch/record_probing.launch, or written by gf_synthetic_probe_bag) -> the probe
// measurement file gf_estimate reads. Each cloud on the cloud topic is paired with the
// wrench closest in time (consecutive clouds sharing it, e.g. of several cameras, are one
// press), the probe's pose on tf at the cloud's stamp
// names the pressed vertex, and the points go into the object frame through tf (the
// registered rest pose: the bag's transform, one given here, or ICP of a cloud at rest
// on the mesh).
#include <geometry_msgs/WrenchStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>
#include <tf2/exceptions.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>
#include <map>

#include "cli_args.h"
#include "icp_registration.h"
#include "probe_bag.h"
#include "synthetic_args.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/mesh/mesh_io.h"
#include "deformable_gf/measured/probe_measurements.h"
#include "deformable_gf/measured/probe_plan.h"

using namespace deformable_gf;

namespace {

const char* kUsage = R"(usage: gf_bag_to_measurements --bag FILE --model FILE --output FILE [options]
  --bag FILE            the recorded session
  --model FILE          GF model (or --mesh FILE [--scale S]): the rest mesh and its vertex ids
  --mesh FILE           rest mesh instead of a model
  --scale S             multiply --mesh coordinates by S to get metres (default 1)
  --plan FILE           probe plan: the pressed vertex is the planned one closest to the probe tip
                        (default: any vertex); a cloud whose tip is not within half the spacing
                        of the candidates from one of them is skipped
  --output FILE         probe measurements (docs/file_format.md "Probe measurements")
Topics and frames
  --wrench-topic T      geometry_msgs/WrenchStamped of the probe (default /probe/wrench)
  --cloud-topic T       sensor_msgs/PointCloud2 of the surface (default /camera/depth/points)
  --world-frame F       (default world)     --object-frame F   the rest mesh's frame (default deformable_object)
  --probe-frame F       the probe tip, z along its motion (default probe)
  --max-dt S            largest time between a cloud and its wrench (default 0.05)
  --min-force N         clouds whose wrench is weaker are not presses and are skipped (default 0.01)
  --stride K            keep every K-th point of each cloud (default 1: all)
Registration of the rest pose (world -> object); default: the bag's transform
  --object-pose x,y,z,roll,pitch,yaw   this pose instead
  --icp                 refine it by point-to-plane ICP (Open3D) on the mesh of the first cloud
                        at rest (wrench below --min-force; else the first cloud)
  --icp-max-distance M  ICP correspondence distance (default: 5% of the mesh's diagonal)
)";

struct Wrench {
  double t;
  std::string frame;
  Eigen::Vector3d f;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    auto args = cli::parse(argc, argv, {"--help", "--icp"},
                           {"--bag", "--model", "--mesh", "--scale", "--plan", "--output", "--wrench-topic",
                            "--cloud-topic", "--world-frame", "--object-frame", "--probe-frame", "--max-dt",
                            "--min-force", "--object-pose", "--icp-max-distance", "--stride"});
    if (args.count("--help") || argc == 1) {
      std::cout << kUsage;
      return args.count("--help") ? 0 : 2;
    }
    if (!args.positional.empty()) throw std::invalid_argument("unexpected argument '" + args.positional[0] + "'");
    for (const char* k : {"--bag", "--output"})
      if (!args.count(k)) throw std::invalid_argument(std::string(k) + " FILE is required");
    if (args.count("--model") == args.count("--mesh")) throw std::invalid_argument("give exactly one of --model FILE or --mesh FILE");
    auto opt = [&](const char* k, const std::string& d) { return args.count(k) ? args[k] : d; };
    const std::string input = opt("--model", opt("--mesh", ""));
    cli::check_output(args["--output"], {args["--bag"], input, opt("--plan", "")}, false);
    const std::string wrench_topic = opt("--wrench-topic", probe_bag::kWrenchTopic),
                      cloud_topic = opt("--cloud-topic", probe_bag::kCloudTopic),
                      world = opt("--world-frame", probe_bag::kWorldFrame),
                      object = opt("--object-frame", probe_bag::kObjectFrame),
                      probe = opt("--probe-frame", probe_bag::kProbeFrame);
    const double max_dt = args.count("--max-dt") ? cli::to_double("--max-dt", args["--max-dt"]) : 0.05;
    const double min_force = args.count("--min-force") ? cli::to_double("--min-force", args["--min-force"]) : 0.01;
    if (!(max_dt > 0)) throw std::invalid_argument("--max-dt must be positive");
    const int stride = args.count("--stride") ? cli::to_int("--stride", args["--stride"]) : 1;
    if (stride < 1) throw std::invalid_argument("--stride must be >= 1");

    TriangleMesh mesh_m;
    if (args.count("--model")) {
      const GFModel model = load_model(args["--model"]);
      mesh_m = model.mesh;
      mesh_m.vertices *= model.length_scale_m;
    } else {
      const double scale = args.count("--scale") ? cli::to_double("--scale", args["--scale"]) : 1.0;
      if (!(scale > 0)) throw std::invalid_argument("--scale must be positive");
      mesh_m = read_mesh(args["--mesh"], scale);
    }
    std::vector<int> candidates;
    if (args.count("--plan")) {
      const ProbePlan plan = read_probe_plan(args["--plan"]);
      if (plan.num_vertices != mesh_m.num_vertices())
        throw std::invalid_argument("the plan is for a mesh of " + std::to_string(plan.num_vertices) + " vertices, the mesh has " +
                                    std::to_string(mesh_m.num_vertices()));
      for (const ProbeTarget& t : plan.probes) candidates.push_back(t.vertex);
    } else {
      for (int v = 0; v < mesh_m.num_vertices(); ++v) candidates.push_back(v);
    }

    // Two passes over the bag: tf and wrenches first (small), then the clouds one at a
    // time (a depth camera's clouds do not all fit in memory).
    rosbag::Bag bag(args["--bag"], rosbag::bagmode::Read);
    std::vector<std::pair<geometry_msgs::TransformStamped, bool>> transforms;  // (transform, static)
    std::vector<Wrench> wrenches;
    for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery({"/tf", "/tf_static", wrench_topic}))) {
      if (m.getTopic() == wrench_topic) {
        const auto w = m.instantiate<geometry_msgs::WrenchStamped>();
        if (!w) throw std::invalid_argument("topic " + wrench_topic + " is not geometry_msgs/WrenchStamped");
        wrenches.push_back({w->header.stamp.toSec(), w->header.frame_id,
                            {w->wrench.force.x, w->wrench.force.y, w->wrench.force.z}});
      } else {
        const auto msg = m.instantiate<tf2_msgs::TFMessage>();
        if (!msg) throw std::invalid_argument("topic " + m.getTopic() + " is not tf2_msgs/TFMessage");
        for (const auto& t : msg->transforms) transforms.emplace_back(t, m.getTopic() == "/tf_static");
      }
    }
    rosbag::View clouds(bag, rosbag::TopicQuery(cloud_topic));
    auto cloud = [&](const rosbag::MessageInstance& m) {
      const auto c = m.instantiate<sensor_msgs::PointCloud2>();
      if (!c) throw std::invalid_argument("topic " + cloud_topic + " is not sensor_msgs/PointCloud2");
      return c;
    };
    if (clouds.size() == 0) throw std::invalid_argument("no PointCloud2 on " + cloud_topic + " in " + args["--bag"]);
    if (wrenches.empty()) throw std::invalid_argument("no WrenchStamped on " + wrench_topic + " in " + args["--bag"]);
    std::sort(wrenches.begin(), wrenches.end(), [](const Wrench& a, const Wrench& b) { return a.t < b.t; });
    // tf keeps what lies within its cache time of the latest stamp: all of the session.
    double t_lo = 0, t_hi = 0;
    for (size_t k = 0; k < transforms.size(); ++k) {
      const double t = transforms[k].first.header.stamp.toSec();
      t_lo = k ? std::min(t_lo, t) : t;
      t_hi = k ? std::max(t_hi, t) : t;
    }
    tf2::BufferCore tf(ros::Duration(t_hi - t_lo + 10.0));
    for (const auto& [t, is_static] : transforms) tf.setTransform(t, "bag", is_static);

    // The wrench closest in time to t, within max_dt, or null.
    auto closest_wrench = [&](double t) -> const Wrench* {
      const auto after = std::lower_bound(wrenches.begin(), wrenches.end(), t,
                                          [](const Wrench& w, double x) { return w.t < x; });
      const Wrench* best = nullptr;
      if (after != wrenches.end()) best = &*after;
      if (after != wrenches.begin() && (!best || t - std::prev(after)->t < best->t - t)) best = &*std::prev(after);
      return best && std::abs(best->t - t) <= max_dt ? best : nullptr;
    };
    // The registered rest pose, once: world -> object.
    auto lookup = [&](const std::string& target, const std::string& source, const ros::Time& t) {
      try {
        return probe_bag::to_isometry(tf.lookupTransform(target, source, t).transform);
      } catch (const tf2::TransformException& e) {
        throw std::invalid_argument("no transform " + target + " <- " + source + " at t = " + std::to_string(t.toSec()) +
                                    " s in the bag: " + e.what());
      }
    };
    const ros::Time first = cloud(*clouds.begin())->header.stamp;
    Eigen::Isometry3d object_in_world = args.count("--object-pose") ? cli::to_pose("--object-pose", args["--object-pose"])
                                                                     : lookup(world, object, first);
    if (args.count("--icp")) {
      // The first cloud at rest (its wrench below --min-force), else the first one.
      sensor_msgs::PointCloud2::ConstPtr ref;
      for (const rosbag::MessageInstance& m : clouds) {
        const auto c = cloud(m);
        const Wrench* w = closest_wrench(c->header.stamp.toSec());
        if (w && w->f.norm() < min_force) {
          ref = c;
          break;
        }
      }
      if (!ref) {
        std::printf("gf_bag_to_measurements: no cloud at rest in the bag: ICP registers on a pressed surface\n");
        ref = cloud(*clouds.begin());
      }
      Eigen::Matrix3Xd pts;
      std::vector<int> ids;
      probe_bag::read_cloud(*ref, pts, ids);
      const Eigen::Matrix3Xd in_world = lookup(world, ref->header.frame_id, ref->header.stamp) * pts;
      const double diag = (mesh_m.vertices.rowwise().maxCoeff() - mesh_m.vertices.rowwise().minCoeff()).norm();
      const double d = args.count("--icp-max-distance") ? cli::to_double("--icp-max-distance", args["--icp-max-distance"]) : 0.05 * diag;
      const IcpResult r = register_on_mesh(in_world, mesh_m, object_in_world, d);
      std::printf("gf_bag_to_measurements: ICP moved the rest pose by %.3g m, %.3g rad (fitness %.3f, rms to the mesh samples %.3g m)\n",
                  (r.object_in_world.translation() - object_in_world.translation()).norm(),
                  Eigen::AngleAxisd(r.object_in_world.linear() * object_in_world.linear().transpose()).angle(), r.fitness,
                  r.inlier_rms_m);
      object_in_world = r.object_in_world;
    }
    const Eigen::Isometry3d world_to_object = object_in_world.inverse();

    // Per candidate, the distance to the nearest other candidate: a press names its vertex
    // only when the tip lies within half of it.
    std::vector<double> spacing(mesh_m.num_vertices(), std::numeric_limits<double>::infinity());
    for (int a : candidates)
      for (int b : candidates)
        if (a != b) spacing[a] = std::min(spacing[a], (mesh_m.vertices.col(a) - mesh_m.vertices.col(b)).norm());

    ProbeMeasurements out;
    int skipped_no_wrench = 0, skipped_weak = 0, skipped_far = 0;
    const Wrench* last = nullptr;  // the wrench of the last press: clouds sharing it are one press
    std::vector<char> recorded;     // its vertices with a disp record
    for (const rosbag::MessageInstance& m : clouds) {
      const auto c = cloud(m);
      const ros::Time t = c->header.stamp;
      const Wrench* best = closest_wrench(t.toSec());
      if (!best) {
        ++skipped_no_wrench;
        continue;
      }
      if (best->f.norm() < min_force) {
        ++skipped_weak;
        continue;
      }
      if (best != last) {  // a new press
        ProbePress p;
        p.id = static_cast<int>(out.presses.size());
        p.force_n = (world_to_object * lookup(world, best->frame, t)).linear() * best->f;
        const Eigen::Vector3d tip = world_to_object * lookup(world, probe, t).translation();
        double bd = std::numeric_limits<double>::infinity();
        for (int v : candidates)
          if ((mesh_m.vertices.col(v) - tip).norm() < bd) bd = (mesh_m.vertices.col(v) - tip).norm(), p.vertex = v;
        if (!(bd < 0.5 * spacing[p.vertex])) {  // the tip is not clearly at one candidate
          ++skipped_far;
          continue;
        }
        p.has_tip = true;  // the tip is on the pressed vertex: its displacement
        p.tip_m = tip;
        out.presses.push_back(std::move(p));
        recorded.assign(mesh_m.num_vertices(), 0);
        last = best;
      }
      ProbePress& p = out.presses.back();
      Eigen::Matrix3Xd pts;
      std::vector<int> ids;
      probe_bag::read_cloud(*c, pts, ids);
      if (stride > 1) {  // every stride-th point
        const Eigen::Index kept = (pts.cols() + stride - 1) / stride;
        Eigen::Matrix3Xd fewer(3, kept);
        std::vector<int> fewer_ids;
        for (Eigen::Index k = 0; k < kept; ++k) {
          fewer.col(k) = pts.col(k * stride);
          if (!ids.empty()) fewer_ids.push_back(ids[k * stride]);
        }
        pts.swap(fewer);
        ids.swap(fewer_ids);
      }
      const Eigen::Matrix3Xd seen = (world_to_object * lookup(world, c->header.frame_id, t)) * pts;
      if (ids.empty()) {
        const Eigen::Index n = p.points_m.cols();
        p.points_m.conservativeResize(3, n + seen.cols());
        p.points_m.rightCols(seen.cols()) = seen;
      } else {  // a vertex seen by several cameras: the first
        for (size_t k = 0; k < ids.size(); ++k) {
          if (ids[k] < 0 || ids[k] >= mesh_m.num_vertices())
            throw std::invalid_argument("cloud at t = " + std::to_string(t.toSec()) + " s: marker vertex " +
                                        std::to_string(ids[k]) + " is outside the mesh");
          if (!recorded[ids[k]]) p.displacements.push_back({ids[k], seen.col(k) - mesh_m.vertices.col(ids[k])});
          recorded[ids[k]] = 1;
        }
      }
    }
    bag.close();
    if (out.presses.empty())
      throw std::invalid_argument("no press found in " + args["--bag"] + " (see --max-dt, --min-force, --plan)");
    write_probe_measurements(out, args["--output"]);
    std::printf("gf_bag_to_measurements: %zu presses from %zu clouds (%d without a wrench within %g s, %d below %g N, "
                "%d with the probe tip not within half the spacing of a %s vertex)\n",
                out.presses.size(), static_cast<size_t>(clouds.size()), skipped_no_wrench, max_dt, skipped_weak, min_force, skipped_far,
                args.count("--plan") ? "planned" : "mesh");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gf_bag_to_measurements: error: %s\n", e.what());
    cli::exit_after_error();
  }
}
