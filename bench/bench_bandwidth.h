// The machine's single-thread streaming read bandwidth, measured in the bench's own run,
// and the cache flush of a "cold" timing: both read one buffer much larger than the
// last-level cache, front to back, so every flush is a bandwidth sample taken right
// beside the timing it precedes (on a shared machine the bandwidth varies with the load).
#pragma once

#include <time.h>

#include <cstdint>
#include <functional>
#include <vector>

#include "bench_common.h"

namespace deformable_gf::bench {

/// CPU time [s] of the calling thread spent in f: on a shared machine a preempted run
/// counts only the time it ran (a thread stalled on memory is running).
inline double thread_seconds(const std::function<void()>& f) {
  timespec a{}, b{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &a);
  f();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &b);
  return (b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec);
}

class StreamBuffer {
 public:
  /// `bytes` of memory, written once so that every page is mapped before timing.
  explicit StreamBuffer(size_t bytes) : words_(bytes / sizeof(std::uint64_t)) {
    for (size_t i = 0; i < words_.size(); ++i) words_[i] = i * 0x9E3779B97F4A7C15ull;
  }
  size_t bytes() const { return words_.size() * sizeof(std::uint64_t); }

  /// Reads the whole buffer front to back in pieces of `piece_bytes`, each as `streams`
  /// (1 or 4) equal parts read side by side (one core reads faster from several
  /// sequential streams than from one: more misses in flight), and appends each piece's
  /// bandwidth [bytes/s, thread CPU time] to `bw`. Reading it all
  /// also evicts earlier data from the caches: the flush before a "cold" timing.
  void timed_read(int streams, std::vector<double>& bw, size_t piece_bytes = size_t(16) << 20) const {
    const size_t piece = piece_bytes / sizeof(std::uint64_t);
    for (size_t at = 0; at + piece <= words_.size(); at += piece) {
      const double t = thread_seconds([&] { sink_ = sink_ + read(words_.data() + at, piece, streams); });
      bw.push_back(piece * sizeof(std::uint64_t) / t);
    }
  }

 private:
  // A sum in 8 independent integer lanes (no dependency chain, so the loop is limited by
  // memory, not by add latency; the compiler vectorises it); the result keeps the reads
  // from being optimised away.
  static std::uint64_t read(const std::uint64_t* p, size_t count, int streams) {
    std::uint64_t a[8] = {};
    const size_t part = (count / streams) & ~size_t(7);
    if (streams == 4) {
      const std::uint64_t *p1 = p + part, *p2 = p + 2 * part, *p3 = p + 3 * part;
      for (size_t i = 0; i < part; i += 8)
        for (int k = 0; k < 8; ++k) a[k] += p[i + k] + p1[i + k] + p2[i + k] + p3[i + k];
    } else {
      for (size_t i = 0; i < part; i += 8)
        for (int k = 0; k < 8; ++k) a[k] += p[i + k];
    }
    std::uint64_t s = 0;
    for (size_t i = streams * part; i < count; ++i) s += p[i];
    for (std::uint64_t v : a) s += v;
    return s;
  }

  std::vector<std::uint64_t> words_;
  mutable volatile std::uint64_t sink_ = 0;
};

}  // namespace deformable_gf::bench
