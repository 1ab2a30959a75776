#include "deformable_gf/model/gf_matrix.h"

namespace deformable_gf {

GFMatrix::GFMatrix(const Eigen::MatrixXd& m, GFPrecision precision) {
  if (precision == GFPrecision::Float32) data_ = Eigen::MatrixXf(m.cast<float>());
  else data_ = m;
}

GFPrecision GFMatrix::precision() const {
  return std::holds_alternative<Eigen::MatrixXf>(data_) ? GFPrecision::Float32
                                                        : GFPrecision::Float64;
}

Eigen::Index GFMatrix::rows() const {
  return std::visit([](const auto& m) { return m.rows(); }, data_);
}

Eigen::Index GFMatrix::cols() const {
  return std::visit([](const auto& m) { return m.cols(); }, data_);
}

Eigen::MatrixXd GFMatrix::gather(const std::vector<Eigen::Index>& rows,
                                 const std::vector<Eigen::Index>& cols) const {
  return std::visit(
      [&](const auto& m) {
        Eigen::MatrixXd out(rows.size(), cols.size());
        for (size_t c = 0; c < cols.size(); ++c)
          for (size_t r = 0; r < rows.size(); ++r) out(r, c) = m(rows[r], cols[c]);
        return out;
      },
      data_);
}

Eigen::VectorXd GFMatrix::multiply_columns(const std::vector<Eigen::Index>& cols,
                                           const Eigen::VectorXd& x) const {
  return std::visit(
      [&](const auto& m) {
        using Scalar = typename std::decay_t<decltype(m)>::Scalar;
        // Sum in double whatever the storage: float columns are widened on the fly.
        Eigen::VectorXd y = Eigen::VectorXd::Zero(m.rows());
        for (size_t c = 0; c < cols.size(); ++c) {
          if (x(c) == 0.0) continue;
          if constexpr (std::is_same_v<Scalar, double>) y.noalias() += x(c) * m.col(cols[c]);
          else y.noalias() += x(c) * m.col(cols[c]).template cast<double>();
        }
        return y;
      },
      data_);
}

Eigen::VectorXd GFMatrix::multiply_block(const std::vector<Eigen::Index>& rows,
                                         const std::vector<Eigen::Index>& cols,
                                         const Eigen::VectorXd& x) const {
  return std::visit(
      [&](const auto& m) {
        Eigen::VectorXd y = Eigen::VectorXd::Zero(rows.size());
        for (size_t c = 0; c < cols.size(); ++c) {
          if (x(c) == 0.0) continue;
          const auto col = m.col(cols[c]);
          for (size_t r = 0; r < rows.size(); ++r) y(r) += x(c) * static_cast<double>(col(rows[r]));
        }
        return y;
      },
      data_);
}

Eigen::MatrixXd GFMatrix::to_double() const {
  return std::visit([](const auto& m) -> Eigen::MatrixXd { return m.template cast<double>(); },
                    data_);
}

std::vector<Eigen::Index> scalar_indices(const std::vector<int>& block_indices) {
  std::vector<Eigen::Index> out;
  out.reserve(3 * block_indices.size());
  for (int i : block_indices)
    for (int k = 0; k < 3; ++k) out.push_back(3 * static_cast<Eigen::Index>(i) + k);
  return out;
}

}  // namespace deformable_gf
