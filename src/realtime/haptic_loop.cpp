#include "deformable_gf/realtime/haptic_loop.h"

#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace deformable_gf {

HapticLoop::HapticLoop(double rate_hz, const HapticRenderOptions& options, Publish publish)
    : rate_(rate_hz), options_(options), publish_(std::move(publish)), renderer_(options) {
  if (!(rate_hz > 0 && rate_hz <= 20000))
    throw std::invalid_argument("haptic rate must be in (0, 20000] Hz, got " + std::to_string(rate_hz));
  validate(options);
  max_extrapolation_.store(options.max_extrapolation);
  for (auto& s : stale_) s.store(true);
}

void HapticLoop::set_max_extrapolation(double m) {
  HapticRenderOptions o = options_;
  o.max_extrapolation = m;
  validate(o);  // here, not in the realtime step
  max_extrapolation_.store(m, std::memory_order_relaxed);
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
  while (running_.load(std::memory_order_relaxed)) {
    next += period;
    std::this_thread::sleep_until(next);
    const auto t0 = Clock::now();
    const double t0s = std::chrono::duration<double>(t0.time_since_epoch()).count();
    const double dt = std::chrono::duration<double>(t0 - last_wake).count();
    period_stats_.record(t0s, dt);
    last_wake = t0;
    step(std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count(), dt);
    const auto t1 = Clock::now();
    step_stats_.record(t0s, std::chrono::duration<double>(t1 - t0).count());
    // A late step is made up by the next ones (sleep_until returns at once), so the
    // average rate holds under load; only far behind (the machine stalled) does the
    // schedule restart instead of bursting.
    if (t1 > next + period) overruns_.fetch_add(1, std::memory_order_relaxed);
    if (t1 > next + 20 * period) next = t1;
  }
}

void HapticLoop::step(long long now_ns, double dt) {
  // A torn read keeps the previous step's copy (bounded retries, see SeqLock).
  if (buffer_.try_read(scratch_, 64)) buf_ = scratch_;
  for (int t = 0; t < buf_.num_tools; ++t) {
    ToolPose fresh;
    if (poses_[t].try_read(fresh, 64)) pose_[t] = fresh;
    p_[t] = pose_[t].valid ? pose_[t].p : buf_.tool[t].p0;
    age_[t] = pose_[t].valid ? 1e-9 * static_cast<double>(now_ns - pose_[t].received_ns)
                             : std::numeric_limits<double>::infinity();
  }
  const double clamp = max_extrapolation_.load(std::memory_order_relaxed);
  if (clamp != renderer_.options().max_extrapolation) renderer_.set_max_extrapolation(clamp);  // validated when set
  // the first step after a stall must not look like one long hold
  renderer_.step(buf_, p_.data(), age_.data(), std::min(dt, 20.0 / rate_), f_.data(), tau_.data());
  long limited = 0;
  double dissipated = 0;
  for (int t = 0; t < buf_.num_tools; ++t) {
    stale_[t].store(renderer_.stale(t), std::memory_order_relaxed);
    limited += renderer_.safety(t).limited();
    dissipated += renderer_.safety(t).dissipated();
  }
  limited_.store(limited, std::memory_order_relaxed);
  dissipated_.store(dissipated, std::memory_order_relaxed);

  const size_t h = head_.load(std::memory_order_relaxed);
  if (h - tail_.load(std::memory_order_acquire) >= kRing) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  HapticOutput& out = ring_[h % kRing];
  out.wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                    std::chrono::system_clock::now().time_since_epoch()).count();
  out.num_tools = buf_.num_tools;
  for (int t = 0; t < buf_.num_tools; ++t) {  // into the tool frame
    out.force[t] = pose_[t].R.transpose() * f_[t];
    out.torque[t] = pose_[t].R.transpose() * tau_[t];
  }
  head_.store(h + 1, std::memory_order_release);
  wake_.notify_one();
}

void HapticLoop::drain() {
  while (running_.load()) {
    {
      std::unique_lock<std::mutex> lock(wake_mutex_);
      wake_.wait_for(lock, std::chrono::milliseconds(2));
    }
    drain_once();
  }
}

void HapticLoop::drain_once() {
  size_t t = tail_.load(std::memory_order_relaxed);
  while (t != head_.load(std::memory_order_acquire)) {
    publish_(ring_[t % kRing]);
    tail_.store(++t, std::memory_order_release);
  }
}

void HapticLoop::diagnostics(std::vector<std::pair<std::string, std::string>>& values, std::vector<std::string>& problems) {
  auto kv = [&](const std::string& k, const std::string& v) { values.emplace_back(k, v); };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const LoopStats::Summary hs = step_stats_.summary(), hp = period_stats_.summary();
  kv("haptic rate requested [Hz]", num(rate_));
  kv("haptic rate achieved [Hz]", num(hp.rate_hz));
  kv("haptic period p99 [ms]", num(1e3 * hp.p99));
  kv("haptic period max [ms]", num(1e3 * hp.max));
  kv("haptic step p50 [us]", num(1e6 * hs.p50));
  kv("haptic step p99 [us]", num(1e6 * hs.p99));
  kv("haptic step max [us]", num(1e6 * hs.max));
  kv("haptic overruns", std::to_string(overruns()));
  kv("haptic outputs dropped", std::to_string(dropped()));
  kv("haptic realtime priority", rt_prio_ ? "SCHED_FIFO" : "normal (no privilege)");
  kv("haptic max force [N]", num(options_.safety.max_force));
  kv("haptic max force rate [N/s]", num(options_.safety.max_force_rate));
  kv("haptic max extrapolation [m]", num(max_extrapolation()));
  kv("haptic passivity controller", options_.safety.passivity ? "on" : "off");
  kv("haptic steps limited (force, rate or passivity)", std::to_string(limited()));
  kv("haptic energy dissipated by the passivity controller [J]", num(dissipated()));
  if (hp.count > 10 && hp.rate_hz < 0.95 * rate_) problems.push_back("haptic loop below 95% of its rate");
}

}  // namespace deformable_gf
