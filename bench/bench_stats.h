// Median and quartiles of repeated timings, shared by the benchmarks.
#pragma once

#include <algorithm>
#include <vector>

namespace deformable_gf::bench {

struct Quartiles {
  double median = 0, p25 = 0, p75 = 0;
};

inline Quartiles quartiles(std::vector<double> t) {
  if (t.empty()) return {};
  std::sort(t.begin(), t.end());
  auto q = [&](double p) { return t[static_cast<size_t>(p * (t.size() - 1) + 0.5)]; };
  return {q(0.5), q(0.25), q(0.75)};
}

}  // namespace deformable_gf::bench
