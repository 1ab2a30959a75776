// The haptic loop (thesis 4.1): a thread at a fixed rate (1 kHz by default) that renders
// the force on every tool from the local buffer model only, f(p) = f0 - K (p - p0),
// with the tools' latest poses, through HapticRenderer (extrapolation clamp, blending of
// model switches, stale-pose fade, passivity, force-rate and force limits).
// Realtime-safe: fixed-size storage, seqlocks for its inputs, a lock-free ring for its
// outputs; a second thread does the (blocking) publishing. No ROS: the node adapts it.
// One step is also callable on its own with a given time (step(), drain_once()), so that
// its behaviour is tested on a fake clock without threads.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "deformable_gf/contact/haptic_renderer.h"
#include "deformable_gf/realtime/loop_stats.h"
#include "deformable_gf/realtime/seqlock.h"

namespace deformable_gf {

struct ToolPose {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();   ///< tool origin, object frame [m]
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  ///< tool-to-object rotation
  bool valid = false;
  long long received_ns = 0;  ///< steady clock when the pose arrived (set by set_pose)
};

/// One rendered step: wrench on each tool in its own frame about its origin.
struct HapticOutput {
  long long wall_ns = 0;  ///< system clock at the step
  int num_tools = 0;
  std::array<Eigen::Vector3d, kMaxHapticTools> force{}, torque{};
};

class HapticLoop {
 public:
  using Publish = std::function<void(const HapticOutput&)>;
  /// Throws std::invalid_argument for a rate outside (0, 20000] Hz or invalid options.
  HapticLoop(double rate_hz, const HapticRenderOptions& options, Publish publish);
  ~HapticLoop() { stop(); }
  HapticLoop(const HapticLoop&) = delete;
  HapticLoop& operator=(const HapticLoop&) = delete;

  void start();
  void stop();
  void set_buffer(const HapticBuffer& b) { buffer_.write(b); }
  /// The extrapolation clamp [m] from the next step on: the node sets it from each model
  /// it loads (about one mean edge), so a smaller object is not extrapolated as far as the
  /// one the loop started with. Throws std::invalid_argument unless positive and finite.
  void set_max_extrapolation(double m);
  /// A newly loaded model's buffer and clamp together; a refused clamp changes neither.
  void set_model(const HapticBuffer& b, double max_extrapolation) {
    set_max_extrapolation(max_extrapolation);
    set_buffer(b);
  }
  double max_extrapolation() const { return max_extrapolation_.load(std::memory_order_relaxed); }
  /// One writer per tool (its pose source). Stamps the pose with its arrival time: a
  /// tool whose last pose is older than the options' pose_timeout is stale.
  void set_pose(int tool, ToolPose pose) {
    set_pose(tool, pose, std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::steady_clock::now().time_since_epoch()).count());
  }
  /// As above with the arrival time given [ns, the clock step() is given].
  void set_pose(int tool, ToolPose pose, long long received_ns) {
    pose.received_ns = received_ns;
    poses_[tool].write(pose);
  }

  /// One step at time `now_ns` [steady clock, ns], `dt` [s] after the previous one: reads
  /// the inputs, renders, queues the output. What the loop thread runs at every tick; call
  /// it directly only while the loop is not started. Allocates nothing.
  void step(long long now_ns, double dt);
  /// Publishes the queued outputs on the calling thread (what the publishing thread does).
  void drain_once();
  bool stale(int tool) const { return stale_[tool].load(std::memory_order_relaxed); }
  long limited() const { return limited_.load(); }  ///< steps where a safety limit changed a force
  double dissipated() const { return dissipated_.load(); }  ///< [J] removed by the passivity controller

  double rate() const { return rate_; }
  LoopStats& step_stats() { return step_stats_; }      ///< compute time per step
  LoopStats& period_stats() { return period_stats_; }  ///< wake-up to wake-up
  long overruns() const { return overruns_.load(); }   ///< steps that missed their slot
  long dropped() const { return dropped_.load(); }     ///< outputs the publisher could not keep up with
  bool realtime_priority() const { return rt_prio_; }
  /// Rates, periods, step times, overruns and safety settings as named values appended to
  /// `values`; a loop below 95% of its rate appends a problem.
  void diagnostics(std::vector<std::pair<std::string, std::string>>& values, std::vector<std::string>& problems);

 private:
  void run();
  void drain();

  double rate_;
  HapticRenderOptions options_;
  Publish publish_;
  SeqLock<HapticBuffer> buffer_;
  std::array<SeqLock<ToolPose>, kMaxHapticTools> poses_;
  static constexpr size_t kRing = 1024;
  std::array<HapticOutput, kRing> ring_{};
  std::atomic<size_t> head_{0}, tail_{0};
  std::atomic<bool> running_{false};
  std::atomic<long> overruns_{0}, dropped_{0}, limited_{0};
  std::atomic<double> dissipated_{0};
  std::atomic<double> max_extrapolation_;
  std::array<std::atomic<bool>, kMaxHapticTools> stale_{};
  std::mutex wake_mutex_;
  std::condition_variable wake_;
  std::thread loop_thread_, publish_thread_;
  LoopStats step_stats_, period_stats_;
  bool rt_prio_ = false;
  // the step's state, owned by whichever thread calls step() (the loop thread once started)
  HapticBuffer buf_, scratch_;
  HapticRenderer renderer_;
  std::array<Eigen::Vector3d, kMaxHapticTools> p_{}, f_{}, tau_{};
  std::array<double, kMaxHapticTools> age_{};
  std::array<ToolPose, kMaxHapticTools> pose_{};
};

}  // namespace deformable_gf
