// rostest of deformable_sim with rigid tools: lifecycle, a tf2-driven tool against the
// core's own contact solve for the same pose, a PoseStamped tool through a tf frame,
// bad poses, every service with its refusals, constraint levels, skipped work.
#include <deformable_gf/ContactState.h>
#include <deformable_gf/GetStiffness.h>
#include <deformable_gf/SetConstraintLevel.h>
#include <deformable_gf/SurfaceTopology.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <shape_msgs/Mesh.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <limits>

#include "deformable_gf/contact/haptic_buffer.h"
#include "deformable_gf/contact/point_probe.h"
#include "deformable_gf/contact/unilateral_contact.h"
#include "deformable_gf/mesh/subdivision_connectivity.h"
#include "deformable_gf/multires/hierarchical_solver.h"
#include "deformable_gf/haptics/surface_point.h"
#include "deformable_gf/haptics/surface_stiffness.h"
#include "deformable_gf/io/model_file.h"
#include "spin_until.h"

using namespace deformable_gf;

namespace {

constexpr double kG = 20000, kProbeRadius = 0.01;

struct Fixture {
  ros::NodeHandle nh;
  std::shared_ptr<const GFModel> model = std::make_shared<const GFModel>(load_model(DGF_DEFAULT_MODEL));
  double L = model->length_scale_m;
  double z_top = L * model->mesh.vertices.row(2).maxCoeff();
  ContactState state;
  int states = 0;
  geometry_msgs::WrenchStamped probe_wrench;
  int probe_wrenches = 0;
  diagnostic_msgs::DiagnosticStatus diag;
  int diags = 0;
  SurfaceTopology topology;
  shape_msgs::Mesh mesh;
  int topologies = 0, meshes = 0;
  ros::Subscriber s1 = nh.subscribe<ContactState>("deformable_sim/contact_state", 100,
                                                   [this](const ContactState::ConstPtr& m) { state = *m; ++states; });
  ros::Subscriber s2 = nh.subscribe<geometry_msgs::WrenchStamped>(
      "deformable_sim/probe/wrench", 10, [this](const geometry_msgs::WrenchStamped::ConstPtr& m) {
        probe_wrench = *m;
        ++probe_wrenches;
      });
  ros::Subscriber s3 = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& m) {
        for (const auto& s : m->status)
          if (s.name.find("deformable_sim") != std::string::npos) {
            diag = s;
            ++diags;
          }
      });
  ros::Subscriber s4 = nh.subscribe<SurfaceTopology>("deformable_sim/surface_topology", 1,
                                                      [this](const SurfaceTopology::ConstPtr& m) { topology = *m; ++topologies; });
  ros::Subscriber s5 = nh.subscribe<shape_msgs::Mesh>("deformable_sim/mesh", 1,
                                                       [this](const shape_msgs::Mesh::ConstPtr& m) { mesh = *m; ++meshes; });
  tf2_ros::TransformBroadcaster tf;
  tf2_ros::StaticTransformBroadcaster static_tf;
  ros::Publisher phantom = nh.advertise<geometry_msgs::PoseStamped>("phantom/pose", 10);

  template <class Pred>
  bool spin_until(Pred pred, double seconds) {
    return test::spin_until(pred, seconds);
  }
  // Broadcasts the probe frame at `p` until the node has answered with a contact state
  // computed after `after` states and with `pred` true.
  template <class Pred>
  bool press_tf(const Eigen::Vector3d& p, Pred pred, double seconds = 20) {
    const int start = states;
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::ok() && ros::WallTime::now() < end) {
      geometry_msgs::TransformStamped T;
      T.header.stamp = ros::Time::now();
      T.header.frame_id = "deformable_object";
      T.child_frame_id = "probe_tip";
      T.transform.translation.x = p.x();
      T.transform.translation.y = p.y();
      T.transform.translation.z = p.z();
      T.transform.rotation.w = 1;
      tf.sendTransform(T);
      spin_until([&] { return states > start + 3 && pred(); }, 0.05);
      if (states > start + 3 && pred()) return true;
    }
    return false;
  }
  double diag_value(const std::string& key) {
    for (const auto& kv : diag.values)
      if (kv.key == key) return std::stod(kv.value);
    ADD_FAILURE() << "no diagnostic '" << key << "'";
    return std::numeric_limits<double>::quiet_NaN();
  }
};

Fixture* F = nullptr;

ContactResult core_contact(const Eigen::Isometry3d& pose, CapacitanceSolver& cma, const std::vector<char>& allowed = {}) {
  RigidTool ball = RigidTool::sphere(kProbeRadius);
  ball.set_pose(pose);
  ContactOptions opt;  // the node's defaults
  opt.allowed = allowed;
  return solve_unilateral_contact(cma, {ball}, opt);
}

}  // namespace

TEST(Tools, LifecycleLatchedTopologyAndMesh) {
  ASSERT_TRUE(ros::service::waitForService("deformable_sim/reset", ros::Duration(60)));
  for (const char* s : {"deformable_sim/load_model", "deformable_sim/set_constraint_level", "deformable_sim/get_stiffness"})
    EXPECT_TRUE(ros::service::waitForService(s, ros::Duration(5))) << s;
  ASSERT_TRUE(F->spin_until([] { return F->topologies > 0 && F->meshes > 0; }, 20));
  EXPECT_EQ(F->topology.vertex_count, static_cast<uint32_t>(F->model->num_vertices()));
  EXPECT_EQ(F->mesh.vertices.size(), static_cast<size_t>(F->model->num_vertices()));
  EXPECT_EQ(F->mesh.triangles.size(), static_cast<size_t>(F->model->mesh.num_faces()));
}

TEST(Tools, TfDrivenToolGivesTheCoreWrench) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << 0.002, -0.001, F->z_top + kProbeRadius - 0.002;
  ASSERT_TRUE(F->press_tf(pose.translation(), [] { return !F->state.vertex_ids.empty(); }))
      << "no contact state with active vertices";
  CapacitanceSolver cma(F->model, kG);
  const ContactResult core = core_contact(pose, cma);
  ASSERT_FALSE(core.vertices.empty());
  const ContactState& s = F->state;
  ASSERT_EQ(s.tool_names.size(), 3u);
  EXPECT_EQ(s.tool_names[0], "probe");
  std::vector<uint32_t> core_ids(core.vertices.begin(), core.vertices.end()), node_ids = s.vertex_ids;
  std::sort(core_ids.begin(), core_ids.end());
  std::sort(node_ids.begin(), node_ids.end());
  EXPECT_EQ(core_ids, node_ids);
  const geometry_msgs::Wrench& w = s.tool_wrenches[0];
  const Eigen::Vector3d f(w.force.x, w.force.y, w.force.z), t(w.torque.x, w.torque.y, w.torque.z);
  EXPECT_LT((f - core.tool_force[0]).norm(), 1e-9 * core.tool_force[0].norm()) << f.transpose();
  EXPECT_LT((t - core.tool_torque[0]).norm(), 1e-9 * core.tool_force[0].norm() * kProbeRadius);
  // the haptic loop renders the same wrench at the same pose (local buffer model, exact there)
  const int n0 = F->probe_wrenches;
  ASSERT_TRUE(F->spin_until([&] { return F->probe_wrenches > n0 + 5; }, 5));
  const auto& hw = F->probe_wrench.wrench;
  EXPECT_EQ(F->probe_wrench.header.frame_id, "probe_tip");
  EXPECT_LT((Eigen::Vector3d(hw.force.x, hw.force.y, hw.force.z) - core.tool_force[0]).norm(),
            1e-9 * core.tool_force[0].norm());
  // the stiffness the contact state carries is the core's
  const HapticBuffer b = make_haptic_buffer(cma, core, {RigidTool::sphere(kProbeRadius)});
  ASSERT_EQ(s.tool_stiffness.size(), 81u);  // 3 tools: 9 x 9
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.tool_stiffness[9 * r + c], b.K[0](r, c), 1e-9 * b.K[0].norm());
  ASSERT_EQ(s.contact_stiffness.size(), 3 * s.stiffness_cols);
  EXPECT_EQ(s.stiffness_cols, core.vertices.size());  // frictionless: one normal per vertex
}

TEST(Tools, SupportWrenchBalancesTheContact) {
  ros::NodeHandle nh;
  geometry_msgs::WrenchStamped sw;
  int n = 0;
  ros::Subscriber sub = nh.subscribe<geometry_msgs::WrenchStamped>(
      "deformable_sim/support_wrench", 10, [&](const geometry_msgs::WrenchStamped::ConstPtr& m) { sw = *m; ++n; });
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << -0.001, 0.002, F->z_top + kProbeRadius - 0.0025;
  ASSERT_TRUE(F->press_tf(pose.translation(), [&] { return n > 2; }));
  CapacitanceSolver cma(F->model, kG);
  const ContactResult core = core_contact(pose, cma);
  // no gravity: what the support's sensor reads is the force the tool puts on the object
  const Eigen::Vector3d Fs(sw.wrench.force.x, sw.wrench.force.y, sw.wrench.force.z);
  EXPECT_LT((Fs - core.solution.force).norm(), 1e-6 * core.solution.force.norm()) << Fs.transpose();
}

TEST(Tools, PoseTopicToolThroughATfFrameAndBadPoses) {
  // the device base is 10 cm above the object; the stylus tip is posed in that frame
  geometry_msgs::TransformStamped base;
  base.header.stamp = ros::Time::now();
  base.header.frame_id = "deformable_object";
  base.child_frame_id = "phantom_base";
  base.transform.translation.z = 0.1;
  base.transform.rotation.w = 1;
  F->static_tf.sendTransform(base);
  // probe tf tool out of the way first
  ASSERT_TRUE(F->press_tf(Eigen::Vector3d(0, 0, 1.0), [] { return true; }));
  auto stylus_vertices = [] {
    size_t k = 0;
    for (uint32_t t : F->state.vertex_tool) k += t == 1;
    return k;
  };
  geometry_msgs::PoseStamped p;
  p.header.frame_id = "phantom_base";
  p.pose.orientation.w = 1;
  p.pose.position.z = F->z_top + 0.008 - 0.002 - 0.1;  // URDF tip radius 8 mm, 2 mm deep
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(20);
  while (ros::WallTime::now() < end && stylus_vertices() == 0) {
    p.header.stamp = ros::Time::now();
    F->phantom.publish(p);
    F->spin_until([] { return false; }, 0.05);
  }
  ASSERT_GT(stylus_vertices(), 0u);
  const double fz = F->state.tool_wrenches[1].force.z;
  EXPECT_GT(fz, 0.0);  // the object pushes the stylus up
  // NaN pose: ignored, the node keeps its last good state and keeps answering
  geometry_msgs::PoseStamped bad = p;
  bad.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    bad.header.stamp = ros::Time::now();
    F->phantom.publish(bad);
    F->spin_until([] { return false; }, 0.05);
  }
  const int before = F->states;
  F->spin_until([] { return false; }, 0.3);
  EXPECT_EQ(F->states, before) << "a NaN pose changed the state";
  EXPECT_NEAR(F->state.tool_wrenches[1].force.z, fz, 1e-12);
  // a pose in an unknown frame: ignored as well
  bad = p;
  bad.header.frame_id = "no_such_frame";
  bad.pose.position.z -= 0.001;
  F->phantom.publish(bad);
  F->spin_until([] { return false; }, 0.3);
  EXPECT_EQ(F->states, before);
  // lift the stylus off again
  p.pose.position.z = 0.5;
  p.header.stamp = ros::Time::now();
  F->phantom.publish(p);
  ASSERT_TRUE(F->spin_until([&] { return stylus_vertices() == 0; }, 10));
}

TEST(Tools, PointProbeFromAPointStampedEqualsTheCoreGodObject) {
  ros::Publisher pub = F->nh.advertise<geometry_msgs::PointStamped>("tip/point", 10);
  ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10);
  while (pub.getNumSubscribers() == 0 && ros::WallTime::now() < end) ros::WallDuration(0.01).sleep();
  ASSERT_GT(pub.getNumSubscribers(), 0u);
  auto tip_force = [] { return F->state.tool_wrenches.size() == 3 ? F->state.tool_wrenches[2].force : geometry_msgs::Vector3(); };
  auto send = [&](const Eigen::Vector3d& x, auto pred) {
    const int start = F->states;
    const ros::WallTime stop = ros::WallTime::now() + ros::WallDuration(10);
    while (ros::WallTime::now() < stop) {
      geometry_msgs::PointStamped m;
      m.header.stamp = ros::Time::now();
      m.header.frame_id = "deformable_object";
      m.point.x = x.x();
      m.point.y = x.y();
      m.point.z = x.z();
      pub.publish(m);
      F->spin_until([] { return false; }, 0.05);
      if (F->states > start + 2 && pred()) return true;
    }
    return false;
  };
  const Eigen::Vector3d above(0.001, 0.0005, F->z_top + 0.003), inside(0.001, 0.0005, F->z_top - 0.001);
  ASSERT_TRUE(send(above, [&] { return tip_force().z == 0.0; }));
  ASSERT_TRUE(send(inside, [&] { return tip_force().z != 0.0; }));
  // the same two device positions through the core: ray test from above, god object
  auto stiff = std::make_shared<const SurfaceStiffnessModel>(F->model, kG, 0.005, 5000);
  PointProbe core(stiff, 0.3, 0.2);
  core.update(above);
  const GodObjectState& st = core.update(inside);
  ASSERT_TRUE(st.in_contact);
  const geometry_msgs::Vector3 f = tip_force();
  EXPECT_LT((Eigen::Vector3d(f.x, f.y, f.z) - st.device_force).norm(), 1e-9 * st.device_force.norm())
      << f.x << " " << f.y << " " << f.z << " vs " << st.device_force.transpose();
  EXPECT_GT(f.z, 0.0);  // the surface pushes the tip out
  ASSERT_TRUE(send(above, [&] { return tip_force().z == 0.0; }));  // lifted off: released
}

TEST(Tools, GetStiffnessEqualsTheCoreAndRefusesNaN) {
  ros::ServiceClient c = F->nh.serviceClient<GetStiffness>("deformable_sim/get_stiffness");
  GetStiffness srv;
  srv.request.point.z = F->z_top + 0.01;
  ASSERT_TRUE(c.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  SurfaceStiffnessModel core(F->model, kG, 0.005, 5000);  // the node's defaults
  const SurfacePoint sp = closest_surface_point(F->model->mesh, Eigen::Vector3d(0, 0, srv.request.point.z / F->L));
  const Eigen::Matrix3d K = core.stiffness(sp);
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(srv.response.stiffness[i], K(i / 3, i % 3), 1e-9 * K.norm());
  EXPECT_NEAR(srv.response.surface_point.z, F->z_top, 1e-9);
  srv.request.point.x = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(c.call(srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("NaN"), std::string::npos) << srv.response.message;
}

TEST(Tools, ConstraintLevelSwitchUsesHierarchicalConstraints) {
  ros::ServiceClient c = F->nh.serviceClient<SetConstraintLevel>("deformable_sim/set_constraint_level");
  SetConstraintLevel srv;
  srv.request.level = 99;
  ASSERT_TRUE(c.call(srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("constraint level 99 is above the model's finest level 3"), std::string::npos)
      << srv.response.message;
  const int finest = srv.response.finest_level;
  ASSERT_EQ(finest, 3) << "the default nodule has Loop levels 0..3";
  EXPECT_EQ(srv.response.level, finest);  // unchanged by the refusal
  srv.request.level = -7;
  ASSERT_TRUE(c.call(srv));
  EXPECT_FALSE(srv.response.success);
  EXPECT_NE(srv.response.message.find("levels are 0..3"), std::string::npos) << srv.response.message;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() << 0.0, 0.0, F->z_top + kProbeRadius - 0.006;  // 6 mm deep: coarse vertices touched too
  const Eigen::Vector3d at = pose.translation();
  ASSERT_TRUE(F->press_tf(at, [&] { return F->state.constraint_level == finest && !F->state.vertex_ids.empty(); }));
  const size_t fine = F->state.vertex_ids.size();
  srv.request.level = 2;
  ASSERT_TRUE(c.call(srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.level, 2);
  EXPECT_NE(srv.response.message.find("hierarchical"), std::string::npos) << srv.response.message;
  ASSERT_TRUE(F->press_tf(at, [&] { return F->state.constraint_level == 2; }));
  const size_t coarse = F->state.vertex_ids.size();
  EXPECT_LT(coarse, fine);
  EXPECT_GT(coarse, 0u);
  for (uint32_t v : F->state.vertex_ids) EXPECT_LE(F->model->vertex_level.at(v), 2) << v;
  // the same through the core: hierarchical constraints of level 2 (thesis 3.4-3.6) on the
  // level-2 nodes, i.e. the CMA on the level-2 hierarchical GFs (3.79)
  auto basis = std::make_shared<const HierarchicalBasis>(recover_subdivision_hierarchy(F->model->mesh, 3));
  HierarchicalSolver hs(F->model, basis, kG);
  const ContactResult core = core_contact(pose, hs.solver(2), hs.level_mask(2));
  std::vector<uint32_t> core_ids(core.vertices.begin(), core.vertices.end()), node_ids = F->state.vertex_ids;
  std::sort(core_ids.begin(), core_ids.end());
  std::sort(node_ids.begin(), node_ids.end());
  EXPECT_EQ(core_ids, node_ids);
  const geometry_msgs::Wrench& w = F->state.tool_wrenches[0];
  const Eigen::Vector3d f(w.force.x, w.force.y, w.force.z);
  EXPECT_LT((f - core.tool_force[0]).norm(), 1e-9 * core.tool_force[0].norm()) << f.transpose();
  // ... which is not the old stand-in (point constraints on the same coarse vertices)
  CapacitanceSolver points(F->model, kG);
  const ContactResult standin = core_contact(pose, points, hs.level_mask(2));
  EXPECT_GT((standin.tool_force[0] - core.tool_force[0]).norm(), 0.05 * core.tool_force[0].norm());
  srv.request.level = -1;
  ASSERT_TRUE(c.call(srv));
  EXPECT_EQ(srv.response.level, finest);
}

TEST(Tools, ResetAndSkippedWorkInDiagnostics) {
  ros::ServiceClient c = F->nh.serviceClient<std_srvs::Trigger>("deformable_sim/reset");
  std_srvs::Trigger t;
  ASSERT_TRUE(c.call(t));
  EXPECT_TRUE(t.response.success) << t.response.message;
  // nobody in this test subscribes to the mesh topics: no global deformation is summed
  const int d0 = F->diags;
  ASSERT_TRUE(F->spin_until([&] { return F->diags > d0 + 1; }, 10));
  EXPECT_GT(F->diag_value("skipped: global deformation (no mesh subscriber)"), 0);
  EXPECT_EQ(F->diag_value("global deformations computed"), 0);
  // the rate itself is hztest's check (a timing bound here would be a flaky unit test)
  EXPECT_GT(F->diag_value("haptic rate achieved [Hz]"), 0);
  EXPECT_EQ(F->diag_value("haptic rate requested [Hz]"), 1000);
  EXPECT_GT(F->diag_value("contact solves"), 0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_deformable_sim_tools");
  Fixture f;
  F = &f;
  return RUN_ALL_TESTS();
}
