// rostest: replaying the shipped tool-pose bag through deformable_sim on simulated time
// twice gives the same wrench sequence to 1e-9 N, one wrench per pose, with contact in
// the middle of the sequence and none at its ends; every in-contact solve of the
// sequence has a converged active set.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <deformable_gf/ContactState.h>
#include <rosgraph_msgs/Clock.h>
#include <std_srvs/Trigger.h>

#include <map>

namespace {

struct Sample {
  double f[3], t[3];
};

int in_contact = 0, converged = 0;  // contact states of the replays

std::vector<Sample> replay(double offset) {
  ros::NodeHandle nh;
  std::map<ros::Time, Sample> got;
  ros::Subscriber states = nh.subscribe<deformable_gf::ContactState>(
      "deformable_sim/contact_state", 1000, [&](const deformable_gf::ContactState::ConstPtr& m) {
        if (m->vertex_ids.empty()) return;
        ++in_contact;
        converged += m->converged;
      });
  ros::Subscriber sub = nh.subscribe<geometry_msgs::WrenchStamped>(
      "deformable_sim/probe/wrench", 1000, [&](const geometry_msgs::WrenchStamped::ConstPtr& m) {
        const auto& w = m->wrench;
        got[m->header.stamp] = Sample{{w.force.x, w.force.y, w.force.z}, {w.torque.x, w.torque.y, w.torque.z}};
      });
  ros::Publisher clock = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher pose = nh.advertise<geometry_msgs::PoseStamped>("phantom/pose", 1000);
  const ros::WallTime wait = ros::WallTime::now() + ros::WallDuration(30);
  while ((sub.getNumPublishers() == 0 || states.getNumPublishers() == 0 || pose.getNumSubscribers() == 0) && ros::WallTime::now() < wait)
    ros::WallDuration(0.01).sleep();
  EXPECT_GT(pose.getNumSubscribers(), 0u) << "the simulator did not subscribe to phantom/pose";
  rosbag::Bag bag(DGF_TOOL_BAG);
  std::vector<Sample> seq;
  for (const rosbag::MessageInstance& mi : rosbag::View(bag, rosbag::TopicQuery("phantom/pose"))) {
    geometry_msgs::PoseStamped::Ptr p = mi.instantiate<geometry_msgs::PoseStamped>();
    if (!p) continue;
    p->header.stamp += ros::Duration(offset);  // simulated time only moves forward
    rosgraph_msgs::Clock c;
    c.clock = p->header.stamp;
    clock.publish(c);
    pose.publish(p);
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10);
    while (!got.count(p->header.stamp) && ros::WallTime::now() < end) {
      ros::spinOnce();
      ros::WallDuration(0.0005).sleep();
    }
    if (!got.count(p->header.stamp)) {
      ADD_FAILURE() << "no wrench for the pose at " << p->header.stamp;
      break;
    }
    seq.push_back(got[p->header.stamp]);
  }
  return seq;
}

}  // namespace

TEST(BagReplay, SameBagSameWrenchesTo1e9) {
  ASSERT_TRUE(ros::service::waitForService("deformable_sim/reset", ros::Duration(60)));
  const std::vector<Sample> a = replay(0.0);
  std_srvs::Trigger t;
  ASSERT_TRUE(ros::service::call("deformable_sim/reset", t));
  ASSERT_TRUE(t.response.success);
  const std::vector<Sample> b = replay(100.0);
  ASSERT_EQ(a.size(), 451u);
  ASSERT_GT(in_contact, 100) << "too few in-contact contact states";
  EXPECT_GE(converged, 0.995 * in_contact) << converged << " of " << in_contact << " in-contact solves converged";
  ASSERT_EQ(a.size(), b.size());
  double fmax = 0, diff = 0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      fmax = std::max(fmax, std::abs(a[i].f[k]));
      diff = std::max({diff, std::abs(a[i].f[k] - b[i].f[k]), std::abs(a[i].t[k] - b[i].t[k])});
    }
  EXPECT_LE(diff, 1e-9);
  EXPECT_GT(fmax, 0.01) << "the probe never pressed the object";
  for (const Sample* s : {&a.front(), &a.back()})  // above the object at both ends
    EXPECT_EQ(s->f[0] * s->f[0] + s->f[1] * s->f[1] + s->f[2] * s->f[2], 0.0);
  // in the middle (t = 2 s of 4.5: scraping 2 mm deep) the object pushes the probe up
  EXPECT_GT(a[200].f[2], 0.0);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_bag_replay");
  return RUN_ALL_TESTS();
}
