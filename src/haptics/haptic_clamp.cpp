#include "deformable_gf/haptics/haptic_clamp.h"

#include <Eigen/SVD>
#include <stdexcept>
#include <string>

#include "deformable_gf/haptics/input_checks.h"

namespace deformable_gf {

double stiffness_norm(const Eigen::Matrix3d& K) {
  return Eigen::JacobiSVD<Eigen::Matrix3d>(K).singularValues()(0);
}

double haptic_stiffness_scale(const Eigen::Matrix3d& K, double k_max) {
  haptics_checks::positive(k_max, "haptic_stiffness_scale", "maximum stiffness k_max [N/m]");
  if (!K.allFinite()) throw std::invalid_argument("haptic_stiffness_scale: stiffness is not finite");
  const double n = stiffness_norm(K);
  return n > k_max ? k_max / n : 1.0;  // min(1, |K^R| / |K^E|), |K^R|_2 = k_max
}

Eigen::Matrix3d clamp_stiffness(const Eigen::Matrix3d& K, double k_max) {
  return haptic_stiffness_scale(K, k_max) * K;
}

std::vector<Eigen::Matrix3d> clamp_stiffnesses(const std::vector<Eigen::Matrix3d>& K, double k_max) {
  std::vector<Eigen::Matrix3d> out(K.size());
  for (size_t i = 0; i < K.size(); ++i) {
    try {
      out[i] = clamp_stiffness(K[i], k_max);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("clamp_stiffnesses: entry " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace deformable_gf
