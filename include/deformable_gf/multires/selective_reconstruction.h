// Selective wavelet reconstruction E^T W^-1 (thesis 3.3.3): finest-level values of a
// wavelet-transformed function on one domain at a few vertices, without the full
// inverse transform. The recursion follows the synthesis (3.28-3.29, 3.36) backwards
// through the tree of prediction and lifting stencils and memoises every intermediate
// scaling coefficient, so that later requests at nearby vertices (spatial coherence) or
// in later frames (temporal coherence, when the object is kept) cost little.
#pragma once

#include <cstdint>
#include <unordered_map>

#include "deformable_gf/multires/domain_transform.h"

namespace deformable_gf {

/// `Block` is the coefficient type (Eigen::Vector3d for a function, Eigen::Matrix3d for
/// the 3x3 blocks of one GF column vertex); `Coef` is callable as Block(int position) and
/// returns the stored wavelet coefficient (zero where thresholded away).
template <class Block>
class SelectiveReconstruction {
 public:
  explicit SelectiveReconstruction(const DomainTransform* t) : t_(t) {}

  /// Finest-level value at domain position `pos` (A(L, pos) below).
  template <class Coef>
  const Block& value(int pos, const Coef& coef) {
    return A(t_->levels(), pos, coef);
  }
  /// Scaling coefficient of level `j` at `pos` (level(pos) <= j): partial reconstruction.
  template <class Coef>
  const Block& value(int j, int pos, const Coef& coef) {
    return A(j, pos, coef);
  }

  size_t memo_entries() const { return a_.size() + u_.size(); }
  void clear() {
    a_.clear();
    u_.clear();
  }

 private:
  int64_t key(int j, int p) const { return static_cast<int64_t>(j) * t_->size() + p; }

  // A(j, p): level-j scaling coefficient. A(0, p) = c_p; an odd vertex of level j is its
  // detail plus the prediction from unlifted level-(j-1) coefficients (3.29); an even one
  // is its unlifted level-(j-1) coefficient (3.28).
  template <class Coef>
  const Block& A(int j, int p, const Coef& coef) {
    const int64_t k = key(j, p);
    auto it = a_.find(k);
    if (it != a_.end()) return it->second;
    Block v;
    if (j == 0) {
      v = coef(p);
    } else if (t_->level(p) == j) {
      v = coef(p);
      for (const StencilEntry* e = t_->predict_begin(p); e != t_->predict_end(p); ++e) v += e->w * U(j - 1, e->pos, coef);
    } else {
      v = U(j - 1, p, coef);
    }
    return a_.emplace(k, v).first->second;
  }

  // U(j, k) = A(j, k) - sum over odd m of level j+1 lifting k of s_{j,k,m} gamma_m (3.36).
  template <class Coef>
  const Block& U(int j, int p, const Coef& coef) {
    const int64_t k = key(j, p);
    auto it = u_.find(k);
    if (it != u_.end()) return it->second;
    Block v = A(j, p, coef);
    for (const StencilEntry* e = t_->lifted_by_begin(j, p); e != t_->lifted_by_end(j, p); ++e) v -= e->w * coef(e->pos);
    return u_.emplace(k, v).first->second;
  }

  const DomainTransform* t_;
  std::unordered_map<int64_t, Block> a_, u_;
};

}  // namespace deformable_gf
