#include "deformable_gf/multires/hierarchical_basis.h"

#include <stdexcept>
#include <string>

namespace deformable_gf {

HierarchicalBasis::HierarchicalBasis(const SubdivisionHierarchy& h)
    : HierarchicalBasis(h.level_vertex_count, h.parent_edge) {}

HierarchicalBasis::HierarchicalBasis(std::vector<int> counts, std::vector<std::array<int, 2>> parent)
    : counts_(std::move(counts)), parent_(std::move(parent)) {
  if (counts_.empty() || counts_[0] <= 0)
    throw std::invalid_argument("hierarchical basis: the base level has no vertices");
  for (size_t l = 1; l < counts_.size(); ++l)
    if (counts_[l] <= counts_[l - 1])
      throw std::invalid_argument("hierarchical basis: level " + std::to_string(l) + " has " +
                                  std::to_string(counts_[l]) + " vertices, not more than level " +
                                  std::to_string(l - 1) + "'s " + std::to_string(counts_[l - 1]));
  const int n = counts_.back();
  if (static_cast<int>(parent_.size()) != n)
    throw std::invalid_argument("hierarchical basis: parent_edge has " + std::to_string(parent_.size()) +
                                " entries for " + std::to_string(n) + " vertices");
  // H_l^T (3.25): identity on the even vertices, 1/2 + 1/2 from the aunts at odd ones.
  for (int l = 0; l < levels(); ++l) {
    std::vector<Eigen::Triplet<double>> t;
    for (int k = 0; k < counts_[l]; ++k) t.emplace_back(k, k, 1.0);
    for (int m = counts_[l]; m < counts_[l + 1]; ++m)
      for (int p : parent_[m]) {
        if (p < 0 || p >= counts_[l])
          throw std::invalid_argument("hierarchical basis: odd vertex " + std::to_string(m) + " of level " +
                                      std::to_string(l + 1) + " has parent " + std::to_string(p) +
                                      " outside level " + std::to_string(l));
        t.emplace_back(m, p, 0.5);
      }
    Eigen::SparseMatrix<double> H(counts_[l + 1], counts_[l]);
    H.setFromTriplets(t.begin(), t.end());
    refine_.push_back(std::move(H));
  }
  // phi_l = H_{L-1}^T ... H_l^T (3.71), built from the finest level down.
  basis_.resize(counts_.size());
  Eigen::SparseMatrix<double> I(n, n);
  I.setIdentity();
  basis_[levels()] = I;
  for (int l = levels() - 1; l >= 0; --l) basis_[l] = (basis_[l + 1] * refine_[l]).pruned();
}

void HierarchicalBasis::check_level(int level, int max, const char* what) const {
  if (level < 0 || level > max)
    throw std::invalid_argument(std::string(what) + ": level " + std::to_string(level) + " is not in 0.." +
                                std::to_string(max) + " (the model's finest level is " +
                                std::to_string(levels()) + ")");
}

int HierarchicalBasis::vertex_count(int level) const {
  check_level(level, levels(), "hierarchical basis vertex count");
  return counts_[level];
}

int HierarchicalBasis::vertex_level(int v) const {
  if (v < 0 || v >= counts_.back())
    throw std::invalid_argument("hierarchical basis: vertex " + std::to_string(v) + " out of range");
  int l = 0;
  while (v >= counts_[l]) ++l;
  return l;
}

const Eigen::SparseMatrix<double>& HierarchicalBasis::refinement(int level) const {
  check_level(level, levels() - 1, "hierarchical refinement filter");
  return refine_[level];
}

const Eigen::SparseMatrix<double>& HierarchicalBasis::basis(int level) const {
  check_level(level, levels(), "hierarchical basis");
  return basis_[level];
}

}  // namespace deformable_gf
