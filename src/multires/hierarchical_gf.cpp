#include "deformable_gf/multires/hierarchical_gf.h"

#include <stdexcept>
#include <string>

namespace deformable_gf {
namespace {

void check_basis(const GFModel& model, const HierarchicalBasis& basis, int level) {
  if (basis.vertex_count(basis.levels()) != model.num_vertices())
    throw std::invalid_argument("hierarchical basis has " + std::to_string(basis.vertex_count(basis.levels())) +
                                " vertices but the model has " + std::to_string(model.num_vertices()));
  if (level < 0 || level > basis.levels())
    throw std::invalid_argument("constraint level " + std::to_string(level) + " is above the model's finest level " +
                                std::to_string(basis.levels()) + " (levels are 0.." + std::to_string(basis.levels()) +
                                ")");
}

}  // namespace

FreeLevelBasis free_level_basis(const GFModel& model, const HierarchicalBasis& basis, int level) {
  check_basis(model, basis, level);
  FreeLevelBasis b;
  b.level = level;
  const int nl = basis.vertex_count(level);
  std::vector<int> col_of(nl, -1);
  for (int v = 0; v < nl; ++v)
    if (model.is_free(v)) {
      col_of[v] = static_cast<int>(b.vertices.size());
      b.vertices.push_back(v);
    }
  const Eigen::SparseMatrix<double>& phi = basis.basis(level);
  std::vector<Eigen::Triplet<double>> t;
  b.areas = Eigen::VectorXd::Zero(b.vertices.size());
  for (int k = 0; k < phi.outerSize(); ++k) {
    if (col_of[k] < 0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(phi, k); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (!model.is_free(j)) continue;  // held by the support: no traction there
      t.emplace_back(model.free_index()[j], col_of[k], it.value());
      b.areas(col_of[k]) += model.areas(j) * it.value();
    }
  }
  b.phi.resize(static_cast<Eigen::Index>(model.free.size()), static_cast<Eigen::Index>(b.vertices.size()));
  b.phi.setFromTriplets(t.begin(), t.end());
  return b;
}

Eigen::MatrixXd hierarchical_gf(const GFMatrix& G, const GFModel& model, const FreeLevelBasis& b) {
  Eigen::MatrixXd out(G.rows(), 3 * static_cast<Eigen::Index>(b.vertices.size()));
  std::vector<Eigen::Index> cols;
  for (int c = 0; c < b.phi.outerSize(); ++c) {
    for (int d = 0; d < 3; ++d) {
      cols.clear();
      Eigen::VectorXd w(b.phi.col(c).nonZeros());
      Eigen::Index i = 0;
      for (Eigen::SparseMatrix<double>::InnerIterator it(b.phi, c); it; ++it) {
        const int v = model.free[it.row()];
        if (!model.column_mask().empty() && !model.column_mask()[v])
          throw std::invalid_argument("the hierarchical GF of vertex " + std::to_string(b.vertices[c]) + " on level " +
                                      std::to_string(b.level) + " needs the GF column of vertex " + std::to_string(v) +
                                      ", which the model does not have (contactable subset)");
        cols.push_back(3 * it.row() + d);
        w(i++) = it.value();
      }
      out.col(3 * c + d) = G.multiply_columns(cols, w);  // (3.78): sum of finer GFs
    }
  }
  return out;
}

std::vector<int> uniform_column_level(const GFModel& fine, const HierarchicalBasis& basis, int level) {
  check_basis(fine, basis, level);
  std::vector<int> cl(fine.num_vertices(), -1);
  for (int v = 0; v < basis.vertex_count(level); ++v)
    if (fine.is_free(v)) cl[v] = level;
  return cl;
}

GFModel level_model(const GFModel& fine, const HierarchicalBasis& basis, int level) {
  return hierarchical_model(fine, basis, uniform_column_level(fine, basis, level));
}

GFModel hierarchical_model(const GFModel& fine, const HierarchicalBasis& basis, const std::vector<int>& column_level) {
  check_basis(fine, basis, 0);
  if (!fine.column_level.empty())
    throw std::invalid_argument("hierarchical_model needs a model of point GFs; this one already has hierarchical columns");
  const int n = fine.num_vertices();
  if (static_cast<int>(column_level.size()) != n)
    throw std::invalid_argument("column_level has " + std::to_string(column_level.size()) + " entries for " +
                                std::to_string(n) + " vertices");
  for (int v = 0; v < n; ++v) {
    const int l = column_level[v];
    if (l == -1) continue;
    if (l > basis.levels())
      throw std::invalid_argument("constraint level " + std::to_string(l) + " of vertex " + std::to_string(v) +
                                  " is above the model's finest level " + std::to_string(basis.levels()));
    if (l < basis.vertex_level(v))
      throw std::invalid_argument("vertex " + std::to_string(v) + " first appears on level " +
                                  std::to_string(basis.vertex_level(v)) + " and cannot be constrained on level " +
                                  std::to_string(l));
    if (!fine.is_free(v))
      throw std::invalid_argument("vertex " + std::to_string(v) + " is fixed by the support and cannot have a level");
  }
  if (fine.xi_pp.cols() == 0)
    throw std::invalid_argument("hierarchical GFs are built from dense point GFs; this model holds wavelet GFs only");
  GFModel m = fine;
  // the columns become combinations of point columns: a measured model's per-column
  // origins and uncertainties (gf_model.h) describe the point columns only
  m.column_origin.clear();
  m.column_uncertainty.resize(0);
  const Eigen::Index np3 = fine.xi_pp.rows(), nu3 = fine.xi_up.rows();
  Eigen::MatrixXd pp = Eigen::MatrixXd::Zero(np3, np3), up = Eigen::MatrixXd::Zero(nu3, np3);
  m.columns.clear();
  for (int v = 0; v < n; ++v)
    if (column_level[v] >= 0) m.columns.push_back(v);
  for (int l = 0; l <= basis.levels(); ++l) {
    FreeLevelBasis b = free_level_basis(fine, basis, l);
    // keep only the vertices constrained on this level
    std::vector<int> keep;
    for (size_t c = 0; c < b.vertices.size(); ++c)
      if (column_level[b.vertices[c]] == l) keep.push_back(static_cast<int>(c));
    if (keep.empty()) continue;
    FreeLevelBasis sub;
    sub.level = l;
    sub.phi.resize(b.phi.rows(), static_cast<Eigen::Index>(keep.size()));
    std::vector<Eigen::Triplet<double>> t;
    for (size_t c = 0; c < keep.size(); ++c) {
      sub.vertices.push_back(b.vertices[keep[c]]);
      for (Eigen::SparseMatrix<double>::InnerIterator it(b.phi, keep[c]); it; ++it)
        t.emplace_back(it.row(), static_cast<Eigen::Index>(c), it.value());
      m.areas(b.vertices[keep[c]]) = b.areas(keep[c]);
    }
    sub.phi.setFromTriplets(t.begin(), t.end());
    const Eigen::MatrixXd hp = hierarchical_gf(fine.xi_pp, fine, sub);
    const Eigen::MatrixXd hu = nu3 ? hierarchical_gf(fine.xi_up, fine, sub) : Eigen::MatrixXd(0, hp.cols());
    for (size_t c = 0; c < sub.vertices.size(); ++c) {
      const Eigen::Index f3 = 3 * fine.free_index()[sub.vertices[c]];
      pp.middleCols<3>(f3) = hp.middleCols<3>(3 * c);
      if (nu3) up.middleCols<3>(f3) = hu.middleCols<3>(3 * c);
    }
  }
  m.xi_pp = GFMatrix(pp, fine.xi_pp.precision());
  m.xi_up = GFMatrix(up, fine.xi_up.precision());
  m.column_level = column_level;
  m.provenance.details += (m.provenance.details.empty() ? "" : "; ") + std::string("hierarchical GF columns (3.79)");
  return build_model(std::move(m));
}

}  // namespace deformable_gf
