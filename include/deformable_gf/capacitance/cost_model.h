// Predicted run time of capacitance inversion and updating (thesis 2.3.7): polynomial
// models in the sizes involved, calibrated on the running machine, that decide
// between updating an inverse and refactoring it.
#pragma once

#include <string>

namespace deformable_gf {

struct CostModel {
  /// t_refactor(n) = c3 n^3 + c2 n^2 + c0 seconds, n = scalar size of the inverse.
  double c3 = 2e-10, c2 = 0, c0 = 0;
  /// t_update(k, a, r) = d1 (k^2 (a + r) + k (a^2 + r^2)) + d3 (a^3 + r^3) + d0 seconds,
  /// k = kept, a = added, r = removed scalar indices.
  double d1 = 8e-10, d3 = 4e-10, d0 = 0;
  bool calibrated = false;

  double refactor_seconds(double n) const { return c3 * n * n * n + c2 * n * n + c0; }
  double update_seconds(double k, double a, double r) const {
    return d1 * (k * k * (a + r) + k * (a * a + r * r)) + d3 * (a * a * a + r * r * r) + d0;
  }

  /// Measures inversions and updates of random SPD (or general) matrices of sizes up
  /// to `max_size` on this machine and fits the coefficients by least squares (about
  /// 0.1-0.3 s for max_size = 300).
  static CostModel calibrate(bool symmetric_positive_definite, int max_size = 300);

  /// Text form "deformable_gf-cost-model 2 spd|general c3 c2 c0 d1 d3 d0"; load throws
  /// std::runtime_error naming the file if it is missing, malformed or of another version
  /// (version 1 timed an earlier update: recalibrate).
  void save(const std::string& path, bool symmetric_positive_definite) const;
  static CostModel load(const std::string& path, bool symmetric_positive_definite);
};

}  // namespace deformable_gf
