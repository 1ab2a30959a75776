// rostest of deformable_sim: start-up on the default model, wrench and mesh against
// the core's own computation, bad input, load_model, and the shipped contact bag (its
// answers equal a Simulation's fed the same frames).
#include <deformable_gf/ContactConstraints.h>
#include <deformable_gf/DeformedSurface.h>
#include <deformable_gf/LoadModel.h>
#include <deformable_gf/SolveStats.h>
#include <deformable_gf/SurfaceTopology.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <map>

#include "deformable_gf/cma/capacitance_solver.h"
#include "deformable_gf/io/model_file.h"
#include "deformable_gf/simulation/simulation.h"
#include "spin_until.h"

using namespace deformable_gf;

namespace {

constexpr double kShearModulus = 20000;  // as set in node.test

struct Listener {
  ros::NodeHandle nh;
  ros::Publisher contacts = nh.advertise<ContactConstraints>("deformable_sim/contacts", 100);
  std::map<ros::Time, geometry_msgs::WrenchStamped> wrenches;
  std::map<ros::Time, DeformedSurface> surfaces;
  SurfaceTopology topology;
  int topology_count = 0;
  ros::Subscriber s1 = nh.subscribe<geometry_msgs::WrenchStamped>(
      "deformable_sim/wrench", 1000, [this](const geometry_msgs::WrenchStamped::ConstPtr& m) { wrenches[m->header.stamp] = *m; });
  ros::Subscriber s2 = nh.subscribe<DeformedSurface>(
      "deformable_sim/deformed_mesh", 1000, [this](const DeformedSurface::ConstPtr& m) { surfaces[m->header.stamp] = *m; });
  ros::Subscriber s3 = nh.subscribe<SurfaceTopology>("deformable_sim/surface_topology", 10, [this](const SurfaceTopology::ConstPtr& m) {
    topology = *m;
    ++topology_count;
  });

  template <class Pred>
  bool spin_until(Pred pred, double seconds) {
    return test::spin_until(pred, seconds);
  }
  void connect() {
    ASSERT_TRUE(ros::service::waitForService("deformable_sim/load_model", ros::Duration(60)));
    ASSERT_TRUE(spin_until([&] { return contacts.getNumSubscribers() > 0 && s1.getNumPublishers() > 0 &&
                                        s2.getNumPublishers() > 0 && topology_count > 0; }, 30));
  }
};

Listener* L = nullptr;
uint32_t next_stamp = 1;

ContactConstraints contact_msg(const std::vector<int>& ids, const Eigen::Matrix3Xd& u) {
  ContactConstraints m;
  m.header.stamp = ros::Time(1000, next_stamp++);
  for (size_t i = 0; i < ids.size(); ++i) {
    m.vertex_ids.push_back(ids[i]);
    geometry_msgs::Vector3 d;
    d.x = u(0, i);
    d.y = u(1, i);
    d.z = u(2, i);
    m.displacements.push_back(d);
  }
  return m;
}

std::vector<int> top_free(const GFModel& m, int count) {
  std::vector<int> ids = m.free;
  std::sort(ids.begin(), ids.end(), [&](int a, int b) { return m.mesh.vertices(2, a) > m.mesh.vertices(2, b); });
  ids.resize(count);
  return ids;
}

}  // namespace

TEST(DeformableSim, StartsWithTheDefaultModel) {
  L->connect();
  const GFModel m = load_model(DGF_DEFAULT_MODEL);
  EXPECT_EQ(L->topology.vertex_count, static_cast<uint32_t>(m.num_vertices()));
  EXPECT_EQ(L->topology.triangles.size(), 3u * m.mesh.num_faces());
  EXPECT_EQ(L->topology.fixed_vertex_ids.size(), m.fixed.size());
  EXPECT_EQ(L->topology.header.frame_id, "deformable_object");
}

TEST(DeformableSim, ContactWrenchAndMeshEqualTheCoreComputation) {
  auto model = std::make_shared<const GFModel>(load_model(DGF_DEFAULT_MODEL));
  CapacitanceSolver core(model, kShearModulus);
  const std::vector<int> S = top_free(*model, 9);
  Eigen::Matrix3Xd u(3, S.size());
  for (size_t i = 0; i < S.size(); ++i) u.col(i) << 2e-4 * i, -1e-4, -1.5e-3;
  core.set_constraints(S);
  const ContactSolution expect = core.solve(u);
  const Eigen::Matrix3Xd expect_u = core.displacements(expect);

  const ContactConstraints msg = contact_msg(S, u);
  L->contacts.publish(msg);
  ASSERT_TRUE(L->spin_until([&] { return L->wrenches.count(msg.header.stamp) && L->surfaces.count(msg.header.stamp); }, 10));
  const auto& w = L->wrenches[msg.header.stamp];
  EXPECT_EQ(w.header.frame_id, "deformable_object");
  const Eigen::Vector3d f(w.wrench.force.x, w.wrench.force.y, w.wrench.force.z);
  const Eigen::Vector3d t(w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z);
  EXPECT_GT(expect.force.norm(), 0.1);
  EXPECT_LT((f - expect.force).norm(), 1e-9 * expect.force.norm());
  EXPECT_LT((t - expect.torque).norm(), 1e-9 * expect.torque.norm() + 1e-15);
  EXPECT_LT(expect.force.z(), 0);  // pressing down on the top pushes the object down
  const auto& s = L->surfaces[msg.header.stamp];
  ASSERT_EQ(s.positions.size(), static_cast<size_t>(model->num_vertices()));
  for (int v = 0; v < model->num_vertices(); ++v) {
    const Eigen::Vector3d x = model->length_scale_m * model->mesh.vertices.col(v) + expect_u.col(v);
    EXPECT_NEAR(s.positions[v].x, x.x(), 1e-12);
    EXPECT_NEAR(s.positions[v].z, x.z(), 1e-12);
  }
}

TEST(DeformableSim, BadContactMessagesAreRejectedAndTheNodeKeepsRunning) {
  const GFModel model = load_model(DGF_DEFAULT_MODEL);
  std::vector<ContactConstraints> bad;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Constant(3, 1, -1e-3);
  bad.push_back(contact_msg({static_cast<int>(model.num_vertices()) + 5}, u));  // unknown vertex
  bad.push_back(contact_msg({model.fixed[0]}, u));                             // fixed vertex
  Eigen::Matrix3Xd nan = u;
  nan(2, 0) = std::numeric_limits<double>::quiet_NaN();
  bad.push_back(contact_msg({model.free[0]}, nan));                            // NaN
  ContactConstraints mismatch = contact_msg({model.free[0], model.free[1]}, Eigen::Matrix3Xd::Zero(3, 2));
  mismatch.displacements.pop_back();
  bad.push_back(mismatch);                                                     // length mismatch
  bad.push_back(contact_msg({model.free[2], model.free[2]}, Eigen::Matrix3Xd::Zero(3, 2)));  // repeated
  ContactConstraints other_frame = contact_msg({model.free[0]}, u);
  other_frame.header.frame_id = "world";
  bad.push_back(other_frame);                                                  // foreign frame
  for (const auto& m : bad) L->contacts.publish(m);
  const ContactConstraints good = contact_msg({model.free[0]}, u);
  L->contacts.publish(good);
  ASSERT_TRUE(L->spin_until([&] { return L->wrenches.count(good.header.stamp) > 0; }, 10));
  for (const auto& m : bad) EXPECT_EQ(L->wrenches.count(m.header.stamp), 0u) << "bad message answered";
}

TEST(DeformableSim, PlayingTheShippedBagYieldsOneWrenchPerFrame) {
  rosbag::Bag bag(DGF_DEMO_BAG);
  rosbag::View view(bag, rosbag::TopicQuery("contacts"));
  std::vector<ros::Time> stamps;
  // the same frames through a Simulation of our own, configured as node.test configures the node
  SimulationConfig config;
  config.shear_modulus = kShearModulus;
  Simulation sim(config);
  sim.load_model(DGF_DEFAULT_MODEL);
  std::vector<ContactSolution> expected;
  for (const rosbag::MessageInstance& mi : view) {
    auto msg = mi.instantiate<ContactConstraints>();
    ASSERT_TRUE(msg);
    msg->header.stamp = ros::Time(2000, next_stamp++);
    stamps.push_back(msg->header.stamp);
    L->contacts.publish(*msg);
    std::vector<int> S(msg->vertex_ids.begin(), msg->vertex_ids.end());
    Eigen::Matrix3Xd u(3, S.size());
    for (size_t i = 0; i < S.size(); ++i) u.col(i) << msg->displacements[i].x, msg->displacements[i].y, msg->displacements[i].z;
    ASSERT_TRUE(msg->traction_vertex_ids.empty());
    sim.set_prescribed_contacts(S, u);
    expected.push_back(sim.solution());
    ros::WallDuration(0.001).sleep();
  }
  EXPECT_EQ(stamps.size(), 60u);
  ASSERT_TRUE(L->spin_until([&] {
    for (const auto& s : stamps) if (!L->wrenches.count(s)) return false;
    return true;
  }, 30));
  int count = 0;
  for (const auto& kv : L->wrenches) count += kv.first.sec == 2000;
  EXPECT_EQ(count, static_cast<int>(stamps.size()));
  // the last frame lifts off: zero force
  const auto& last = L->wrenches[stamps.back()];
  EXPECT_EQ(last.wrench.force.z, 0.0);
  const auto& deepest = L->wrenches[stamps[29]];
  EXPECT_LT(deepest.wrench.force.z, 0.0);
  // every answer is the Simulation's, frame by frame
  for (size_t k = 0; k < stamps.size(); ++k) {
    const auto& w = L->wrenches[stamps[k]].wrench;
    const Eigen::Vector3d f(w.force.x, w.force.y, w.force.z), t(w.torque.x, w.torque.y, w.torque.z);
    EXPECT_LE((f - expected[k].force).norm(), 1e-9 * (1 + expected[k].force.norm())) << "frame " << k;
    EXPECT_LE((t - expected[k].torque).norm(), 1e-9 * (1 + expected[k].torque.norm())) << "frame " << k;
  }
}

TEST(DeformableSim, LoadModelSwapsModelsAndRefusesBadFiles) {
  ros::ServiceClient client = L->nh.serviceClient<LoadModel>("deformable_sim/load_model");
  const std::string second = "/tmp/dgf_rostest_second_model.h5";
  ASSERT_EQ(std::system((std::string(DGF_GF_PRECOMPUTE) + " --builtin nodule --levels 2 --quiet --output " + second).c_str()), 0);
  const int before = L->topology_count;
  LoadModel srv;
  srv.request.path = second;
  ASSERT_TRUE(client.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
  EXPECT_EQ(srv.response.vertex_count, 66u);
  ASSERT_TRUE(L->spin_until([&] { return L->topology_count > before; }, 10));
  EXPECT_EQ(L->topology.vertex_count, 66u);

  for (const std::string& bad : {std::string("/nonexistent/model.h5"), std::string(DGF_TEST_DATA) + "/bunny.obj"}) {
    srv.request.path = bad;
    ASSERT_TRUE(client.call(srv));
    EXPECT_FALSE(srv.response.success);
    EXPECT_NE(srv.response.message.find(bad), std::string::npos) << srv.response.message;
    EXPECT_EQ(srv.response.vertex_count, 66u) << "the running model must stay";
  }
  // still solving on the second model
  const GFModel m2 = load_model(second);
  const ContactConstraints msg = contact_msg({m2.free[0]}, Eigen::Matrix3Xd::Constant(3, 1, -1e-3));
  L->contacts.publish(msg);
  ASSERT_TRUE(L->spin_until([&] { return L->surfaces.count(msg.header.stamp) > 0; }, 10));
  EXPECT_EQ(L->surfaces[msg.header.stamp].positions.size(), 66u);

  srv.request.path = DGF_DEFAULT_MODEL;
  ASSERT_TRUE(client.call(srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_deformable_sim");
  Listener listener;
  L = &listener;
  return RUN_ALL_TESTS();
}
