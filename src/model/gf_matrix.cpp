#include "deformable_gf/model/gf_matrix.h"

#include "deformable_gf/model/dense_sum_kernel.h"

#include <stdexcept>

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
  if (!slot_.empty()) return static_cast<Eigen::Index>(slot_.size());
  return std::visit([](const auto& m) { return m.cols(); }, data_);
}

void GFMatrix::set_slots(const std::vector<Eigen::Index>& stored_cols, Eigen::Index total_cols) {
  const Eigen::Index held = std::visit([](const auto& m) { return m.cols(); }, data_);
  if (static_cast<Eigen::Index>(stored_cols.size()) != held)
    throw std::invalid_argument("GFMatrix: " + std::to_string(stored_cols.size()) + " column indices for " +
                                std::to_string(held) + " stored columns");
  slot_.assign(total_cols, -1);
  for (size_t k = 0; k < stored_cols.size(); ++k) {
    const Eigen::Index c = stored_cols[k];
    if (c < 0 || c >= total_cols || (k && c <= stored_cols[k - 1]))
      throw std::invalid_argument("GFMatrix: stored column indices must ascend within [0, " +
                                  std::to_string(total_cols) + ")");
    slot_[c] = static_cast<Eigen::Index>(k);
  }
  if (held == total_cols) slot_.clear();
}

Eigen::MatrixXd GFMatrix::gather(const std::vector<Eigen::Index>& rows,
                                 const std::vector<Eigen::Index>& cols) const {
  Eigen::MatrixXd out(rows.size(), cols.size());
  gather_into(rows, cols, out);
  return out;
}

void GFMatrix::gather_into(const std::vector<Eigen::Index>& rows, const std::vector<Eigen::Index>& cols,
                           Eigen::Ref<Eigen::MatrixXd> out) const {
  std::visit(
      [&](const auto& m) {
        for (size_t c = 0; c < cols.size(); ++c) {
          const Eigen::Index s = slot(cols[c]);
          for (size_t r = 0; r < rows.size(); ++r) out(r, c) = s < 0 ? 0.0 : static_cast<double>(m(rows[r], s));
        }
      },
      data_);
}

Eigen::VectorXd GFMatrix::multiply_columns(const std::vector<Eigen::Index>& cols,
                                           const Eigen::VectorXd& x) const {
  if (x.size() != static_cast<Eigen::Index>(cols.size()))
    throw std::invalid_argument("GFMatrix::multiply_columns: " + std::to_string(x.size()) + " weights for " +
                                std::to_string(cols.size()) + " columns");
  return std::visit(
      [&](const auto& m) {
        using Scalar = typename std::decay_t<decltype(m)>::Scalar;
        // The loaded stored columns, summed in double by the blocked kernel.
        std::vector<const Scalar*> ptr;
        std::vector<double> w;
        ptr.reserve(cols.size());
        w.reserve(cols.size());
        for (size_t c = 0; c < cols.size(); ++c) {
          const Eigen::Index s = slot(cols[c]);
          if (x(c) == 0.0 || s < 0) continue;
          ptr.push_back(m.data() + s * m.rows());
          w.push_back(x(c));
        }
        Eigen::VectorXd y = Eigen::VectorXd::Zero(m.rows());
        dense_column_sum(ptr.data(), w.data(), ptr.size(), static_cast<size_t>(m.rows()), y.data());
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
          const Eigen::Index s = slot(cols[c]);
          if (x(c) == 0.0 || s < 0) continue;
          const auto col = m.col(s);
          for (size_t r = 0; r < rows.size(); ++r) y(r) += x(c) * static_cast<double>(col(rows[r]));
        }
        return y;
      },
      data_);
}

Eigen::MatrixXd GFMatrix::to_double() const {
  return std::visit(
      [this](const auto& m) -> Eigen::MatrixXd {
        if (slot_.empty()) return m.template cast<double>();
        Eigen::MatrixXd out = Eigen::MatrixXd::Zero(m.rows(), cols());
        for (Eigen::Index c = 0; c < cols(); ++c)
          if (slot_[c] >= 0) out.col(c) = m.col(slot_[c]).template cast<double>();
        return out;
      },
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
