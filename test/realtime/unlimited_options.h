// Haptic render options that leave a rendered force as the buffer model gives it: no
// force, rate or passivity limit in the way, no blending, a wide extrapolation clamp.
#pragma once

#include "deformable_gf/contact/haptic_renderer.h"

namespace deformable_gf::test {

inline HapticRenderOptions no_limits() {
  HapticRenderOptions o;
  o.safety.max_force = 100;
  o.safety.max_force_rate = 1e9;
  o.safety.passivity = false;
  o.blend_time = 0;
  o.max_extrapolation = 0.01;
  return o;
}

}  // namespace deformable_gf::test
