// What the CMA reads of a GF block: Xi_pp (rows: the free vertices) or Xi_up (rows: the
// fixed vertices), columns the scalar loads 3f + k of the free vertices. The capacitance
// entries E^T Xi E (eq. 2.36), the selective sums at the constrained rows (2.37, 2.39)
// and the full sums of the deformation (2.15) are all the solver asks of it, so a dense
// matrix and wavelet GFs summed in the wavelet domain (3.3, multires/wavelet_gf_columns.h)
// serve the same CapacitanceSolver, with the same updating, cache and stiffness.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "deformable_gf/model/gf_matrix.h"

namespace deformable_gf {

class GFColumns {
 public:
  virtual ~GFColumns() = default;
  virtual Eigen::Index rows() const = 0;
  virtual Eigen::Index cols() const = 0;
  /// Unit roundoff of the stored values (2^-24 for float32): the singularity threshold
  /// of the capacitance follows it (PrincipalInverse::min_rcond_for).
  virtual double unit_roundoff() const = 0;
  /// Whether the stored values keep the Maxwell-Betti symmetry of a reciprocal model
  /// (thresholded wavelet GFs do not), so that the SPD path may be used.
  virtual bool keeps_symmetry() const = 0;
  /// Whether the block returns the symmetric part of Xi D_a^-1 (times D_a) whatever the
  /// model: a compression rendered from its symmetric part (WaveletGFColumns::symmetrise),
  /// so the SPD path is used for a model that is not reciprocal as stored.
  virtual bool imposes_symmetry() const { return false; }

  /// out = Xi(rows, cols) (scalar indices); `out` is rows x cols already.
  virtual void gather_into(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                           Eigen::Ref<Eigen::MatrixXd> out) const = 0;
  /// Xi(rows, cols) x: selective evaluation (2.39).
  virtual Eigen::VectorXd multiply_block(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                                         const Eigen::VectorXd& x) const = 0;
  /// Xi(:, cols) x over every row (2.15), in the block's natural row order.
  virtual Eigen::VectorXd multiply_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x) const = 0;
};

/// A dense GFMatrix of the model (which must outlive this view; the solver holds the model).
class DenseGFColumns final : public GFColumns {
 public:
  explicit DenseGFColumns(const GFMatrix& m) : m_(m) {}
  Eigen::Index rows() const override { return m_.rows(); }
  Eigen::Index cols() const override { return m_.cols(); }
  double unit_roundoff() const override { return m_.precision() == GFPrecision::Float32 ? 0x1p-24 : 0x1p-53; }
  bool keeps_symmetry() const override { return true; }
  void gather_into(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                   Eigen::Ref<Eigen::MatrixXd> out) const override {
    m_.gather_into(rows, cols, out);
  }
  Eigen::VectorXd multiply_block(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                                 const Eigen::VectorXd& x) const override {
    return m_.multiply_block(rows, cols, x);
  }
  Eigen::VectorXd multiply_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x) const override {
    return m_.multiply_columns(cols, x);
  }

 private:
  const GFMatrix& m_;
};

}  // namespace deformable_gf
