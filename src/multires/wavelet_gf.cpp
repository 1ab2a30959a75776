#include "deformable_gf/multires/wavelet_gf.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace deformable_gf {
namespace {

// Appends the thresholded wavelet blocks of one GF column vertex (3 scalar columns,
// natural row order) to `out` (3.49-3.51); the block of wavelet row `self_row` (-1: none)
// is kept whatever its norm (CompressOptions::keep_self).
void append_column(const Eigen::MatrixXd& col3, const WaveletRowSpace& rs, const CompressOptions& o,
                   int self_row, SparseBlockColumns& out) {
  const Eigen::MatrixXd wav = rs.forward(col3);
  const int L = rs.levels();
  for (size_t d = 0; d < rs.domains().size(); ++d) {
    const DomainTransform& t = rs.domains()[d];
    const int off = rs.offset(static_cast<int>(d));
    double max_norm = 0;  // |E_D^T Xi_j|_inf,F (3.50), of the untransformed GF
    for (int p = 0; p < t.size(); ++p) max_norm = std::max(max_norm, col3.middleRows<3>(3 * rs.natural(off + p)).norm());
    for (int p = 0; p < t.size(); ++p) {
      const int l = t.level(p);
      const Eigen::Matrix3d b = wav.middleRows<3>(3 * (off + p));
      const double norm = b.norm();
      if (!(norm > 0)) continue;
      const double eps_l = std::ldexp(o.epsilon, l - L);  // 2^(l-L) eps (3.51)
      if ((l > 0 || o.threshold_base) && norm < eps_l * max_norm && off + p != self_row) continue;
      out.row.push_back(off + p);
      const Eigen::Matrix3f bf = b.cast<float>();
      out.blocks.insert(out.blocks.end(), bf.data(), bf.data() + 9);
    }
  }
  out.col_ptr.push_back(static_cast<int64_t>(out.row.size()));
}

}  // namespace

WaveletRowSpace::WaveletRowSpace(const SubdivisionHierarchy& h, const std::vector<std::vector<int>>& domains,
                                 const std::vector<int>& index, const Eigen::VectorXd& areas,
                                 const WaveletOptions& options) {
  int rows = 0;
  for (const auto& d : domains) rows += static_cast<int>(d.size());
  wavelet_row_.assign(rows, -1);
  for (size_t d = 0; d < domains.size(); ++d) {
    offset_.push_back(static_cast<int>(natural_.size()));
    transforms_.emplace_back(h, domains[d], areas, options);
    for (int v : transforms_.back().vertices()) {
      const int r = v >= 0 && v < static_cast<int>(index.size()) ? index[v] : -1;
      if (r < 0 || r >= rows || wavelet_row_[r] >= 0)
        throw std::invalid_argument("wavelet domain vertex " + std::to_string(v) +
                                    " is not a row of the GF block, or is in two domains");
      wavelet_row_[r] = static_cast<int>(natural_.size());
      natural_.push_back(r);
      domain_.push_back(static_cast<int>(d));
    }
  }
}

Eigen::MatrixXd WaveletRowSpace::forward(const Eigen::MatrixXd& natural) const {
  if (natural.rows() != 3 * size())
    throw std::invalid_argument("wavelet forward transform: " + std::to_string(natural.rows()) + " rows, expected " +
                                std::to_string(3 * size()));
  Eigen::MatrixXd w(natural.rows(), natural.cols());
  for (int r = 0; r < size(); ++r) w.middleRows<3>(3 * r) = natural.middleRows<3>(3 * natural_[r]);
  for (size_t d = 0; d < transforms_.size(); ++d)
    transforms_[d].forward(w.middleRows(3 * offset_[d], 3 * transforms_[d].size()));
  return w;
}

void WaveletRowSpace::inverse_in_place(Eigen::Ref<Eigen::MatrixXd> wav, int to_level) const {
  for (size_t d = 0; d < transforms_.size(); ++d)
    transforms_[d].inverse(wav.middleRows(3 * offset_[d], 3 * transforms_[d].size()), to_level);
}

void model_domains(const GFModel& m, const SubdivisionHierarchy& h, std::vector<std::vector<int>>& pp,
                   std::vector<std::vector<int>>& up) {
  pp = split_domains(h, m.free);
  up = split_domains(h, m.fixed);
}

std::shared_ptr<WaveletGF> compress_gf(const GFModel& m, const SubdivisionHierarchy& h, const CompressOptions& o) {
  if (!(o.epsilon > 0 && o.epsilon < 1))
    throw std::invalid_argument("wavelet threshold epsilon must be in (0, 1), got " + std::to_string(o.epsilon));
  if (m.wavelet) throw std::invalid_argument("the model is already wavelet-compressed");
  if (h.mesh.num_vertices() != m.num_vertices() || h.mesh.faces != m.mesh.faces)
    throw std::invalid_argument("the subdivision hierarchy does not belong to the model's mesh");
  if (h.levels() < 1)
    throw std::invalid_argument("the model's mesh has no subdivision levels: use gf_remesh first");
  auto w = std::make_shared<WaveletGF>();
  w->options = o;
  w->levels = h.levels();
  model_domains(m, h, w->domains_pp, w->domains_up);
  const WaveletRowSpace rp(h, w->domains_pp, m.free_index(), m.areas, o.wavelet);
  const WaveletRowSpace ru(h, w->domains_up, m.fixed_index(), m.areas, o.wavelet);
  w->pp.block_rows = rp.size();
  w->up.block_rows = ru.size();
  std::vector<Eigen::Index> all_p(3 * m.free.size()), all_u(3 * m.fixed.size());
  for (size_t i = 0; i < all_p.size(); ++i) all_p[i] = static_cast<Eigen::Index>(i);
  for (size_t i = 0; i < all_u.size(); ++i) all_u[i] = static_cast<Eigen::Index>(i);
  for (size_t f = 0; f < m.free.size(); ++f) {
    if (!m.has_column(m.free[f])) {
      w->pp.col_ptr.push_back(w->pp.nnz());
      w->up.col_ptr.push_back(w->up.nnz());
      continue;
    }
    const std::vector<Eigen::Index> c = {static_cast<Eigen::Index>(3 * f), static_cast<Eigen::Index>(3 * f + 1),
                                         static_cast<Eigen::Index>(3 * f + 2)};
    append_column(m.xi_pp.gather(all_p, c), rp, o, o.keep_self ? rp.wavelet_row(static_cast<int>(f)) : -1, w->pp);
    if (ru.size() > 0) append_column(m.xi_up.gather(all_u, c), ru, o, -1, w->up);
    else w->up.col_ptr.push_back(0);
  }
  return w;
}

Eigen::MatrixXd decompress(const SparseBlockColumns& c, const WaveletRowSpace& rows, const std::vector<int>& cols) {
  Eigen::MatrixXd wav = Eigen::MatrixXd::Zero(3 * rows.size(), 3 * cols.size());
  for (size_t j = 0; j < cols.size(); ++j)
    for (int64_t k = c.col_ptr[cols[j]]; k < c.col_ptr[cols[j] + 1]; ++k)
      wav.block<3, 3>(3 * c.row[k], 3 * j) = c.block(k).cast<double>();
  rows.inverse_in_place(wav, rows.levels());
  Eigen::MatrixXd out(wav.rows(), wav.cols());
  for (int r = 0; r < rows.size(); ++r) out.middleRows<3>(3 * rows.natural(r)) = wav.middleRows<3>(3 * r);
  return out;
}

Eigen::MatrixXd decompress(const SparseBlockColumns& c, const WaveletRowSpace& rows) {
  std::vector<int> all(c.cols());
  for (int j = 0; j < c.cols(); ++j) all[j] = j;
  return decompress(c, rows, all);
}

namespace {

// Decompressed columns of `c` for the column vertices `cols` (all free positions, or a
// contactable subset's), decompressed 64 vertices at a time straight into the storage
// precision: no dense double copy of the whole matrix is ever held.
template <class Matrix>
GFMatrix decompress_into(const SparseBlockColumns& c, const WaveletRowSpace& rows, const std::vector<int>& cols,
                         bool subset) {
  using Scalar = typename Matrix::Scalar;
  Matrix out(3 * static_cast<Eigen::Index>(rows.size()), 3 * static_cast<Eigen::Index>(cols.size()));
  constexpr size_t kChunk = 64;
  for (size_t b = 0; b < cols.size(); b += kChunk) {
    const std::vector<int> chunk(cols.begin() + b, cols.begin() + std::min(cols.size(), b + kChunk));
    out.middleCols(3 * b, 3 * chunk.size()) = decompress(c, rows, chunk).template cast<Scalar>();
  }
  if (!subset) return GFMatrix(std::move(out));
  std::vector<Eigen::Index> stored;
  for (int f : cols)
    for (int a = 0; a < 3; ++a) stored.push_back(3 * static_cast<Eigen::Index>(f) + a);
  return GFMatrix::with_columns(std::move(out), stored, 3 * static_cast<Eigen::Index>(c.cols()));
}

GFMatrix decompress_gf(const SparseBlockColumns& c, const WaveletRowSpace& rows, const std::vector<int>& cols,
                       bool subset, GFPrecision precision) {
  return precision == GFPrecision::Float32 ? decompress_into<Eigen::MatrixXf>(c, rows, cols, subset)
                                           : decompress_into<Eigen::MatrixXd>(c, rows, cols, subset);
}

}  // namespace

namespace {

// The row spaces of the wavelet GFs' two blocks, after checking that they have one
// column per free vertex and domains covering the free and fixed vertices of this mesh's
// hierarchy.
struct RowSpaces {
  WaveletRowSpace pp, up;
};
RowSpaces checked_row_spaces(const GFModel& m, const SubdivisionHierarchy& h, const std::shared_ptr<const WaveletGF>& w) {
  if (!w) throw std::invalid_argument("with_wavelet_gf: no wavelet GFs");
  if (w->pp.cols() != static_cast<int>(m.free.size()) || w->up.cols() != static_cast<int>(m.free.size()))
    throw std::invalid_argument("wavelet GFs have " + std::to_string(w->pp.cols()) + " columns for " +
                                std::to_string(m.free.size()) + " free vertices");
  if (h.levels() != w->levels)
    throw std::invalid_argument("the wavelet GFs were made on " + std::to_string(w->levels) +
                                " subdivision levels, the mesh has " + std::to_string(h.levels()));
  RowSpaces r{WaveletRowSpace(h, w->domains_pp, m.free_index(), m.areas, w->options.wavelet),
              WaveletRowSpace(h, w->domains_up, m.fixed_index(), m.areas, w->options.wavelet)};
  if (r.pp.size() != static_cast<int>(m.free.size()) || r.up.size() != static_cast<int>(m.fixed.size()))
    throw std::invalid_argument("wavelet domains do not cover the free and fixed vertices");
  return r;
}

}  // namespace

GFModel with_wavelet_gf(const GFModel& m, const SubdivisionHierarchy& h, std::shared_ptr<const WaveletGF> w,
                        GFPrecision precision) {
  const RowSpaces r = checked_row_spaces(m, h, w);
  const std::vector<int> cols = m.column_positions();
  const bool subset = !m.columns.empty();
  // (the copy of m's own dense Xi is replaced below; load_model's m holds none)
  GFModel out = m;
  out.xi_pp = GFMatrix();
  out.xi_up = GFMatrix();
  out.xi_pp = decompress_gf(w->pp, r.pp, cols, subset, precision);
  out.xi_up = decompress_gf(w->up, r.up, cols, subset, precision);
  out.wavelet = std::move(w);
  return out;
}

GFModel attach_wavelet_gf(const GFModel& m, const SubdivisionHierarchy& h, std::shared_ptr<const WaveletGF> w) {
  const RowSpaces r = checked_row_spaces(m, h, w);
  if (w->pp.block_rows != r.pp.size() || w->up.block_rows != r.up.size())
    throw std::invalid_argument("wavelet domains do not cover the free and fixed vertices");
  GFModel out = m;
  out.xi_pp = GFMatrix();
  out.xi_up = GFMatrix();
  out.wavelet = std::move(w);
  return out;
}

namespace {

// Accumulates eqs. 7.1-7.2 one GF column vertex (3 scalar columns) at a time.
struct ErrorSum {
  double num = 0, den = 0;
  GFError e;
  void add(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::MatrixXd>& B) {
    num += (A - B).squaredNorm();
    den += A.squaredNorm();
    double emax = 0, amax = 0;
    for (Eigen::Index i = 0; i < A.rows() / 3; ++i) {
      emax = std::max(emax, (A.middleRows<3>(3 * i) - B.middleRows<3>(3 * i)).norm());
      amax = std::max(amax, A.middleRows<3>(3 * i).norm());
    }
    if (amax > 0) e.max = std::max(e.max, emax / amax);
  }
  GFError result() const {
    GFError r = e;
    r.rms = den > 0 ? std::sqrt(num / den) : 0.0;
    return r;
  }
};

}  // namespace

GFError gf_error(const Eigen::MatrixXd& exact, const Eigen::MatrixXd& approx, const std::vector<int>& columns) {
  ErrorSum sum;
  for (int f : columns) sum.add(exact.middleCols<3>(3 * f), approx.middleCols<3>(3 * f));
  return sum.result();
}

GFError gf_error(const GFMatrix& exact, const WaveletGF& w, const WaveletRowSpace& rows, const std::vector<int>& columns) {
  if (exact.rows() != 3 * rows.size() || exact.cols() != 3 * w.pp.cols())
    throw std::invalid_argument("gf_error: the dense GFs and the wavelet GFs differ in shape");
  std::vector<Eigen::Index> all_rows(exact.rows());
  for (Eigen::Index i = 0; i < exact.rows(); ++i) all_rows[i] = i;
  ErrorSum sum;
  constexpr size_t kChunk = 64;  // column vertices decompressed at once: O(64 n) memory
  for (size_t b = 0; b < columns.size(); b += kChunk) {
    const std::vector<int> cols(columns.begin() + b, columns.begin() + std::min(columns.size(), b + kChunk));
    const Eigen::MatrixXd A = exact.gather(all_rows, scalar_indices(cols)), B = decompress(w.pp, rows, cols);
    for (size_t j = 0; j < cols.size(); ++j) sum.add(A.middleCols<3>(3 * j), B.middleCols<3>(3 * j));
  }
  return sum.result();
}

double compression_ratio(const WaveletGF& w, int stored_columns) {
  const double dense = static_cast<double>(w.pp.block_rows) * stored_columns;
  return w.pp.nnz() > 0 ? dense / static_cast<double>(w.pp.nnz()) : 0.0;
}

}  // namespace deformable_gf
