// Single-writer sequence lock for plain data shared with the realtime haptic thread:
// the reader never blocks the writer and never allocates; it retries a bounded number
// of times while a write is in progress, then keeps its previous copy. T must be safe to memcpy (fixed-size Eigen types, arrays, PODs).
#pragma once

#include <atomic>
#include <cstring>

namespace deformable_gf {

template <class T>
class SeqLock {
 public:
  void write(const T& value) {
    const unsigned s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    std::memcpy(static_cast<void*>(&data_), static_cast<const void*>(&value), sizeof(T));
    std::atomic_thread_fence(std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
  }
  /// Copies the last complete write into `scratch` and returns true, or returns false
  /// after `max_tries` torn reads (a writer preempted mid-write by the realtime reader on
  /// the same core would otherwise be spun on forever); `scratch` is then garbage and
  /// the caller keeps its previous copy.
  bool try_read(T& scratch, int max_tries) const {
    for (int i = 0; i < max_tries; ++i) {
      const unsigned s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1u) continue;
      std::memcpy(static_cast<void*>(&scratch), static_cast<const void*>(&data_), sizeof(T));
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) return true;
    }
    return false;
  }

 private:
  std::atomic<unsigned> seq_{0};
  T data_{};
};

}  // namespace deformable_gf
