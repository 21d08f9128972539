// Hub: the sim thread's published snapshots, for every reader thread.
//
// The sim thread publishes immutable snapshots (robot state, sim status, map, body
// poses, scene model, events); readers take shared_ptr copies under a short mutex and
// never see mjData. Each slot has a version and a condition variable to wait on, so a
// stream waits only for the kind it sends. Close() wakes every waiter at shutdown.
#ifndef YOUBOT_SERVER_RUNTIME_HUB_H_
#define YOUBOT_SERVER_RUNTIME_HUB_H_

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "youbot/v1/dashboard.pb.h"
#include "youbot/v1/map.pb.h"
#include "youbot/v1/robot.pb.h"
#include "youbot/v1/simulation.pb.h"

namespace youbot::server {

// One latest-value slot of immutable T.
template <class T>
class Slot {
 public:
  using Ptr = std::shared_ptr<const T>;
  using Clock = std::chrono::steady_clock;

  void Publish(Ptr value) {
    {
      std::lock_guard lock(mu_);
      value_ = std::move(value);
      ++version_;
    }
    cv_.notify_all();
  }
  Ptr Get() const {
    std::lock_guard lock(mu_);
    return value_;
  }
  std::pair<Ptr, uint64_t> GetWithVersion() const {
    std::lock_guard lock(mu_);
    return {value_, version_};
  }
  uint64_t version() const {
    std::lock_guard lock(mu_);
    return version_;
  }
  // Waits for a version > seen, the deadline or `closed`. Returns the latest value/version.
  std::pair<Ptr, uint64_t> WaitNewer(uint64_t seen, Clock::time_point deadline,
                                     const std::atomic<bool>& closed) const {
    std::unique_lock lock(mu_);
    cv_.wait_until(lock, deadline, [&] { return version_ > seen || closed.load(); });
    return {value_, version_};
  }
  void WakeAll() {
    { std::lock_guard lock(mu_); }
    cv_.notify_all();
  }

 private:
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  Ptr value_;
  uint64_t version_ = 0;
};

class Hub {
 public:
  Slot<v1::RobotState> state;
  Slot<v1::SimulationStatus> status;
  Slot<v1::MapSnapshot> map;       // nullptr until the autonomy has a map
  Slot<v1::BodyPoses> poses;
  Slot<v1::SceneModel> scene;      // once per reset

  // Server events (mission changes, e-stops, resets, errors), bounded.
  void PushEvent(v1::ServerEvent event);
  // Events with sequence > after, oldest first; *last gets the newest sequence.
  std::vector<v1::ServerEvent> EventsSince(uint64_t after, uint64_t* last) const;
  uint64_t event_seq() const;

  // Dashboard viewers connected (set by the gateway, reported in the status).
  std::atomic<uint32_t> viewers{0};

  void Close();
  bool closed() const { return closed_.load(); }
  const std::atomic<bool>& closed_flag() const { return closed_; }

 private:
  static constexpr size_t kMaxEvents = 256;
  mutable std::mutex events_mu_;
  std::deque<std::pair<uint64_t, v1::ServerEvent>> events_;
  uint64_t event_seq_ = 0;
  std::atomic<bool> closed_{false};
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_RUNTIME_HUB_H_
