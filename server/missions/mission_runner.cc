#include "server/missions/mission_runner.h"

#include <algorithm>

#include "server/autonomy/manipulation/grasp_planner.h"

namespace youbot::server {
namespace {
// Progress-only changes wake watchers at most this often (wall time).
constexpr auto kProgressNotifyPeriod = std::chrono::milliseconds(100);
// A closed gripper with a wider finger gap than this holds something (the hold check's
// lower bound, manipulation::IsHeld).
const double kHeldGap = autonomy::manipulation::GraspOptions{}.closed_gap + 0.01;
}  // namespace

bool IsTerminal(v1::MissionState state) {
  return state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELED;
}

MissionRunner::MissionRunner(size_t history) : history_(std::max<size_t>(history, 1)) {}
MissionRunner::~MissionRunner() { Close(); }

MissionRunner::Record* MissionRunner::FindLocked(const std::string& id) {
  for (auto& r : records_)
    if (r->mission.id() == id) return r.get();
  return nullptr;
}
const MissionRunner::Record* MissionRunner::FindLocked(const std::string& id) const {
  for (const auto& r : records_)
    if (r->mission.id() == id) return r.get();
  return nullptr;
}

void MissionRunner::TouchLocked(Record& r) {
  ++r.revision;
  ++version_;
  latest_ = r.mission.id();
  cv_.notify_all();
}

void MissionRunner::FinishLocked(Record& r, v1::MissionState state, double sim_time) {
  r.mission.set_state(state);
  r.mission.set_finished_sim_time(sim_time);
  r.task.reset();
  if (active_ == r.mission.id()) active_.clear();
  TouchLocked(r);
}

void MissionRunner::EvictLocked() {
  while (records_.size() > history_) {
    auto it = std::find_if(records_.begin(), records_.end(), [](const auto& r) {
      return IsTerminal(r->mission.state());
    });
    if (it == records_.end()) return;
    if (!(*it)->mission.request_id().empty()) by_request_id_.erase((*it)->mission.request_id());
    records_.erase(it);
  }
}

grpc::Status MissionRunner::Create(v1::MissionKind kind, const std::string& request_id,
                                   std::unique_ptr<MissionTask> task, double sim_time,
                                   v1::Mission* out) {
  std::lock_guard lock(mu_);
  if (!request_id.empty()) {
    auto it = by_request_id_.find(request_id);
    if (it != by_request_id_.end()) {
      if (const Record* r = FindLocked(it->second)) {
        if (r->mission.kind() != kind)
          return {grpc::StatusCode::INVALID_ARGUMENT,
                  "request_id '" + request_id + "' was already used for a " +
                      v1::MissionKind_Name(r->mission.kind()) +
                      " mission; choose a new request_id"};
        *out = r->mission;
        return grpc::Status::OK;
      }
    }
  }
  if (!active_.empty())
    return {grpc::StatusCode::ABORTED,
            "mission " + active_ + " is still running; wait for it or CancelMission first"};
  if (kind == v1::TRANSFER_OBJECTS && holding_)
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "the gripper still holds an object from a stopped mission (emergency stop or cancel); "
            "a transfer would open the gripper and drop it: set it down with SetArmJoints and "
            "SetGripper, or Reset"};
  auto record = std::make_unique<Record>();
  v1::Mission& m = record->mission;
  m.set_id("m" + std::to_string(next_id_++));
  m.set_kind(kind);
  m.set_state(v1::QUEUED);
  m.set_phase("queued");
  m.set_created_sim_time(sim_time);
  m.set_request_id(request_id);
  record->task = std::move(task);
  active_ = m.id();
  if (!request_id.empty()) by_request_id_[request_id] = m.id();
  *out = m;
  records_.push_back(std::move(record));
  TouchLocked(*records_.back());
  EvictLocked();
  return grpc::Status::OK;
}

std::optional<autonomy::CommandFrame> MissionRunner::Tick(MissionContext& ctx) {
  std::lock_guard lock(mu_);
  if (ctx.sim_time < last_tick_time_) mission_closed_gripper_ = false;  // a new world
  last_tick_time_ = ctx.sim_time;
  std::optional<autonomy::CommandFrame> command = TickLocked(ctx);
  if (command && command->gripper_closed) mission_closed_gripper_ = *command->gripper_closed;
  holding_ = mission_closed_gripper_ && ctx.sensors.arm.gripper_opening > kHeldGap;
  return command;
}

std::optional<autonomy::CommandFrame> MissionRunner::TickLocked(MissionContext& ctx) {
  if (active_.empty()) return std::nullopt;
  Record* r = FindLocked(active_);
  if (r == nullptr || !r->task) {
    active_.clear();
    return std::nullopt;
  }
  v1::Mission& m = r->mission;
  if (!r->started) {
    r->started = true;
    m.set_state(v1::RUNNING);
    r->task->Start(ctx, m);
    TouchLocked(*r);
  }
  if (m.state() == v1::CANCELING) {
    // A cancelled task that still brings the robot to a safe state (arm stowing).
    autonomy::CommandFrame command;
    if (r->task->WindingDown(ctx.autonomy)) {
      const std::string phase_before = m.phase();
      r->task->WindDown(ctx, m, command);
      command.base = {};
      if (r->task->WindingDown(ctx.autonomy)) {
        if (m.phase() != phase_before) TouchLocked(*r);
        return command;
      }
    } else {
      r->task->Stop(ctx.autonomy);
    }
    m.set_phase("canceled");
    if (ctx.before_finish) ctx.before_finish();
    FinishLocked(*r, v1::CANCELED, ctx.sim_time);
    command.base = {};
    return command;
  }
  autonomy::CommandFrame command;
  const std::string phase_before = m.phase();
  const TaskOutcome outcome = r->task->Tick(ctx, m, command);
  if (outcome != TaskOutcome::kRunning && ctx.before_finish) ctx.before_finish();
  switch (outcome) {
    case TaskOutcome::kRunning: {
      const auto now = Clock::now();
      if (m.phase() != phase_before || now - r->last_progress_notify >= kProgressNotifyPeriod) {
        r->last_progress_notify = now;
        TouchLocked(*r);
      }
      return command;
    }
    case TaskOutcome::kSucceeded:
      m.mutable_progress()->set_fraction(1.0);
      FinishLocked(*r, v1::SUCCEEDED, ctx.sim_time);
      break;
    case TaskOutcome::kFailed:
      FinishLocked(*r, v1::FAILED, ctx.sim_time);
      break;
    case TaskOutcome::kCanceled:
      FinishLocked(*r, v1::CANCELED, ctx.sim_time);
      break;
  }
  command.base = {};
  return command;
}

grpc::Status MissionRunner::Cancel(const std::string& id, autonomy::Autonomy& autonomy,
                                   double sim_time, const std::string& reason,
                                   v1::Mission* out) {
  std::lock_guard lock(mu_);
  Record* r = FindLocked(id);
  if (r == nullptr)
    return {grpc::StatusCode::NOT_FOUND,
            "no mission with id '" + id + "'; ListMissions shows the known ids"};
  if (!IsTerminal(r->mission.state())) {
    r->mission.set_state(v1::CANCELING);
    r->mission.set_phase("canceling");
    TouchLocked(*r);
    if (r->task) r->task->Stop(autonomy);
    if (!reason.empty()) r->mission.set_error(reason);
    if (r->task && r->started && r->task->WindingDown(autonomy)) {
      // Stays CANCELING; Tick winds the task down and ends it CANCELED.
      r->mission.set_phase("canceling: stowing");
      TouchLocked(*r);
    } else {
      r->mission.set_phase("canceled");
      FinishLocked(*r, v1::CANCELED, sim_time);
    }
  }
  *out = r->mission;
  return grpc::Status::OK;
}

void MissionRunner::EndActive(v1::MissionState state, const std::string& reason,
                              autonomy::Autonomy* autonomy, double sim_time) {
  std::lock_guard lock(mu_);
  if (active_.empty()) return;
  Record* r = FindLocked(active_);
  if (r == nullptr) {
    active_.clear();
    return;
  }
  if (r->task && autonomy != nullptr) r->task->Stop(*autonomy);
  r->mission.set_error(reason);
  r->mission.set_phase(state == v1::FAILED ? "failed" : "canceled");
  FinishLocked(*r, state, sim_time);
}

bool MissionRunner::holding_object() const {
  std::lock_guard lock(mu_);
  return holding_;
}

bool MissionRunner::has_active() const {
  std::lock_guard lock(mu_);
  return !active_.empty();
}

std::string MissionRunner::active_id() const {
  std::lock_guard lock(mu_);
  return active_;
}

grpc::Status MissionRunner::Get(const std::string& id, v1::Mission* out) const {
  std::lock_guard lock(mu_);
  const Record* r = FindLocked(id);
  if (r == nullptr)
    return {grpc::StatusCode::NOT_FOUND,
            "no mission with id '" + id + "'; ListMissions shows the known ids"};
  *out = r->mission;
  return grpc::Status::OK;
}

std::vector<v1::Mission> MissionRunner::List(size_t limit) const {
  std::lock_guard lock(mu_);
  std::vector<v1::Mission> out;
  for (auto it = records_.rbegin(); it != records_.rend() && out.size() < limit; ++it)
    out.push_back((*it)->mission);
  return out;
}

std::optional<v1::Mission> MissionRunner::Latest() const {
  std::lock_guard lock(mu_);
  if (const Record* r = FindLocked(latest_)) return r->mission;
  return std::nullopt;
}

uint64_t MissionRunner::version() const {
  std::lock_guard lock(mu_);
  return version_;
}

bool MissionRunner::WaitChange(const std::string& id, uint64_t seen, Clock::time_point deadline,
                               v1::Mission* out, uint64_t* revision) const {
  std::unique_lock lock(mu_);
  const Record* r = nullptr;
  cv_.wait_until(lock, deadline, [&] {
    r = FindLocked(id);
    return closed_ || r == nullptr || r->revision > seen;
  });
  r = FindLocked(id);
  if (r == nullptr) return false;
  *out = r->mission;
  *revision = r->revision;
  return true;
}

void MissionRunner::Close() {
  std::lock_guard lock(mu_);
  closed_ = true;
  cv_.notify_all();
}

bool MissionRunner::closed() const {
  std::lock_guard lock(mu_);
  return closed_;
}

}  // namespace youbot::server
