// A synthetic probing robot (thesis 6.2: measuring GFs without a robot): a GF model
// plays the real object. Each press applies a point force at a vertex (with sensor
// noise), the surface moves by the model's GF columns times the force, and depth
// cameras see the deformed surface: the vertices each can see (inside its field of view
// and range, not back-facing, not occluded: Bullet ray tests on the deformed surface), or
// a depth image (a point where each pixel's ray enters the surface), with depth noise
// along each ray. The robot knows the object's rest pose only up to a registration
// error, so what it records in the object frame carries that error.
//
// Frames: "world" (the robot's base), the object (its rest mesh, metres) at
// object_in_world, each camera at its camera_in_world looking along its +z axis, the
// probe tip at probe_in_world with its z axis along the direction of motion.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "deformable_gf/measured/probe_measurements.h"
#include "deformable_gf/measured/probe_plan.h"
#include "deformable_gf/model/gf_model.h"

namespace deformable_gf {

struct DepthCamera {
  /// optical frame, looking along +z (camera_looking_at); the identity is no useful default
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
  double fov_x_rad = 1.0;       ///< full horizontal field of view (about the camera's y axis)
  double fov_y_rad = 0.8;       ///< full vertical field of view (about the camera's x axis)
  double max_range_m = 2.0;     ///< farther points are not seen
  double depth_noise_m = 0;     ///< standard deviation of each point's depth along its ray
  /// Pixels of a depth image (Observation::Points): one ray per pixel of a pinhole camera
  /// with these fields of view, a point where it first enters the surface. 0: the points
  /// are the visible vertices instead.
  int width = 0, height = 0;
};

enum class Observation {
  Points,   ///< a depth cloud: points without correspondences ("point" records)
  Markers,  ///< tracked markers at the vertices: points with their vertex ("disp" records)
};

struct SyntheticProbingOptions {
  double shear_modulus_pa = 1e4;    ///< G of the real object
  double force_noise_n = 0;         ///< standard deviation of each force component (world frame)
  int repeats = 1;                  ///< presses per direction and target
  /// Presses per plan entry: 1 = along its approach; 3 = press_directions of it (for a
  /// plan made with one direction per vertex).
  int directions = 1;
  double tilt_rad = 0.3;
  Eigen::Isometry3d object_in_world = Eigen::Isometry3d::Identity();  ///< true rest pose
  /// registered rest pose = object_in_world * registration_error (identity: exact)
  Eigen::Isometry3d registration_error = Eigen::Isometry3d::Identity();
  /// The cameras (at least one); a press is seen by all of them at once.
  std::vector<DepthCamera> cameras;
  Observation observation = Observation::Markers;
  std::uint32_t seed = 1;
  double start_time_s = 10.0;       ///< time of the first press (> half a period: the rest view comes first)
  double press_period_s = 2.0;      ///< between presses
};

/// What one camera saw: points in its frame, and the vertex of each.
struct CameraView {
  Eigen::Matrix3Xd points_m;
  std::vector<int> vertex;
};

/// One simulated press: what the robot's sensors report, and the object-frame record.
struct SyntheticPress {
  ProbePress record;                         ///< in the registered object frame (what gf_estimate reads)
  double time_s = 0;
  Eigen::Vector3d true_force_n = Eigen::Vector3d::Zero();  ///< applied, true object frame
  Eigen::Vector3d force_world_n = Eigen::Vector3d::Zero(); ///< as the force sensor reports it (noisy), world frame
  Eigen::Isometry3d probe_in_world = Eigen::Isometry3d::Identity();  ///< the tip on the deformed vertex
  Eigen::Matrix3Xd displacement_m;           ///< true displacement of every vertex, object frame
  std::vector<CameraView> views;             ///< what each camera saw
};

struct SyntheticSession {
  Eigen::Isometry3d object_in_world = Eigen::Isometry3d::Identity();      ///< true
  Eigen::Isometry3d registered_in_world = Eigen::Isometry3d::Identity();  ///< what the robot believes
  std::vector<Eigen::Isometry3d> camera_in_world;  ///< per camera
  Observation observation = Observation::Markers;
  /// Before the first press, the cameras' views of the object at rest (for registering
  /// its pose), half a press period before the first press.
  double rest_time_s = 0;
  std::vector<CameraView> rest_views;
  std::vector<SyntheticPress> presses;
};

/// Displacement [m] of every vertex (columns; zero at the fixed ones) for a nodal force
/// `force_n` [N] at `vertex`, object of shear modulus G: u = L Xi_:v f / (G L^2 a_v).
/// Throws std::invalid_argument for a vertex without a GF column or G <= 0.
Eigen::Matrix3Xd press_displacement(const GFModel& model, double shear_modulus_pa, int vertex,
                                    const Eigen::Vector3d& force_n);

/// The vertices of `surface_m` (object frame, metres; its pose in the world `object_in_world`)
/// that `camera` sees: inside the field of view and range, front-facing (the vertex normal
/// towards the camera) and not occluded (Bullet finds no surface on the ray from the
/// camera to just short of the vertex). Ascending.
std::vector<int> visible_vertices(const TriangleMesh& surface_m, const Eigen::Isometry3d& object_in_world,
                                  const DepthCamera& camera);

/// The depth image of `surface_m` (object frame, metres; in the world at `object_in_world`)
/// that `camera` (width x height pixels) takes, noise-free: per pixel whose ray enters the
/// surface within range, the entry point (Bullet ray test), camera frame, row by row.
Eigen::Matrix3Xd depth_image(const TriangleMesh& surface_m, const Eigen::Isometry3d& object_in_world,
                             const DepthCamera& camera);

/// A camera pose at `eye` looking at `target` (its +z axis), its image x axis horizontal
/// (perpendicular to the world z axis). Throws std::invalid_argument when they coincide.
Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

/// Simulates the presses of `plan` (in its order; a vertex seen by several cameras is
/// recorded from the first of them; force presses at the plan's force, depth
/// presses at the force that moves the pressed vertex by the depth along the approach).
/// Throws std::invalid_argument for a plan made for another mesh, a held or column-less
/// vertex, or bad options.
SyntheticSession simulate_probing(const GFModel& model, const ProbePlan& plan, const SyntheticProbingOptions& options);

/// The records of the session's presses, ready for write_probe_measurements.
ProbeMeasurements session_measurements(const SyntheticSession& session);

/// Rest vertex positions in metres (the object frame of the measurements).
Eigen::Matrix3Xd rest_positions_m(const GFModel& model);

}  // namespace deformable_gf
