#include "deformable_gf/multires/wavelet_gf_columns.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace deformable_gf {

WaveletGFColumns::WaveletGFColumns(std::shared_ptr<const WaveletGF> w, Block b, WaveletRowSpace rows)
    : w_(std::move(w)), c_(nullptr), rows_(std::move(rows)) {
  if (!w_) throw std::invalid_argument("WaveletGFColumns: no wavelet GFs");
  c_ = b == Block::pp ? &w_->pp : &w_->up;
  if (c_->block_rows != rows_.size())
    throw std::invalid_argument("WaveletGFColumns: the wavelet block has " + std::to_string(c_->block_rows) +
                                " block rows, its row space " + std::to_string(rows_.size()));
  cache_.resize(static_cast<size_t>(c_->cols()));
}

const Eigen::Matrix3d& WaveletGFColumns::block(int i, int f) const {
  const int wr = rows_.wavelet_row(i);
  const int d = rows_.domain_of_row(wr), off = rows_.offset(d);
  auto& col = cache_[f];
  if (col.empty()) col.resize(rows_.domains().size());
  if (!col[d]) col[d] = std::make_unique<SelectiveReconstruction<Eigen::Matrix3d>>(&rows_.domains()[d]);
  const int32_t* b = c_->row.data() + c_->col_ptr[f];
  const int32_t* e = c_->row.data() + c_->col_ptr[f + 1];
  auto coef = [&](int pos) -> Eigen::Matrix3d {  // stored wavelet block, zero if thresholded
    const int32_t r = off + pos;
    const int32_t* it = std::lower_bound(b, e, r);
    if (it == e || *it != r) return Eigen::Matrix3d::Zero();
    return c_->block(it - c_->row.data()).cast<double>();
  };
  const size_t before = col[d]->memo_entries();
  const Eigen::Matrix3d& v = col[d]->value(wr - off, coef);
  const size_t added = col[d]->memo_entries() - before;
  ++counters_.block_requests;
  if (added) ++counters_.blocks_reconstructed;
  cache_entries_ += added;
  return v;
}

void WaveletGFColumns::clear_cache() const {
  for (auto& col : cache_) col.clear();
  cache_entries_ = 0;
}

void WaveletGFColumns::gather_into(const std::vector<Eigen::Index>& r, const std::vector<Eigen::Index>& c,
                                   Eigen::Ref<Eigen::MatrixXd> out) const {
  if (cache_entries_ > max_cache_) clear_cache();
  for (size_t j = 0; j < c.size(); ++j)
    for (size_t i = 0; i < r.size(); ++i) {
      const int ri = static_cast<int>(r[i] / 3), cj = static_cast<int>(c[j] / 3);
      double v = block(ri, cj)(r[i] % 3, c[j] % 3);
      if (sym_areas_.size() > 0 && sym_areas_(ri) > 0 && sym_areas_(cj) > 0)
        v = 0.5 * (v + block(cj, ri)(c[j] % 3, r[i] % 3) * sym_areas_(cj) / sym_areas_(ri));
      out(i, j) = v;
    }
}

void WaveletGFColumns::symmetrise(Eigen::VectorXd column_areas) {
  if (column_areas.size() != c_->cols())
    throw std::invalid_argument("WaveletGFColumns::symmetrise: " + std::to_string(column_areas.size()) +
                                " areas for " + std::to_string(c_->cols()) + " column vertices");
  if (c_->block_rows != c_->cols())
    throw std::invalid_argument("WaveletGFColumns::symmetrise: only the square block Xi_pp has a symmetric part");
  for (Eigen::Index k = 0; k < column_areas.size(); ++k)
    if (!std::isfinite(column_areas(k)) || column_areas(k) < 0)
      throw std::invalid_argument("WaveletGFColumns::symmetrise: the area of column vertex " + std::to_string(k) +
                                  " is negative or not finite");
  sym_areas_ = std::move(column_areas);
}

void WaveletGFColumns::add_columns(const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x,
                                   Eigen::VectorXd& acc) const {
  if (x.size() != static_cast<Eigen::Index>(cols.size()))
    throw std::invalid_argument("wavelet GF sum: " + std::to_string(x.size()) + " weights for " +
                                std::to_string(cols.size()) + " columns");
  // sparse summation in the wavelet domain (3.54, 3.60, 3.63)
  for (size_t j = 0; j < cols.size(); ++j) {
    const double xj = x(j);
    if (xj == 0) continue;
    const int f = static_cast<int>(cols[j] / 3), a = static_cast<int>(cols[j] % 3);
    for (int64_t k = c_->col_ptr[f]; k < c_->col_ptr[f + 1]; ++k) {
      const float* bk = &c_->blocks[9 * k + 3 * a];
      double* o = acc.data() + 3 * c_->row[k];
      o[0] += xj * bk[0], o[1] += xj * bk[1], o[2] += xj * bk[2];
    }
  }
}

Eigen::VectorXd WaveletGFColumns::multiply_block(const std::vector<Eigen::Index>& rows,
                                                 const std::vector<Eigen::Index>& cols, const Eigen::VectorXd& x) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(rows.size()));
  if (cols.empty()) return out;
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(rows_.size()));
  add_columns(cols, x, acc);
  // E^T W^-1 acc at the requested rows only (3.61)
  std::vector<std::unique_ptr<SelectiveReconstruction<Eigen::Vector3d>>> rec(rows_.domains().size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const int wr = rows_.wavelet_row(static_cast<int>(rows[k] / 3));
    const int d = rows_.domain_of_row(wr), off = rows_.offset(d);
    if (!rec[d]) rec[d] = std::make_unique<SelectiveReconstruction<Eigen::Vector3d>>(&rows_.domains()[d]);
    const Eigen::Vector3d& v =
        rec[d]->value(wr - off, [&](int p) -> Eigen::Vector3d { return acc.segment<3>(3 * (off + p)); });
    out(static_cast<Eigen::Index>(k)) = v(rows[k] % 3);
  }
  return out;
}

int WaveletGFColumns::check_level(int level) const {
  const int L = rows_.levels();
  if (level == -1) return L;
  if (level < 0 || level > L)
    throw std::invalid_argument("level " + std::to_string(level) + " is above the model's finest level " +
                                std::to_string(L) + " (or negative)");
  return level;
}

Eigen::VectorXd WaveletGFColumns::multiply_columns_to_level(const std::vector<Eigen::Index>& cols,
                                                            const Eigen::VectorXd& x, int level,
                                                            const Eigen::VectorXd& natural_extra) const {
  const int l = check_level(level);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(rows_.size()));
  add_columns(cols, x, acc);
  if (natural_extra.size()) {
    if (natural_extra.size() != acc.size())
      throw std::invalid_argument("wavelet GF sum: an addend of " + std::to_string(natural_extra.size()) +
                                  " rows for " + std::to_string(acc.size()));
    acc += rows_.forward(natural_extra).col(0);
  }
  rows_.inverse_in_place(acc, l);  // one inverse FWT (3.64), stopped at level l
  Eigen::VectorXd out = Eigen::VectorXd::Zero(acc.size());
  for (int r = 0; r < rows_.size(); ++r) {
    const int d = rows_.domain_of_row(r);
    if (rows_.domains()[d].level(r - rows_.offset(d)) <= l)
      out.segment<3>(3 * rows_.natural(r)) = acc.segment<3>(3 * r);
  }
  return out;
}

}  // namespace deformable_gf
