#include "deformable_gf/multires/definite_compression.h"

#include <memory>
#include <stdexcept>

#include "deformable_gf/model/model_health.h"

namespace deformable_gf {
namespace {

// Smallest eigenvalue of D^-1/2 sym(M) D^-1/2.
double scaled_min(const Eigen::MatrixXd& M, const Eigen::VectorXd& d) {
  const Eigen::VectorXd s = d.cwiseSqrt().cwiseInverse();
  return symmetric_part_eigenvalues(s.asDiagonal() * M * s.asDiagonal())(0);
}

// w.pp with `add` (3 x 3|free|: per free position f the 3x3 block added at its own
// vertex) merged in: the forward transform of that point load, per stored column.
SparseBlockColumns with_own_blocks(const WaveletRowSpace& rows, const SparseBlockColumns& pp,
                                   const std::vector<Eigen::Matrix3d>& add) {
  SparseBlockColumns out;
  out.block_rows = pp.block_rows;
  for (int f = 0; f < pp.cols(); ++f) {
    const int64_t b = pp.col_ptr[f], e = pp.col_ptr[f + 1];
    if (b < e) {  // a stored column
      Eigen::MatrixXd load = Eigen::MatrixXd::Zero(3 * rows.size(), 3);
      load.middleRows<3>(3 * f) = add[f];
      Eigen::MatrixXd col = rows.forward(load);
      std::vector<char> nonzero(rows.size(), 0);
      for (int r = 0; r < rows.size(); ++r) nonzero[r] = col.middleRows<3>(3 * r).squaredNorm() > 0;
      for (int64_t k = b; k < e; ++k) {
        col.middleRows<3>(3 * pp.row[k]) += pp.block(k).cast<double>();
        nonzero[pp.row[k]] = 1;
      }
      for (int r = 0; r < rows.size(); ++r)
        if (nonzero[r]) {
          out.row.push_back(r);
          const Eigen::Matrix3f blk = col.middleRows<3>(3 * r).cast<float>();
          out.blocks.insert(out.blocks.end(), blk.data(), blk.data() + 9);
        }
    }
    out.col_ptr.push_back(static_cast<int64_t>(out.row.size()));
  }
  return out;
}

}  // namespace

DefiniteCompression keep_compression_definite(const GFModel& dense, const SubdivisionHierarchy& h, WaveletGF& w,
                                              double relative_target, Eigen::Index eigen_limit) {
  if (!(relative_target > 0 && relative_target < 1))
    throw std::invalid_argument("keep_compression_definite: the relative target must be in (0, 1)");
  if (w.pp.cols() != static_cast<int>(dense.free.size()))
    throw std::invalid_argument("keep_compression_definite: the wavelet GFs are not of this model");
  DefiniteCompression out;
  const std::vector<int> pos = dense.column_positions();
  if (3 * static_cast<Eigen::Index>(pos.size()) > eigen_limit) {
    out.why = "the contactable set (" + std::to_string(3 * pos.size()) + " scalars) is above the eigenvalue limit " +
              std::to_string(eigen_limit);
    return out;
  }
  const Eigen::MatrixXd M0 = compliance_block(dense);
  const Eigen::VectorXd d = M0.diagonal();
  if (!(d.minCoeff() > 0)) {
    out.why = "the uncompressed model is itself indefinite (a non-positive own compliance)";
    return out;
  }
  out.input_min = scaled_min(M0, d);
  if (!(out.input_min > 0)) {
    out.why = "the uncompressed model is itself indefinite";
    return out;
  }
  auto compressed = [&] { return compliance_block(with_wavelet_gf(dense, h, std::make_shared<const WaveletGF>(w))); };
  out.checked = true;
  out.compressed_min = out.after_min = scaled_min(compressed(), d);
  const double target = std::min(out.input_min, relative_target);
  if (out.compressed_min >= target) return out;
  out.shift = target - out.compressed_min;
  std::vector<Eigen::Matrix3d> add(dense.free.size(), Eigen::Matrix3d::Zero());
  for (size_t c = 0; c < pos.size(); ++c) {  // Xi = M D_a: the own block's diagonal, delta D a_j
    const double a = dense.areas(dense.free[pos[c]]);
    add[pos[c]] = (out.shift * a * d.segment<3>(3 * c)).asDiagonal();
  }
  // the row space's natural order is free_index, so column f's own block row is f
  const WaveletRowSpace rows(h, w.domains_pp, dense.free_index(), dense.areas, w.options.wavelet);
  w.pp = with_own_blocks(rows, w.pp, add);
  out.after_min = scaled_min(compressed(), d);
  return out;
}

}  // namespace deformable_gf
