#include "deformable_gf/measured/synthetic_probing.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "deformable_gf/contact/surface_ray_caster.h"

namespace deformable_gf {
namespace {

void check_options(const SyntheticProbingOptions& o) {
  auto positive = [](double v, const char* what) {
    if (!(v > 0) || !std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be positive");
  };
  auto non_negative = [](double v, const char* what) {
    if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument(std::string(what) + " must be >= 0");
  };
  positive(o.shear_modulus_pa, "the shear modulus");
  non_negative(o.force_noise_n, "the force noise");
  if (o.cameras.empty()) throw std::invalid_argument("the synthetic robot needs at least one camera");
  for (const DepthCamera& c : o.cameras) {
    non_negative(c.depth_noise_m, "the depth noise");
    positive(c.max_range_m, "the camera range");
    positive(c.fov_x_rad, "the horizontal field of view");
    positive(c.fov_y_rad, "the vertical field of view");
    if (c.fov_x_rad >= M_PI || c.fov_y_rad >= M_PI) throw std::invalid_argument("a field of view must be below pi");
    if (c.width < 0 || c.height < 0 || (c.width > 0) != (c.height > 0))
      throw std::invalid_argument("a depth image needs both width and height (or neither)");
    if (c.width > 0 && o.observation == Observation::Markers)
      throw std::invalid_argument("a depth image gives points, not markers (use Observation::Points)");
  }
  positive(o.press_period_s, "the press period");
  positive(o.start_time_s - 0.5 * o.press_period_s, "the start time less half the press period (the rest view's time)");
  if (o.repeats < 1) throw std::invalid_argument("repeats must be >= 1");
  press_directions(Eigen::Vector3d::UnitZ(), o.directions, o.tilt_rad);  // refuses a bad count or tilt
}

}  // namespace

Eigen::Matrix3Xd rest_positions_m(const GFModel& model) { return model.mesh.vertices * model.length_scale_m; }

Eigen::Matrix3Xd press_displacement(const GFModel& model, double shear_modulus_pa, int vertex,
                                    const Eigen::Vector3d& force_n) {
  if (!(shear_modulus_pa > 0)) throw std::invalid_argument("the shear modulus must be positive");
  if (!model.has_column(vertex))
    throw std::invalid_argument("vertex " + std::to_string(vertex) + " has no GF column (held, or not computed)");
  const double L = model.length_scale_m;
  const int j = model.free_index()[vertex];
  const Eigen::Vector3d p = force_n / (shear_modulus_pa * L * L * model.areas(vertex));  // traction / G
  const Eigen::VectorXd u = model.xi_pp.multiply_columns({3 * j, 3 * j + 1, 3 * j + 2}, p) * L;
  Eigen::Matrix3Xd out = Eigen::Matrix3Xd::Zero(3, model.num_vertices());
  for (size_t i = 0; i < model.free.size(); ++i) out.col(model.free[i]) = u.segment<3>(3 * i);
  return out;
}

std::vector<int> visible_vertices(const TriangleMesh& surface_m, const Eigen::Isometry3d& object_in_world,
                                  const DepthCamera& camera) {
  const SurfaceRayCaster caster(surface_m, 1.0);
  const Eigen::Matrix3Xd normals = vertex_normals(surface_m);
  const Eigen::Isometry3d object_in_camera = camera.camera_in_world.inverse() * object_in_world;
  const Eigen::Vector3d eye = object_in_world.inverse() * camera.camera_in_world.translation();  // object frame
  // The ray stops this short of the vertex: a ray aimed exactly at a mesh vertex may slip
  // between its triangles in Bullet's test, and the vertex's own triangles are not in
  // the way of a front-facing vertex.
  const double gap = 1e-4 * caster.bounding_diagonal_m();
  std::vector<int> out;
  for (int v = 0; v < surface_m.num_vertices(); ++v) {
    const Eigen::Vector3d x = surface_m.vertices.col(v);
    const Eigen::Vector3d xc = object_in_camera * x;
    if (!(xc.z() > 0) || xc.norm() > camera.max_range_m) continue;
    if (std::abs(std::atan2(xc.x(), xc.z())) > camera.fov_x_rad / 2 ||
        std::abs(std::atan2(xc.y(), xc.z())) > camera.fov_y_rad / 2)
      continue;
    const Eigen::Vector3d to_eye = eye - x;
    if (!(to_eye.dot(normals.col(v)) > 0) || to_eye.norm() <= gap) continue;  // back-facing
    if (!caster.first_hit(eye, x + to_eye.normalized() * gap)) out.push_back(v);  // nothing in between
  }
  return out;
}

Eigen::Matrix3Xd depth_image(const TriangleMesh& surface_m, const Eigen::Isometry3d& object_in_world,
                             const DepthCamera& camera) {
  if (camera.width < 1 || camera.height < 1) throw std::invalid_argument("a depth image needs width and height >= 1");
  const SurfaceRayCaster caster(surface_m, 1.0);
  const Eigen::Isometry3d camera_in_object = object_in_world.inverse() * camera.camera_in_world;
  const double tx = std::tan(camera.fov_x_rad / 2), ty = std::tan(camera.fov_y_rad / 2);
  std::vector<Eigen::Vector3d> hits;
  for (int j = 0; j < camera.height; ++j)
    for (int i = 0; i < camera.width; ++i) {
      const Eigen::Vector3d ray = Eigen::Vector3d(tx * (2 * (i + 0.5) / camera.width - 1),
                                                  ty * (2 * (j + 0.5) / camera.height - 1), 1).normalized();
      const auto hit = caster.first_hit(camera_in_object.translation(),
                                        camera_in_object * Eigen::Vector3d(ray * camera.max_range_m));
      if (hit && hit->entering) hits.push_back(camera_in_object.inverse() * hit->position_m);
    }
  Eigen::Matrix3Xd out(3, hits.size());
  for (size_t k = 0; k < hits.size(); ++k) out.col(k) = hits[k];
  return out;
}

Eigen::Isometry3d camera_looking_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  if (!z.allFinite()) throw std::invalid_argument("the camera position and target coincide");
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-9) x = Eigen::Vector3d::UnitX();
  x.normalize();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << x, z.cross(x), z;
  T.translation() = eye;
  return T;
}

SyntheticSession simulate_probing(const GFModel& model, const ProbePlan& plan, const SyntheticProbingOptions& o) {
  check_options(o);
  if (plan.num_vertices != model.num_vertices())
    throw std::invalid_argument("the plan is for a mesh of " + std::to_string(plan.num_vertices) +
                                " vertices, the model has " + std::to_string(model.num_vertices()));
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticSession s;
  s.object_in_world = o.object_in_world;
  s.registered_in_world = o.object_in_world * o.registration_error;
  for (const DepthCamera& c : o.cameras) s.camera_in_world.push_back(c.camera_in_world);
  s.observation = o.observation;
  const Eigen::Matrix3Xd rest = rest_positions_m(model);
  // What the cameras see of a surface (object frame): per camera, points in its frame
  // with depth noise.
  auto look = [&](const Eigen::Matrix3Xd& surface) {
    TriangleMesh m = model.mesh;
    m.vertices = surface;
    std::vector<CameraView> views;
    for (const DepthCamera& c : o.cameras) {
      CameraView v;
      if (c.width > 0) {
        v.points_m = depth_image(m, o.object_in_world, c);
      } else {
        v.vertex = visible_vertices(m, o.object_in_world, c);
        const Eigen::Isometry3d object_in_camera = c.camera_in_world.inverse() * s.object_in_world;
        v.points_m.resize(3, v.vertex.size());
        for (size_t k = 0; k < v.vertex.size(); ++k) v.points_m.col(k) = object_in_camera * surface.col(v.vertex[k]);
      }
      for (Eigen::Index k = 0; k < v.points_m.cols(); ++k)
        v.points_m.col(k) += c.depth_noise_m * gauss(rng) * v.points_m.col(k).normalized();
      views.push_back(std::move(v));
    }
    return views;
  };
  s.rest_time_s = o.start_time_s - 0.5 * o.press_period_s;
  s.rest_views = look(rest);
  int id = 0;
  for (const ProbeTarget& t : plan.probes) {
    if (!model.has_column(t.vertex))
      throw std::invalid_argument("planned vertex " + std::to_string(t.vertex) + " has no GF column in the model (held?)");
    for (const Eigen::Vector3d& dir : press_directions(t.approach, o.directions, o.tilt_rad))
      for (int r = 0; r < o.repeats; ++r) {
        SyntheticPress p;
        p.time_s = o.start_time_s + id * o.press_period_s;
        if (plan.press.kind == PressSpec::Kind::Force) {
          p.true_force_n = plan.press.value * dir;
        } else {  // the force along dir whose displacement along the approach is the depth
          const double per_newton = t.approach.dot(press_displacement(model, o.shear_modulus_pa, t.vertex, dir).col(t.vertex));
          if (!(per_newton > 0))
            throw std::invalid_argument("pressing vertex " + std::to_string(t.vertex) + " does not move it inwards");
          p.true_force_n = plan.press.value / per_newton * dir;
        }
        p.displacement_m = press_displacement(model, o.shear_modulus_pa, t.vertex, p.true_force_n);
        const Eigen::Vector3d noise(gauss(rng), gauss(rng), gauss(rng));
        p.force_world_n = o.object_in_world.linear() * p.true_force_n + o.force_noise_n * noise;
        p.probe_in_world = o.object_in_world * Eigen::Translation3d(rest.col(t.vertex) + p.displacement_m.col(t.vertex)) *
                           approach_orientation(dir);

        p.views = look(rest + p.displacement_m);

        p.record.id = id;
        p.record.vertex = t.vertex;
        p.record.force_n = s.registered_in_world.linear().transpose() * p.force_world_n;
        p.record.has_tip = true;  // the robot's kinematics: the tip in the registered frame
        p.record.tip_m = s.registered_in_world.inverse() * p.probe_in_world.translation();
        std::vector<char> recorded(model.num_vertices(), 0);
        for (size_t c = 0; c < p.views.size(); ++c) {
          const Eigen::Matrix3Xd seen = (s.registered_in_world.inverse() * s.camera_in_world[c]) * p.views[c].points_m;
          if (o.observation == Observation::Points) {
            const Eigen::Index n = p.record.points_m.cols();
            p.record.points_m.conservativeResize(3, n + seen.cols());
            p.record.points_m.rightCols(seen.cols()) = seen;
          } else {
            for (size_t k = 0; k < p.views[c].vertex.size(); ++k) {
              const int v = p.views[c].vertex[k];
              if (!recorded[v]) p.record.displacements.push_back({v, seen.col(k) - rest.col(v)});
              recorded[v] = 1;
            }
          }
        }
        s.presses.push_back(std::move(p));
        ++id;
      }
  }
  return s;
}

ProbeMeasurements session_measurements(const SyntheticSession& session) {
  ProbeMeasurements m;
  for (const SyntheticPress& p : session.presses) m.presses.push_back(p.record);
  return m;
}

}  // namespace deformable_gf
