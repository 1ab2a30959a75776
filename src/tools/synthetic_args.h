// The options of the synthetic probing robot, shared by gf_synthetic_probe (measurement
// file) and gf_synthetic_probe_bag (the same presses as a bag).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cli_args.h"
#include "deformable_gf/measured/synthetic_probing.h"

namespace deformable_gf::cli {

inline const char* kSyntheticUsage = R"(Real object and robot
  --model FILE          GF model playing the real object (e.g. from gf_precompute)
  --plan FILE           probe plan (gf_probe_plan) made for the model's mesh
  --shear-modulus G     shear modulus of the real object in Pa (default 1e4)
  --directions 1|3      presses per target: along the approach, or also two tilted ones (default 1)
  --tilt RAD            tilt of the extra directions from the approach (default 0.3)
  --repeats K           presses per direction (default 1)
  --force-noise N       standard deviation of each measured force component in N (default 0)
  --object-pose x,y,z,roll,pitch,yaw      true rest pose of the object in the world (default 0)
  --registration-error x,y,z,roll,pitch,yaw  registered pose = true pose * this (default 0)
  --period S            seconds between presses (default 2)
  --seed N              random seed (default 1)
Camera (optical frame: looks along +z)
  --observation markers|points   markers: the seen vertices with their ids (default);
                        points: a depth cloud without correspondences
  --camera-position x,y,z[;x,y,z...]   in the world, one per camera (default: one camera
                        above and in front of the object)
  --camera-target x,y,z[;x,y,z...]     where each looks (default: the object's centre)
  --fov-x RAD, --fov-y RAD  full fields of view (default 1.0, 0.8)
  --range M             farthest point seen (default 2)
  --depth-noise M       standard deviation of each point's depth in m (default 0)
  --image WxH           with --observation points: a depth image of W x H pixels (one point
                        where each pixel's ray enters the surface) instead of the seen vertices
)";

inline const std::vector<std::string>& synthetic_options() {
  static const std::vector<std::string> o{
      "--model", "--plan", "--shear-modulus", "--directions", "--tilt", "--repeats", "--force-noise", "--object-pose",
      "--registration-error", "--period", "--seed", "--observation", "--camera-position", "--camera-target", "--fov-x",
      "--fov-y", "--range", "--depth-noise", "--image"};
  return o;
}

/// x,y,z,roll,pitch,yaw (radians, rotation Rz(yaw) Ry(pitch) Rx(roll)) as an isometry.
inline Eigen::Isometry3d to_pose(const std::string& opt, const std::string& s) {
  const Eigen::VectorXd v = to_vector(opt, s, 6);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(v.head<3>());
  T.rotate(Eigen::AngleAxisd(v(5), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v(4), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(v(3), Eigen::Vector3d::UnitX()));
  return T;
}

/// The options given (defaults for the others); the camera defaults use the model's rest mesh.
inline SyntheticProbingOptions synthetic_probing_options(Args& a, const GFModel& model) {
  SyntheticProbingOptions o;
  auto number = [&](const char* k, double& v) {
    if (a.count(k)) v = to_double(k, a[k]);
  };
  auto integer = [&](const char* k, int& v) {
    if (a.count(k)) v = to_int(k, a[k]);
  };
  number("--shear-modulus", o.shear_modulus_pa);
  integer("--directions", o.directions);
  number("--tilt", o.tilt_rad);
  integer("--repeats", o.repeats);
  number("--force-noise", o.force_noise_n);
  number("--period", o.press_period_s);
  int seed = 1;
  integer("--seed", seed);
  if (seed < 0) throw std::invalid_argument("--seed must be >= 0");
  o.seed = static_cast<std::uint32_t>(seed);
  if (a.count("--object-pose")) o.object_in_world = to_pose("--object-pose", a["--object-pose"]);
  if (a.count("--registration-error")) o.registration_error = to_pose("--registration-error", a["--registration-error"]);
  const std::string obs = a.count("--observation") ? a["--observation"] : "markers";
  if (obs == "points") o.observation = Observation::Points;
  else if (obs != "markers") throw std::invalid_argument("--observation must be markers or points");
  DepthCamera camera;
  number("--fov-x", camera.fov_x_rad);
  number("--fov-y", camera.fov_y_rad);
  number("--range", camera.max_range_m);
  number("--depth-noise", camera.depth_noise_m);
  if (a.count("--image")) {
    const std::string img = a["--image"];
    const size_t x = img.find('x');
    if (x == std::string::npos) throw std::invalid_argument("--image takes WxH, e.g. 64x48, got '" + img + "'");
    camera.width = to_int("--image", img.substr(0, x));
    camera.height = to_int("--image", img.substr(x + 1));
    if (camera.width < 1 || camera.height < 1) throw std::invalid_argument("--image needs positive W and H");
  }
  const Eigen::Matrix3Xd rest = rest_positions_m(model);
  const Eigen::Vector3d lo = rest.rowwise().minCoeff(), hi = rest.rowwise().maxCoeff();
  const Eigen::Vector3d centre = o.object_in_world * Eigen::Vector3d(0.5 * (lo + hi));
  const double diag = (hi - lo).norm();
  // ';'-separated points, or the default
  auto points = [&](const char* k, const Eigen::Vector3d& fallback) {
    if (!a.count(k)) return std::vector<Eigen::Vector3d>{fallback};
    std::vector<Eigen::Vector3d> out;
    std::stringstream ss(a[k]);
    for (std::string one; std::getline(ss, one, ';');) out.push_back(to_vector(k, one, 3));
    return out;
  };
  const std::vector<Eigen::Vector3d> eyes =
      points("--camera-position", centre + 2 * diag * Eigen::Vector3d(0, -0.5, 1).normalized());
  std::vector<Eigen::Vector3d> targets = points("--camera-target", centre);
  if (targets.size() == 1) targets.resize(eyes.size(), targets[0]);
  if (targets.size() != eyes.size())
    throw std::invalid_argument("--camera-target gives " + std::to_string(targets.size()) + " targets for " +
                                std::to_string(eyes.size()) + " cameras");
  for (size_t k = 0; k < eyes.size(); ++k) {
    camera.camera_in_world = camera_looking_at(eyes[k], targets[k]);
    o.cameras.push_back(camera);
  }
  return o;
}

}  // namespace deformable_gf::cli
