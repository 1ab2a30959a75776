// Rate and latency percentiles of a loop over a sliding window, with storage fixed at
// construction so that recording from a realtime loop never allocates.
#pragma once

#include <algorithm>
#include <mutex>
#include <vector>

namespace deformable_gf {

class LoopStats {
 public:
  explicit LoopStats(size_t window = 4096) : ring_(window, 0.0), times_(window, 0.0), scratch_(window, 0.0) {}

  /// One iteration that took `seconds` and started at `t` [s, monotonic]. Lock-free for
  /// one writer except the brief try_lock; a contended sample is dropped (counted).
  void record(double t, double seconds) {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) {
      ++dropped_;
      return;
    }
    ring_[next_] = seconds;
    times_[next_] = t;
    next_ = (next_ + 1) % ring_.size();
    ++count_;
  }

  struct Summary {
    double rate_hz = 0, p50 = 0, p99 = 0, max = 0;
    long count = 0;
  };
  /// Percentiles and rate over the last window. Not for the realtime thread.
  Summary summary() {
    std::lock_guard<std::mutex> lock(mutex_);
    Summary s;
    s.count = count_;
    const size_t n = std::min<size_t>(count_, ring_.size());
    if (n == 0) return s;
    std::copy(ring_.begin(), ring_.begin() + n, scratch_.begin());
    auto b = scratch_.begin(), e = scratch_.begin() + n;
    std::sort(b, e);
    s.p50 = scratch_[n / 2];
    s.p99 = scratch_[std::min(n - 1, (n * 99) / 100)];
    s.max = scratch_[n - 1];
    const size_t newest = (next_ + ring_.size() - 1) % ring_.size();
    const size_t oldest = count_ > static_cast<long>(ring_.size()) ? next_ : 0;
    if (n > 1 && times_[newest] > times_[oldest]) s.rate_hz = (n - 1) / (times_[newest] - times_[oldest]);
    return s;
  }
  long dropped() const { return dropped_; }

 private:
  std::mutex mutex_;
  std::vector<double> ring_, times_, scratch_;
  size_t next_ = 0;
  long count_ = 0, dropped_ = 0;
};

}  // namespace deformable_gf
