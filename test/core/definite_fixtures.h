// Compressions made indefinite on purpose, and the independent dense quantities the
// definiteness tests check them against (Eigen on the decompressed GFs).
#pragma once

#include "compliance_checks.h"
#include "fixtures.h"

namespace deformable_gf {
namespace test {

// The nodule made ill-conditioned but definite (made_ill_conditioned).
inline GFModel ill_conditioned_nodule() { return made_ill_conditioned(*nodule_fixture(3, GFPrecision::Float64).model); }

}  // namespace test
}  // namespace deformable_gf
