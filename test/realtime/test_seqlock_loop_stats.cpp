// The haptic loop's plumbing: the seqlock never hands out a torn copy, and the loop
// statistics are the percentiles and rate of what was recorded.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "deformable_gf/realtime/loop_stats.h"
#include "deformable_gf/realtime/seqlock.h"

using namespace deformable_gf;

namespace {
struct Triple {  // consistent iff b == -a and c == 2a
  double a = 0, b = 0, c = 0;
};
}  // namespace

TEST(SeqLock, ConcurrentReadsAreNeverTorn) {
  SeqLock<Triple> lock;
  std::atomic<bool> stop{false};
  std::atomic<long> written{0};
  std::thread writer([&] {
    for (long i = 1; !stop; ++i) {
      lock.write(Triple{double(i), -double(i), 2.0 * i});
      written = i;
    }
  });
  long good = 0, refused = 0;
  Triple t;
  for (int k = 0; k < 200000; ++k) {
    if (lock.try_read(t, 4)) {
      ++good;
      ASSERT_EQ(t.b, -t.a);
      ASSERT_EQ(t.c, 2 * t.a);
    } else {
      ++refused;  // bounded: the caller keeps its previous copy
    }
  }
  stop = true;
  writer.join();
  ASSERT_TRUE(lock.try_read(t, 1));
  EXPECT_EQ(t.a, double(written.load()));  // the last write, once the writer is done
  EXPECT_GT(good, 0) << refused << " reads refused";
}

TEST(SeqLock, NeverWrittenReadsTheDefault) {
  SeqLock<Triple> lock;
  Triple t{5, 5, 5};
  ASSERT_TRUE(lock.try_read(t, 1));
  EXPECT_EQ(t.a, 0.0);
  EXPECT_EQ(t.c, 0.0);
}

TEST(LoopStats, PercentilesAndRateOfTheWindow) {
  LoopStats s(1000);
  // 2000 ticks at 1 kHz: 1..1000 us twice; the window holds the last 1000
  for (int i = 0; i < 2000; ++i) s.record(10.0 + 0.001 * i, 1e-6 * (1 + i % 1000));
  const LoopStats::Summary sum = s.summary();
  EXPECT_EQ(sum.count, 2000);
  EXPECT_NEAR(sum.p50, 501e-6, 1e-12);
  EXPECT_NEAR(sum.p99, 991e-6, 1e-12);
  EXPECT_NEAR(sum.max, 1000e-6, 1e-12);
  EXPECT_NEAR(sum.rate_hz, 1000.0, 1e-6);
  EXPECT_EQ(s.dropped(), 0);
  EXPECT_EQ(LoopStats(10).summary().count, 0);
}
