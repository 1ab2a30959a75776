// The fixed region (support, zero displacement; thesis 2.1.3) of a measured object when
// it is not given: the vertices that no press moved beyond the noise.
#pragma once

#include <vector>

#include "deformable_gf/measured/probe_measurements.h"

namespace deformable_gf {

/// Vertices observed in at least `min_presses` presses whose displacement stayed at or
/// below `threshold_m` in every press that observed them, and that were never pressed.
/// `observed[p]` are the vertex displacements of press p (after point mapping). Sorted.
std::vector<int> detect_fixed_region(const std::vector<std::vector<ObservedDisplacement>>& observed,
                                     const ProbeMeasurements& m, int num_vertices, double threshold_m,
                                     int min_presses = 1);

}  // namespace deformable_gf
