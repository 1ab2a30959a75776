#include "deformable_gf/contact/surface_ray_caster.h"

#include <btBulletCollisionCommon.h>
#include <BulletCollision/NarrowPhaseCollision/btRaycastCallback.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace deformable_gf {

// Members in construction order; the world goes first on destruction.
struct SurfaceRayCaster::Impl {
  TriangleMesh mesh_m;  // Bullet reads vertices and faces from here (no copy)
  double diagonal_m = 0;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  std::unique_ptr<btTriangleIndexVertexArray> arrays;
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  btCollisionObject object;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  std::unique_ptr<btCollisionWorld> world;
};

namespace {

btVector3 to_bt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// Keeps the closest hit and the triangle it was on.
struct TriangleRayCallback : btCollisionWorld::RayResultCallback {
  int triangle = -1;
  btScalar addSingleResult(btCollisionWorld::LocalRayResult& r, bool) override {
    if (!r.m_localShapeInfo || r.m_hitFraction > m_closestHitFraction) return m_closestHitFraction;
    m_closestHitFraction = r.m_hitFraction;
    m_collisionObject = r.m_collisionObject;
    triangle = r.m_localShapeInfo->m_triangleIndex;
    return r.m_hitFraction;  // Bullet then skips triangles further along
  }
};

// Collects the triangles Bullet finds within the sphere.
struct TriangleContactCallback : btCollisionWorld::ContactResultCallback {
  const TriangleMesh* mesh = nullptr;
  const btCollisionObject* object = nullptr;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  SurfacePoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  btScalar addSingleResult(btManifoldPoint&, const btCollisionObjectWrapper* w0, int, int index0,
                           const btCollisionObjectWrapper* w1, int, int index1) override {
    const int t = w1->getCollisionObject() == object ? index1 : w0->getCollisionObject() == object ? index0 : -1;
    if (t < 0 || t >= mesh->num_faces()) return 0;
    const SurfacePoint p{t, closest_point_barycentric(*mesh, t, x)};
    const double d2 = (surface_position(*mesh, p) - x).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = p;
    return 0;
  }
};

void finite(const Eigen::Vector3d& x, const char* what, const char* name) {
  if (!x.allFinite()) throw std::invalid_argument(std::string(what) + ": " + name + " is not finite");
}

}  // namespace

SurfaceRayCaster::SurfaceRayCaster(const TriangleMesh& mesh, double length_scale_m) : impl_(std::make_unique<Impl>()) {
  const char* what = "SurfaceRayCaster";
  if (!(std::isfinite(length_scale_m) && length_scale_m > 0))
    throw std::invalid_argument(std::string(what) + ": length scale must be a positive finite number [m], got " +
                                std::to_string(length_scale_m));
  if (mesh.num_faces() == 0) throw std::invalid_argument(std::string(what) + ": mesh has no triangles");
  if (!mesh.vertices.allFinite()) throw std::invalid_argument(std::string(what) + ": mesh vertices are not finite");
  if (mesh.faces.minCoeff() < 0 || mesh.faces.maxCoeff() >= mesh.num_vertices())
    throw std::invalid_argument(std::string(what) + ": face index out of range [0, " +
                                std::to_string(mesh.num_vertices()) + ")");
  Impl& s = *impl_;
  s.mesh_m.vertices = mesh.vertices * length_scale_m;
  s.mesh_m.faces = mesh.faces;
  Eigen::Vector3d lo, hi;
  bounding_box(s.mesh_m, lo, hi);
  s.diagonal_m = (hi - lo).norm();
  s.center_m = 0.5 * (lo + hi);
  static_assert(sizeof(btScalar) == sizeof(double), "Bullet must be the double-precision build (bullet-float64)");
  s.arrays = std::make_unique<btTriangleIndexVertexArray>(
      s.mesh_m.num_faces(), s.mesh_m.faces.data(), static_cast<int>(3 * sizeof(int)), s.mesh_m.num_vertices(),
      s.mesh_m.vertices.data(), static_cast<int>(3 * sizeof(double)));
  s.shape = std::make_unique<btBvhTriangleMeshShape>(s.arrays.get(), true);
  s.object.setCollisionShape(s.shape.get());
  s.world = std::make_unique<btCollisionWorld>(&s.dispatcher, &s.broadphase, &s.config);
  s.world->addCollisionObject(&s.object);
  // Size the broadphase's reusable ray stack for this thread now (see first_hit).
  (void)ray(s.center_m, s.center_m + Eigen::Vector3d(s.diagonal_m, 0.3 * s.diagonal_m, 0.1 * s.diagonal_m), false, what);
}

SurfaceRayCaster::~SurfaceRayCaster() = default;
SurfaceRayCaster::SurfaceRayCaster(SurfaceRayCaster&&) noexcept = default;
SurfaceRayCaster& SurfaceRayCaster::operator=(SurfaceRayCaster&&) noexcept = default;

const TriangleMesh& SurfaceRayCaster::mesh_m() const { return impl_->mesh_m; }
double SurfaceRayCaster::bounding_diagonal_m() const { return impl_->diagonal_m; }

std::optional<SurfaceHit> SurfaceRayCaster::ray(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                                bool entering_only, const char* what) const {
  finite(from, what, "segment start");
  finite(to, what, "segment end");
  if (from == to) return std::nullopt;
  TriangleRayCallback cb;
  if (entering_only) cb.m_flags = btTriangleRaycastCallback::kF_FilterBackfaces;
  impl_->world->rayTest(to_bt(from), to_bt(to), cb);
  if (!cb.hasHit() || cb.triangle < 0 || cb.triangle >= impl_->mesh_m.num_faces()) return std::nullopt;
  const TriangleMesh& mesh = impl_->mesh_m;
  SurfaceHit h;
  h.fraction = cb.m_closestHitFraction;
  h.position_m = from + h.fraction * (to - from);
  h.point.triangle = cb.triangle;
  h.point.bary = closest_point_barycentric(mesh, cb.triangle, h.position_m);
  h.normal = face_normal(mesh, cb.triangle);
  h.entering = (to - from).dot(h.normal) < 0;
  return h;
}

std::optional<SurfaceHit> SurfaceRayCaster::first_hit(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m) const {
  return ray(from_m, to_m, false, "SurfaceRayCaster::first_hit");
}

std::optional<SurfaceHit> SurfaceRayCaster::first_entry(const Eigen::Vector3d& from_m,
                                                        const Eigen::Vector3d& to_m) const {
  return ray(from_m, to_m, true, "SurfaceRayCaster::first_entry");
}

std::optional<SurfacePoint> SurfaceRayCaster::closest_point(const Eigen::Vector3d& x_m, double max_distance_m) const {
  finite(x_m, "SurfaceRayCaster::closest_point", "query point");
  if (!(std::isfinite(max_distance_m) && max_distance_m > 0))
    throw std::invalid_argument("SurfaceRayCaster::closest_point: max distance must be a positive finite number [m], got " +
                                std::to_string(max_distance_m));
  btSphereShape sphere(max_distance_m);
  btCollisionObject probe;
  probe.setCollisionShape(&sphere);
  btTransform pose;
  pose.setIdentity();
  pose.setOrigin(to_bt(x_m));
  probe.setWorldTransform(pose);
  TriangleContactCallback cb;
  cb.mesh = &impl_->mesh_m;
  cb.object = &impl_->object;
  cb.x = x_m;
  impl_->world->contactTest(&probe, cb);
  if (cb.best.triangle < 0 || cb.best_d2 > max_distance_m * max_distance_m) return std::nullopt;
  return cb.best;
}

bool SurfaceRayCaster::contains(const Eigen::Vector3d& x_m) const {
  const char* what = "SurfaceRayCaster::contains";
  finite(x_m, what, "query point");
  // Far enough to leave the bounding box from anywhere; directions off the axes and
  // diagonals, where symmetric meshes have edges and vertices.
  const double reach = 2 * impl_->diagonal_m + (x_m - impl_->center_m).norm();
  static const Eigen::Vector3d dirs[3] = {Eigen::Vector3d(0.267, 0.534, 0.802).normalized(),
                                          Eigen::Vector3d(-0.712, 0.155, 0.685).normalized(),
                                          Eigen::Vector3d(0.331, -0.873, -0.358).normalized()};
  int leaving = 0;
  for (const Eigen::Vector3d& d : dirs) {
    const std::optional<SurfaceHit> h = ray(x_m, x_m + reach * d, false, what);
    leaving += h && !h->entering;
  }
  return leaving >= 2;
}

}  // namespace deformable_gf
