// Temporal coherence for the deformation sum (thesis eq. 2.20-2.21):
// v_new = v_old + Xi (delta vbar), summing only the GF columns whose load changed,
// and nothing at all when no load changed.
#pragma once

#include <memory>
#include <unordered_map>

#include "deformable_gf/cma/capacitance_solver.h"

namespace deformable_gf {

class IncrementalDeformation {
 public:
  /// `threshold`: a column whose load changed by at most this (nondimensional
  /// traction) is skipped; 0 sums every change exactly.
  explicit IncrementalDeformation(double threshold = 0.0) : threshold_(threshold) {}

  /// Displacements [m] of every vertex for `sol` (3 x n), updated from the previous
  /// call's result by the changed columns only. The solver must be the one that
  /// produced every solution passed in (same model and G).
  const Eigen::Matrix3Xd& update(const CapacitanceSolver& solver, const ContactSolution& sol);

  /// Forgets the state: the next update sums from zero.
  void reset();

  /// GF columns summed by the last update (0 when nothing changed).
  long columns_summed() const { return last_columns_; }

 private:
  double threshold_;
  const GFModel* model_ = nullptr;
  std::unordered_map<Eigen::Index, double> loads_;  // scalar free column -> load in u_free_
  Eigen::Vector3d gamma_ = Eigen::Vector3d::Zero();  // body force in u_free_
  std::shared_ptr<const SupportMotion> support_;      // support motion in u_free_ and u_
  Eigen::VectorXd u_free_;                          // nondimensional, 3 |free|
  Eigen::Matrix3Xd u_;                              // [m], all vertices
  long last_columns_ = 0;
};

}  // namespace deformable_gf
