// What a probing session's bag holds, shared by the tools that write and read it: the
// default topics and frames, and the conversions between Eigen and the messages.
//   wrench topic  geometry_msgs/WrenchStamped  force the probe applies to the object, probe frame
//   /tf           world -> probe               the probe tip (z along its motion)
//   /tf_static    world -> object, world -> camera   the registered rest pose, the camera
//   cloud topic   sensor_msgs/PointCloud2      the surface seen, camera frame: x, y, z
//                                              (FLOAT32 or FLOAT64), and for tracked
//                                              markers an INT32 field "vertex"
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>
#include <vector>

namespace deformable_gf::probe_bag {

inline const char* kWrenchTopic = "/probe/wrench";
inline const char* kCloudTopic = "/camera/depth/points";
inline const char* kWorldFrame = "world";
inline const char* kObjectFrame = "deformable_object";  // the node's ~frame_id default
inline const char* kProbeFrame = "probe";
inline const char* kCameraFrame = "camera";

inline geometry_msgs::TransformStamped to_transform(const Eigen::Isometry3d& T, const std::string& parent,
                                                    const std::string& child, double stamp_s) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(stamp_s);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const Eigen::Quaterniond q(T.linear());
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

inline Eigen::Isometry3d to_isometry(const geometry_msgs::Transform& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(t.translation.x, t.translation.y, t.translation.z));
  T.rotate(Eigen::Quaterniond(t.rotation.w, t.rotation.x, t.rotation.y, t.rotation.z).normalized());
  return T;
}

/// A cloud of the columns of `points` (FLOAT64 x, y, z), with an INT32 "vertex" field
/// when `vertex` is not empty.
inline sensor_msgs::PointCloud2 make_cloud(const Eigen::Matrix3Xd& points, const std::vector<int>& vertex) {
  sensor_msgs::PointCloud2 c;
  c.height = 1;
  c.width = static_cast<uint32_t>(points.cols());
  c.is_dense = true;
  c.is_bigendian = false;
  uint32_t offset = 0;
  auto field = [&](const char* name, uint8_t type, uint32_t size) {
    sensor_msgs::PointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = type;
    f.count = 1;
    c.fields.push_back(f);
    offset += size;
  };
  field("x", sensor_msgs::PointField::FLOAT64, 8);
  field("y", sensor_msgs::PointField::FLOAT64, 8);
  field("z", sensor_msgs::PointField::FLOAT64, 8);
  if (!vertex.empty()) field("vertex", sensor_msgs::PointField::INT32, 4);
  c.point_step = offset;
  c.row_step = c.point_step * c.width;
  c.data.resize(c.row_step);
  sensor_msgs::PointCloud2Iterator<double> x(c, "x"), y(c, "y"), z(c, "z");
  for (Eigen::Index k = 0; k < points.cols(); ++k, ++x, ++y, ++z) *x = points(0, k), *y = points(1, k), *z = points(2, k);
  if (!vertex.empty()) {
    sensor_msgs::PointCloud2Iterator<int32_t> v(c, "vertex");
    for (size_t k = 0; k < vertex.size(); ++k, ++v) *v = vertex[k];
  }
  return c;
}

/// The x, y, z of every point (FLOAT32 or FLOAT64 fields; NaN points of a depth image
/// are dropped) and, when the cloud has it, each point's "vertex".
inline void read_cloud(const sensor_msgs::PointCloud2& c, Eigen::Matrix3Xd& points, std::vector<int>& vertex) {
  const sensor_msgs::PointField *fx = nullptr, *fv = nullptr;
  for (const auto& f : c.fields) {
    if (f.name == "x") fx = &f;
    if (f.name == "vertex") fv = &f;
  }
  if (!fx) throw std::invalid_argument("point cloud without an x field");
  if (fv && fv->datatype != sensor_msgs::PointField::INT32)
    throw std::invalid_argument("point cloud: the field 'vertex' must be INT32");
  const size_t n = static_cast<size_t>(c.width) * c.height;
  std::vector<Eigen::Vector3d> pts;
  std::vector<int> ids;
  auto take = [&](auto tag) {
    using T = decltype(tag);
    sensor_msgs::PointCloud2ConstIterator<T> x(c, "x"), y(c, "y"), z(c, "z");
    for (size_t k = 0; k < n; ++k, ++x, ++y, ++z) {
      const Eigen::Vector3d p(*x, *y, *z);
      if (!p.allFinite()) continue;
      pts.push_back(p);
      ids.push_back(static_cast<int>(k));
    }
  };
  if (fx->datatype == sensor_msgs::PointField::FLOAT64) take(double{});
  else if (fx->datatype == sensor_msgs::PointField::FLOAT32) take(float{});
  else throw std::invalid_argument("point cloud: x, y, z must be FLOAT32 or FLOAT64");
  points.resize(3, pts.size());
  for (size_t k = 0; k < pts.size(); ++k) points.col(k) = pts[k];
  vertex.clear();
  if (fv) {
    std::vector<int> all(n);
    sensor_msgs::PointCloud2ConstIterator<int32_t> v(c, "vertex");
    for (size_t k = 0; k < n; ++k, ++v) all[k] = *v;
    for (int k : ids) vertex.push_back(all[k]);
  }
}

}  // namespace deformable_gf::probe_bag
