// The ROS side of the pipeline through its tools: a plan as PoseArray, the synthetic robot
// as a bag, the bag converted back. The converted measurements must equal the ROS-free
// synthetic output (same presses, vertices, forces and observations to round-off), with
// the object, two cameras and the registration error all away from the identity.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "../core/tool_run.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/measured/probe_measurements.h"
#include "deformable_gf/measured/probe_plan.h"

using namespace deformable_gf;

namespace {

std::string tmp(const std::string& name) { return "/tmp/dgf_bag_round_trip_" + name; }

// A level-1 plan on the 2-level nodule, computed once.
const std::string& model_and_plan() {
  static const std::string model = [] {
    const std::string m = tmp("model.h5");
    const test::ToolRun pre = test::run(std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --precision float64 --quiet --output " + m);
    EXPECT_EQ(pre.status, 0) << pre.output;
    const test::ToolRun plan = test::run(std::string(DGF_GF_PROBE_PLAN) + " --model " + m + " --level 1 --force 1.5 --output " + tmp("plan.yaml"));
    EXPECT_EQ(plan.status, 0) << plan.output;
    return m;
  }();
  return model;
}

const char* kScene =
    " --directions 3 --shear-modulus 1e5 --object-pose 0.4,-0.1,0.7,0.1,-0.2,0.5 --registration-error 0.002,-0.001,0.0005,0.01,0,-0.02"
    " --camera-position '0.5,-0.35,1.0;0.4,0.3,0.5' --camera-target 0.4,-0.1,0.7 --fov-x 1.2 --fov-y 1.0";

void expect_same(const ProbeMeasurements& a, const ProbeMeasurements& b) {
  ASSERT_EQ(a.presses.size(), b.presses.size());
  for (size_t k = 0; k < a.presses.size(); ++k) {
    const ProbePress &p = a.presses[k], &q = b.presses[k];
    EXPECT_EQ(p.id, q.id);
    EXPECT_EQ(p.vertex, q.vertex) << "press " << k;
    EXPECT_LT((p.force_n - q.force_n).norm(), 1e-12) << "press " << k;
    ASSERT_EQ(p.displacements.size(), q.displacements.size()) << "press " << k;
    for (size_t i = 0; i < p.displacements.size(); ++i) {
      EXPECT_EQ(p.displacements[i].vertex, q.displacements[i].vertex);
      EXPECT_LT((p.displacements[i].u_m - q.displacements[i].u_m).norm(), 1e-12);
    }
    ASSERT_TRUE(p.has_tip && q.has_tip) << "press " << k;  // the probe's pose on tf gives the tip
    EXPECT_LT((p.tip_m - q.tip_m).norm(), 1e-12) << "press " << k;
    ASSERT_EQ(p.points_m.cols(), q.points_m.cols()) << "press " << k;
    if (p.points_m.cols()) {
      EXPECT_LT((p.points_m - q.points_m).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

}  // namespace

TEST(BagRoundTrip, ConvertedBagEqualsTheRosFreeSyntheticOutput) {
  const std::string model = model_and_plan();
  const int n = load_model(model).num_vertices();
  const std::vector<std::pair<std::string, std::string>> kinds{
      {"markers", " --observation markers"}, {"points", " --observation points"}, {"image", " --observation points --image 48x36"}};
  for (const auto& [obs, how] : kinds) {
    const std::string common = " --model " + model + " --plan " + tmp("plan.yaml") + kScene + how;
    const test::ToolRun direct = test::run(std::string(DGF_GF_SYNTHETIC_PROBE) + common + " --output " + tmp(obs + ".txt"));
    ASSERT_EQ(direct.status, 0) << direct.output;
    const test::ToolRun bag = test::run(std::string(DGF_GF_SYNTHETIC_PROBE_BAG) + common + " --output " + tmp(obs + ".bag"));
    ASSERT_EQ(bag.status, 0) << bag.output;
    const test::ToolRun conv = test::run(std::string(DGF_GF_BAG_TO_MEASUREMENTS) + " --bag " + tmp(obs + ".bag") +
                                         " --model " + model + " --plan " + tmp("plan.yaml") + " --output " + tmp(obs + "_bag.txt"));
    ASSERT_EQ(conv.status, 0) << conv.output;
    const ProbeMeasurements a = read_probe_measurements(tmp(obs + ".txt"), n);
    const ProbeMeasurements b = read_probe_measurements(tmp(obs + "_bag.txt"), n);
    ASSERT_FALSE(a.presses.empty());
    if (obs == "markers") EXPECT_FALSE(a.presses[0].displacements.empty());
    else EXPECT_GT(a.presses[0].points_m.cols(), 0);
    expect_same(a, b);
  }
  // Association by time: clouds 20 ms after their wrench still pair with it (--max-dt
  // 0.05 s), and give the same measurements; 40 ms is refused with --max-dt 0.03.
  const std::string lagged = " --model " + model + " --plan " + tmp("plan.yaml") + kScene + " --observation markers";
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE_BAG) + lagged + " --cloud-lag 0.02 --output " + tmp("lag.bag")).status, 0);
  const test::ToolRun lag = test::run(std::string(DGF_GF_BAG_TO_MEASUREMENTS) + " --bag " + tmp("lag.bag") + " --model " + model +
                                      " --plan " + tmp("plan.yaml") + " --output " + tmp("lag.txt"));
  ASSERT_EQ(lag.status, 0) << lag.output;
  expect_same(read_probe_measurements(tmp("markers.txt"), n), read_probe_measurements(tmp("lag.txt"), n));
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE_BAG) + lagged + " --cloud-lag 0.04 --output " + tmp("lag2.bag")).status, 0);
  const test::ToolRun late = test::run(std::string(DGF_GF_BAG_TO_MEASUREMENTS) + " --bag " + tmp("lag2.bag") + " --model " + model +
                                       " --plan " + tmp("plan.yaml") + " --max-dt 0.03 --output " + tmp("lag2.txt"));
  EXPECT_NE(late.status, 0);
  EXPECT_NE(late.output.find("no press found"), std::string::npos) << late.output;

  // --stride 3 keeps every third point of each cloud (one camera here).
  const std::string one = " --model " + model + " --plan " + tmp("plan.yaml") + " --shear-modulus 1e5 --observation points";
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE) + one + " --output " + tmp("one.txt")).status, 0);
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE_BAG) + one + " --output " + tmp("one.bag")).status, 0);
  const test::ToolRun thin = test::run(std::string(DGF_GF_BAG_TO_MEASUREMENTS) + " --bag " + tmp("one.bag") + " --model " +
                                       model + " --plan " + tmp("plan.yaml") + " --stride 3 --output " + tmp("thin.txt"));
  ASSERT_EQ(thin.status, 0) << thin.output;
  const ProbeMeasurements all = read_probe_measurements(tmp("one.txt"), n), few = read_probe_measurements(tmp("thin.txt"), n);
  ASSERT_EQ(all.presses.size(), few.presses.size());
  for (size_t k = 0; k < all.presses.size(); ++k) {
    const Eigen::Matrix3Xd& p = all.presses[k].points_m;
    ASSERT_EQ(few.presses[k].points_m.cols(), (p.cols() + 2) / 3);
    for (Eigen::Index i = 0; i < few.presses[k].points_m.cols(); ++i)
      EXPECT_LT((few.presses[k].points_m.col(i) - p.col(3 * i)).norm(), 1e-12);
  }
}

// ICP on the mesh undoes a registration error of a few millimetres and degrees, with depth
// noise: the converted points land where the exactly registered robot would have seen them
// (both sessions draw the same noise).
TEST(BagRoundTrip, IcpRecoversTheRestPose) {
  const std::string model = model_and_plan();
  const int n = load_model(model).num_vertices();
  const std::string scene = " --model " + model + " --plan " + tmp("plan.yaml") +
                            " --shear-modulus 1e5 --object-pose 0.4,-0.1,0.7,0,0,0 --camera-position 0.45,-0.3,1.0 --camera-target 0.4,-0.1,0.7"
                            " --observation points --depth-noise 0.0002";
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE) + scene + " --output " + tmp("truth.txt")).status, 0);
  ASSERT_EQ(test::run(std::string(DGF_GF_SYNTHETIC_PROBE_BAG) + scene + " --registration-error 0.004,-0.003,0.002,0.03,-0.02,0.04 --output " +
                      tmp("off.bag")).status, 0);
  const test::ToolRun conv = test::run(std::string(DGF_GF_BAG_TO_MEASUREMENTS) + " --bag " + tmp("off.bag") + " --model " + model +
                                       " --plan " + tmp("plan.yaml") + " --icp --output " + tmp("icp.txt"));
  ASSERT_EQ(conv.status, 0) << conv.output;
  const ProbeMeasurements truth = read_probe_measurements(tmp("truth.txt"), n);
  const ProbeMeasurements icp = read_probe_measurements(tmp("icp.txt"), n);
  ASSERT_EQ(truth.presses.size(), icp.presses.size());
  double worst = 0;
  for (size_t k = 0; k < truth.presses.size(); ++k) {
    ASSERT_EQ(truth.presses[k].points_m.cols(), icp.presses[k].points_m.cols());
    worst = std::max(worst, (truth.presses[k].points_m - icp.presses[k].points_m).colwise().norm().maxCoeff());
  }
  EXPECT_LT(worst, 0.5e-3) << "the registration error was 5.4 mm and 0.054 rad";
}

TEST(BagRoundTrip, PlanAsPoseArray) {
  model_and_plan();
  const test::ToolRun r = test::run(std::string(DGF_GF_PROBE_POSES) + " " + tmp("plan.yaml") + " --yaml " + tmp("poses.yaml") +
                                    " --bag " + tmp("poses.bag") + " --frame nodule");
  ASSERT_EQ(r.status, 0) << r.output;
  const ProbePlan plan = read_probe_plan(tmp("plan.yaml"));
  const YAML::Node y = YAML::LoadFile(tmp("poses.yaml"));
  EXPECT_EQ(y["header"]["frame_id"].as<std::string>(), "nodule");
  ASSERT_EQ(y["poses"].size(), plan.probes.size());
  for (size_t k = 0; k < plan.probes.size(); ++k) {
    const YAML::Node p = y["poses"][k];
    const Eigen::Vector3d x(p["position"]["x"].as<double>(), p["position"]["y"].as<double>(), p["position"]["z"].as<double>());
    const Eigen::Quaterniond q(p["orientation"]["w"].as<double>(), p["orientation"]["x"].as<double>(),
                               p["orientation"]["y"].as<double>(), p["orientation"]["z"].as<double>());
    EXPECT_EQ(x, plan.probes[k].position_m);
    EXPECT_LT((q * Eigen::Vector3d::UnitZ() - plan.probes[k].approach).norm(), 1e-12);
  }
  const test::ToolRun bad = test::run(std::string(DGF_GF_PROBE_POSES) + " " + tmp("plan.yaml"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--bag FILE and/or --yaml FILE"), std::string::npos) << bad.output;
}

TEST(BagRoundTrip, ConverterRefusesBadInput) {
  const std::string model = model_and_plan();
  const std::string conv = std::string(DGF_GF_BAG_TO_MEASUREMENTS);
  test::ToolRun r = test::run(conv + " --bag /nonexistent.bag --model " + model + " --output " + tmp("x.txt"));
  EXPECT_NE(r.status, 0);
  r = test::run(conv + " --bag " + tmp("markers.bag") + " --model " + model + " --cloud-topic /nothing --output " + tmp("x.txt"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no PointCloud2 on /nothing"), std::string::npos) << r.output;
  r = test::run(conv + " --bag " + tmp("markers.bag") + " --model " + model + " --probe-frame tool --output " + tmp("x.txt"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no transform"), std::string::npos) << r.output;
  r = test::run(conv + " --bag " + tmp("markers.bag") + " --model " + model + " --output " + model);
  EXPECT_NE(r.status, 0);
  // A rest pose half a metre off: no probe tip is near a planned vertex, so no cloud is a press.
  r = test::run(conv + " --bag " + tmp("markers.bag") + " --model " + model + " --plan " + tmp("plan.yaml") +
                " --object-pose 0.9,-0.1,0.7,0.1,-0.2,0.5 --output " + tmp("x.txt"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("no press found"), std::string::npos) << r.output;
}
