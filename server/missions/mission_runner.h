// MissionRunner: the one-mission-at-a-time runner behind MissionService and the dashboard.
//
// Records live here (bounded history, newest kept); the sim thread creates, ticks,
// cancels and fails missions; any thread reads them, lists them and waits for changes.
// States go QUEUED -> RUNNING -> SUCCEEDED | FAILED | CANCELED, with CANCELING between
// RUNNING and CANCELED. A client's request_id makes a start idempotent.
//
// Held object: a mission that was stopped with an object in its closed gripper (an
// e-stop while grasping or carrying, a cancel that stowed the object) leaves it there.
// The runner tracks it from what RobotIO shows: the last gripper command a mission gave
// was close, and the measured finger gap is wider than closed on nothing
// (GraspOptions::closed_gap + 1 cm, the hold check's bound). While it holds one, a new
// TransferObjects is refused with FAILED_PRECONDITION (its pick sequence opens the
// gripper first and would drop the object). A new world (the sim clock going back, i.e.
// a Reset) clears it.
#ifndef YOUBOT_SERVER_MISSIONS_MISSION_RUNNER_H_
#define YOUBOT_SERVER_MISSIONS_MISSION_RUNNER_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <grpcpp/support/status.h>

#include "server/missions/mission_task.h"
#include "youbot/v1/mission.pb.h"

namespace youbot::server {

bool IsTerminal(v1::MissionState state);

class MissionRunner {
 public:
  using Clock = std::chrono::steady_clock;
  static constexpr size_t kDefaultHistory = 100;
  static constexpr size_t kMaxRequestIdBytes = 128;

  explicit MissionRunner(size_t history = kDefaultHistory);
  ~MissionRunner();
  MissionRunner(const MissionRunner&) = delete;
  MissionRunner& operator=(const MissionRunner&) = delete;

  // --- sim thread ---
  // Queues a mission. A known request_id returns that mission (same kind) instead;
  // another active mission gives ABORTED.
  grpc::Status Create(v1::MissionKind kind, const std::string& request_id,
                      std::unique_ptr<MissionTask> task, double sim_time, v1::Mission* out);
  // Starts a queued mission and ticks the active one. Returns the tick's command when a
  // mission is driving the robot, nullopt otherwise.
  std::optional<autonomy::CommandFrame> Tick(MissionContext& ctx);
  // Cancels mission `id` (NOT_FOUND when unknown; a terminal mission is returned as is).
  grpc::Status Cancel(const std::string& id, autonomy::Autonomy& autonomy, double sim_time,
                      const std::string& reason, v1::Mission* out);
  // Ends the active mission, if any, as CANCELED or FAILED with `reason`.
  void EndActive(v1::MissionState state, const std::string& reason,
                 autonomy::Autonomy* autonomy, double sim_time);

  // --- any thread ---
  // True while the gripper holds an object a stopped mission left in it (see above).
  bool holding_object() const;
  bool has_active() const;
  std::string active_id() const;
  grpc::Status Get(const std::string& id, v1::Mission* out) const;
  // Newest first, at most `limit`.
  std::vector<v1::Mission> List(size_t limit) const;
  // The mission that changed last (for viewers), if any.
  std::optional<v1::Mission> Latest() const;
  // Grows on every change of any mission.
  uint64_t version() const;
  // Waits until mission `id` has a revision > `seen` (or is gone), the deadline passes or
  // the runner closes. Returns false when unknown. *out/*revision get its latest state.
  bool WaitChange(const std::string& id, uint64_t seen, Clock::time_point deadline,
                  v1::Mission* out, uint64_t* revision) const;
  // Wakes every waiter for shutdown; later waits return at once.
  void Close();
  bool closed() const;

 private:
  struct Record {
    v1::Mission mission;
    uint64_t revision = 1;
    std::unique_ptr<MissionTask> task;
    bool started = false;
    Clock::time_point last_progress_notify{};
  };
  std::optional<autonomy::CommandFrame> TickLocked(MissionContext& ctx);
  Record* FindLocked(const std::string& id);
  const Record* FindLocked(const std::string& id) const;
  void TouchLocked(Record& r);
  void FinishLocked(Record& r, v1::MissionState state, double sim_time);
  void EvictLocked();

  const size_t history_;
  mutable std::mutex mu_;
  mutable std::condition_variable cv_;
  std::deque<std::unique_ptr<Record>> records_;  // oldest first
  std::map<std::string, std::string> by_request_id_;
  std::string active_;  // id of the QUEUED/RUNNING/CANCELING mission, or empty
  std::string latest_;  // id of the last mission that changed
  uint64_t next_id_ = 1;
  uint64_t version_ = 0;
  bool closed_ = false;
  // The held-object tracking (sim thread writes, under mu_).
  bool mission_closed_gripper_ = false;  // the last gripper command of a mission was close
  bool holding_ = false;
  double last_tick_time_ = 0.0;  // sim time of the last Tick: a smaller one is a new world
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_MISSION_RUNNER_H_
