// MissionTask: one kind of mission's behaviour, ticked by the mission runner in the sim thread.
//
// A task sees the autonomy facade and the tick's sensors, writes the base/arm commands
// for the tick, and reports its phase, progress and result into the Mission record.
#ifndef YOUBOT_SERVER_MISSIONS_MISSION_TASK_H_
#define YOUBOT_SERVER_MISSIONS_MISSION_TASK_H_

#include <functional>
#include <string>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/io/robot_io.h"
#include "youbot/v1/mission.pb.h"

namespace youbot::server {

// What a task may use during one control tick. Lives on the sim thread's stack.
struct MissionContext {
  autonomy::Autonomy& autonomy;
  const autonomy::SensorFrame& sensors;
  double sim_time = 0.0;  // s
  // Runs once, in the tick a mission ends, before its end is visible to any reader, so
  // what the mission produced (a map snapshot with the tables) is published first. It runs
  // under the mission runner's lock and must not call the runner.
  std::function<void()> before_finish;
};

enum class TaskOutcome { kRunning, kSucceeded, kFailed, kCanceled };

// The outcome of a behaviour's status: running while idle or running; at a terminal state
// the base command is zeroed, and on failure `mission.error` is the behaviour's error (or
// `default_error` when it gave none). The caller fills the result on kSucceeded.
inline TaskOutcome OutcomeOf(const autonomy::BehaviorStatus& status, const char* default_error,
                             v1::Mission& mission, autonomy::CommandFrame& command) {
  switch (status.state) {
    case autonomy::BehaviorState::kIdle:
    case autonomy::BehaviorState::kRunning: return TaskOutcome::kRunning;
    case autonomy::BehaviorState::kSucceeded: command.base = {}; return TaskOutcome::kSucceeded;
    case autonomy::BehaviorState::kFailed:
      mission.set_error(status.error.empty() ? default_error : status.error);
      command.base = {};
      return TaskOutcome::kFailed;
    case autonomy::BehaviorState::kCanceled: command.base = {}; return TaskOutcome::kCanceled;
  }
  return TaskOutcome::kRunning;
}

class MissionTask {
 public:
  virtual ~MissionTask() = default;
  // Called once, at the first control tick after the mission was queued.
  virtual void Start(MissionContext& ctx, v1::Mission& mission) = 0;
  // Advances one 50 ms tick: fills `command` and updates mission phase/progress/result.
  // On kFailed, `mission.error` says why.
  virtual TaskOutcome Tick(MissionContext& ctx, v1::Mission& mission,
                           autonomy::CommandFrame& command) = 0;
  // Stops the behaviour at once (cancel, e-stop, reset, divergence).
  virtual void Stop(autonomy::Autonomy& autonomy) = 0;
  // After Stop on a cancel: true while the behaviour still needs control ticks to reach a
  // safe state (a transfer stows the arm). The runner then keeps the mission CANCELING and
  // calls WindDown every tick until this turns false. E-stop, reset and divergence do not
  // wait for it.
  virtual bool WindingDown(const autonomy::Autonomy&) const { return false; }
  // One control tick while winding down: the arm/gripper commands and the phase. The
  // runner keeps the base at rest whatever `command` says.
  virtual void WindDown(MissionContext&, v1::Mission&, autonomy::CommandFrame&) {}
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_MISSION_TASK_H_
