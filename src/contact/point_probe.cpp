#include "deformable_gf/contact/point_probe.h"

#include <stdexcept>

namespace deformable_gf {

namespace {

const SurfaceStiffnessModel& checked(const std::shared_ptr<const SurfaceStiffnessModel>& s) {
  if (!s) throw std::invalid_argument("PointProbe: null surface stiffness model");
  return *s;
}

}  // namespace

PointProbe::PointProbe(std::shared_ptr<const SurfaceStiffnessModel> stiffness, double static_friction,
                       double kinetic_friction)
    : stiffness_(std::move(stiffness)),
      god_(stiffness_, static_friction, kinetic_friction, /*external_collision=*/true),
      caster_(checked(stiffness_).model().mesh, stiffness_->model().length_scale_m) {}

void PointProbe::reset() {
  god_.release();
  previous_.reset();
}

void PointProbe::begin_at_closest_point(const Eigen::Vector3d& x_m) {
  // Every inside point is within the bounding-box diagonal of the surface.
  const std::optional<SurfacePoint> p = caster_.closest_point(x_m, caster_.bounding_diagonal_m());
  if (p) god_.begin_contact(*p);
}

const GodObjectState& PointProbe::update(const Eigen::Vector3d& x_m) {
  if (!x_m.allFinite()) throw std::invalid_argument("PointProbe::update: device position is not finite");
  if (god_.state().in_contact) {
    god_.update(x_m);
    if (!god_.state().in_contact && caster_.contains(x_m)) {  // released, yet inside
      begin_at_closest_point(x_m);
      if (god_.state().in_contact) god_.update(x_m);
    }
  } else if (previous_) {
    if (const std::optional<SurfaceHit> hit = caster_.first_entry(*previous_, x_m)) {
      god_.begin_contact(hit->point);
      god_.update(x_m);
    }
  } else if (caster_.contains(x_m)) {
    begin_at_closest_point(x_m);
    if (god_.state().in_contact) god_.update(x_m);
  }
  previous_ = x_m;
  return god_.state();
}

}  // namespace deformable_gf
