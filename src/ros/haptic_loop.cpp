#include "haptic_loop.h"

#include <pthread.h>

#include <chrono>
#include <stdexcept>
#include <string>

namespace deformable_gf {

HapticLoop::HapticLoop(double rate_hz, Publish publish) : rate_(rate_hz), publish_(std::move(publish)) {
  if (!(rate_hz > 0 && rate_hz <= 20000))
    throw std::invalid_argument("haptic rate must be in (0, 20000] Hz, got " + std::to_string(rate_hz));
}

void HapticLoop::start() {
  if (running_.exchange(true)) return;
  loop_thread_ = std::thread([this] { run(); });
  publish_thread_ = std::thread([this] { drain(); });
  // Best effort: SCHED_FIFO needs privileges; without them the loop runs at normal priority.
  sched_param sp{};
  sp.sched_priority = 80;
  rt_prio_ = pthread_setschedparam(loop_thread_.native_handle(), SCHED_FIFO, &sp) == 0;
}

void HapticLoop::stop() {
  if (!running_.exchange(false)) return;
  wake_.notify_all();
  if (loop_thread_.joinable()) loop_thread_.join();
  if (publish_thread_.joinable()) publish_thread_.join();
}

void HapticLoop::run() {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_));
  auto next = Clock::now();
  auto last_wake = next;
  HapticBuffer buf;                                   // preallocated: nothing below allocates
  std::array<Eigen::Vector3d, kMaxHapticTools> p{}, f{}, tau{};
  std::array<ToolPose, kMaxHapticTools> pose{};
  while (running_.load(std::memory_order_relaxed)) {
    next += period;
    std::this_thread::sleep_until(next);
    const auto t0 = Clock::now();
    const double t0s = std::chrono::duration<double>(t0.time_since_epoch()).count();
    period_stats_.record(t0s, std::chrono::duration<double>(t0 - last_wake).count());
    last_wake = t0;

    buffer_.read(buf);
    for (int t = 0; t < buf.num_tools; ++t) {
      poses_[t].read(pose[t]);
      p[t] = pose[t].valid ? pose[t].p : buf.tool[t].p0;
    }
    render_haptic_buffer(buf, p.data(), f.data(), tau.data());

    const size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= kRing) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
    } else {
      HapticOutput& out = ring_[h % kRing];
      out.wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                        std::chrono::system_clock::now().time_since_epoch()).count();
      out.num_tools = buf.num_tools;
      for (int t = 0; t < buf.num_tools; ++t) {  // into the tool frame
        out.force[t] = pose[t].R.transpose() * f[t];
        out.torque[t] = pose[t].R.transpose() * tau[t];
      }
      head_.store(h + 1, std::memory_order_release);
      wake_.notify_one();
    }
    const auto t1 = Clock::now();
    step_stats_.record(t0s, std::chrono::duration<double>(t1 - t0).count());
    // A late step is made up by the next ones (sleep_until returns at once), so the
    // average rate holds under load; only far behind (the machine stalled) does the
    // schedule restart instead of bursting.
    if (t1 > next + period) overruns_.fetch_add(1, std::memory_order_relaxed);
    if (t1 > next + 20 * period) next = t1;
  }
}

void HapticLoop::drain() {
  while (running_.load()) {
    {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(2));
    }
    size_t t = tail_.load(std::memory_order_relaxed);
    while (t != head_.load(std::memory_order_acquire)) {
      publish_(ring_[t % kRing]);
      tail_.store(++t, std::memory_order_release);
    }
  }
}

}  // namespace deformable_gf
