#include "deformable_gf/measured/fixed_region.h"

#include <stdexcept>

namespace deformable_gf {

std::vector<int> detect_fixed_region(const std::vector<std::vector<ObservedDisplacement>>& observed,
                                     const ProbeMeasurements& m, int num_vertices, double threshold_m,
                                     int min_presses) {
  if (!(threshold_m > 0)) throw std::invalid_argument("fixed-region detection: the threshold must be positive");
  if (observed.size() != m.presses.size()) throw std::invalid_argument("fixed-region detection: one observation list per press");
  std::vector<int> seen(num_vertices, 0);
  std::vector<char> moved(num_vertices, 0);
  for (const ProbePress& p : m.presses) moved[p.vertex] = 1;
  for (const auto& obs : observed)
    for (const ObservedDisplacement& d : obs) {
      ++seen[d.vertex];
      if (d.u_m.norm() > threshold_m) moved[d.vertex] = 1;
    }
  std::vector<int> fixed;
  for (int v = 0; v < num_vertices; ++v)
    if (!moved[v] && seen[v] >= min_presses) fixed.push_back(v);
  return fixed;
}

}  // namespace deformable_gf
