// A set of marks over integer ids that clears in O(1): checks over the few ids a
// haptic step changes then cost nothing proportional to the model's size.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace deformable_gf {

/// Marks over [0, size) cleared in O(1) by a generation counter, so that checking a few
/// ids costs nothing proportional to `size` (the haptic path's constraint changes).
class Marks {
 public:
  explicit Marks(size_t size = 0) : stamp_(size, 0) {}
  void clear() {
    if (++gen_ == 0) {  // wrapped: start over
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      gen_ = 1;
    }
  }
  /// Marks i; returns whether it was already marked.
  bool test_and_set(size_t i) {
    const bool was = stamp_[i] == gen_;
    stamp_[i] = gen_;
    return was;
  }
  bool test(size_t i) const { return stamp_[i] == gen_; }
  size_t size() const { return stamp_.size(); }
  /// Grows to at least `size` (new entries unmarked).
  void grow(size_t size) {
    if (size > stamp_.size()) stamp_.resize(size, 0u);
  }

 private:
  std::vector<uint32_t> stamp_;
  uint32_t gen_ = 1;
};

}  // namespace deformable_gf
