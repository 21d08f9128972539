#include "server/missions/transfer_objects_mission.h"

#include <algorithm>

#include "server/missions/identify_tables_mission.h"

namespace youbot::server {
namespace {

constexpr size_t kMaxTableIdBytes = 64;
// Shares of progress.fraction per stage of the chain.
constexpr double kExploreWeight = 3.0, kIdentifyWeight = 1.0, kTransferWeight = 4.0;

grpc::Status Invalid(const std::string& m) { return {grpc::StatusCode::INVALID_ARGUMENT, m}; }
grpc::Status Precondition(const std::string& m) {
  return {grpc::StatusCode::FAILED_PRECONDITION, m};
}

autonomy::TableKind ToAutonomy(v1::TableKind kind) {
  switch (kind) {
    case v1::EMPTY: return autonomy::TableKind::kEmpty;
    case v1::EASY: return autonomy::TableKind::kEasy;
    case v1::HARD: return autonomy::TableKind::kHard;
    default: return autonomy::TableKind::kUnknown;
  }
}

std::string KnownIds(const std::vector<autonomy::TableReport>& tables) {
  std::string out;
  for (const auto& t : tables) {
    if (!out.empty()) out += ", ";
    out += "'" + t.id + "' (" + v1::TableKind_Name(ToProto(t.kind)) + ")";
  }
  return out;
}

// One end of the transfer: the table named by id, else the most confident of the kind.
grpc::Status Pick(const char* id_field, const char* kind_field, const std::string& id, v1::TableKind kind,
                  const std::vector<autonomy::TableReport>& tables, const autonomy::TableReport** out) {
  if (!id.empty()) {
    for (const auto& t : tables)
      if (t.id == id) {
        *out = &t;
        return grpc::Status::OK;
      }
    return Invalid(std::string(id_field) + ": no table '" + id +
                   "' in the last identification; known: " + KnownIds(tables) +
                   " (ListTables shows them)");
  }
  const autonomy::TableReport* best = nullptr;
  for (const auto& t : tables)
    if (t.kind == ToAutonomy(kind) && (best == nullptr || t.confidence > best->confidence)) best = &t;
  if (best == nullptr)
    return Precondition(std::string(kind_field) + ": no table was identified as " +
                        v1::TableKind_Name(kind) + " (identified: " + KnownIds(tables) +
                        "); name a table by id, or run IdentifyTables again");
  *out = best;
  return grpc::Status::OK;
}

}  // namespace

grpc::Status ValidateTransferSelection(const TransferSelection& s) {
  if (s.source_table_id.empty() && s.source_kind != v1::EASY && s.source_kind != v1::HARD)
    return Invalid("source_kind must be EASY or HARD (or give source_table_id); got " +
                   (v1::TableKind_IsValid(s.source_kind) ? v1::TableKind_Name(s.source_kind)
                                                         : std::to_string(s.source_kind)));
  if (s.target_table_id.empty() && s.target_kind != v1::EMPTY)
    return Invalid("target_kind must be EMPTY (or give target_table_id); got " +
                   (v1::TableKind_IsValid(s.target_kind) ? v1::TableKind_Name(s.target_kind)
                                                         : std::to_string(s.target_kind)));
  if (s.source_table_id.size() > kMaxTableIdBytes)
    return Invalid("source_table_id must be at most " + std::to_string(kMaxTableIdBytes) + " bytes");
  if (s.target_table_id.size() > kMaxTableIdBytes)
    return Invalid("target_table_id must be at most " + std::to_string(kMaxTableIdBytes) + " bytes");
  return grpc::Status::OK;
}

grpc::Status ResolveTransfer(const TransferSelection& s, const std::vector<autonomy::TableReport>& tables,
                             autonomy::TransferRequest* out) {
  if (tables.empty())
    return Precondition(
        "no tables identified: run IdentifyTables first, or set full_chain in the "
        "TransferObjectsRequest");
  const autonomy::TableReport* source = nullptr;
  const autonomy::TableReport* target = nullptr;
  if (auto st = Pick("source_table_id", "source_kind", s.source_table_id, s.source_kind, tables, &source);
      !st.ok())
    return st;
  if (auto st = Pick("target_table_id", "target_kind", s.target_table_id, s.target_kind, tables, &target);
      !st.ok())
    return st;
  if (source == target)
    return Precondition("source and target are the same table '" + source->id +
                        "'; choose another target_table_id");
  out->source_table_id = source->id;
  out->target_table_id = target->id;
  return grpc::Status::OK;
}

grpc::Status CheckTransferStart(const TransferSelection& selection, bool full_chain,
                                const grpc::Status& identified,
                                const std::vector<autonomy::TableReport>& tables) {
  if (auto st = ValidateTransferSelection(selection); !st.ok()) return st;
  if (!identified.ok()) {
    if (full_chain && identified.error_code() == grpc::StatusCode::FAILED_PRECONDITION)
      return grpc::Status::OK;
    return identified;
  }
  autonomy::TransferRequest request;
  return ResolveTransfer(selection, tables, &request);
}

void ToProto(const std::vector<autonomy::ObjectTransferReport>& objects, v1::TransferObjectsResult* out) {
  out->clear_objects();
  uint32_t moved = 0, failed = 0, standing = 0;
  for (const auto& o : objects) {
    auto* p = out->add_objects();
    p->set_index(static_cast<uint32_t>(std::max(0, o.index)));
    p->set_moved(o.moved);
    p->set_standing(o.moved && o.standing);
    p->set_reason(o.reason);
    p->set_attempts(static_cast<uint32_t>(std::max(0, o.attempts)));
    if (o.spot) {
      p->mutable_placed_at()->set_x(o.spot->x());
      p->mutable_placed_at()->set_y(o.spot->y());
      p->mutable_placed_at()->set_z(o.spot->z());
    }
    if (o.seen) ToProto(*o.seen, p->mutable_seen());
    (o.moved ? moved : failed) += 1;
    standing += o.moved && o.standing ? 1 : 0;
  }
  out->set_moved(moved);
  out->set_standing(standing);
  out->set_failed(failed);
}

void TransferObjectsTask::Start(MissionContext& ctx, v1::Mission& mission) {
  started_ = ctx.sim_time;
  const bool need_tables = ctx.autonomy.tables().empty();
  if (need_tables && !full_chain_) {
    stage_ = Stage::kFailed;
    error_ = "no tables identified: run IdentifyTables first, or set full_chain in the "
             "TransferObjectsRequest";
    return;
  }
  identify_stage_ = need_tables;
  explore_stage_ = need_tables && !ctx.autonomy.explored();
  if (explore_stage_) {
    stage_ = Stage::kExploring;
    ctx.autonomy.StartExplore({});
    mission.set_phase("exploring");
  } else if (identify_stage_) {
    BeginIdentify(ctx, mission);
  } else {
    BeginTransfer(ctx, mission);
  }
}

void TransferObjectsTask::BeginIdentify(MissionContext& ctx, v1::Mission& mission) {
  stage_ = Stage::kIdentifying;
  ctx.autonomy.StartIdentifyTables();
  mission.set_phase("identifying");
}

void TransferObjectsTask::BeginTransfer(MissionContext& ctx, v1::Mission& mission) {
  autonomy::TransferRequest request;
  if (auto st = ResolveTransfer(selection_, ctx.autonomy.tables(), &request); !st.ok()) {
    stage_ = Stage::kFailed;
    error_ = st.error_message();
    return;
  }
  stage_ = Stage::kTransferring;
  route_ = "from table " + request.source_table_id + " to table " + request.target_table_id;
  mission.mutable_progress()->set_detail(route_);
  ctx.autonomy.StartTransferObjects(request);
  mission.set_phase("transferring");
}

double TransferObjectsTask::Fraction(double f) const {
  const double e = explore_stage_ ? kExploreWeight : 0.0;
  const double i = identify_stage_ ? kIdentifyWeight : 0.0;
  const double total = e + i + kTransferWeight;
  f = std::clamp(f, 0.0, 1.0);
  switch (stage_) {
    case Stage::kExploring: return e * f / total;
    case Stage::kIdentifying: return (e + i * f) / total;
    default: return (e + i + kTransferWeight * f) / total;
  }
}

void TransferObjectsTask::CopyTransfer(const autonomy::Autonomy& autonomy, v1::Mission& mission) const {
  const autonomy::TransferProgress p = autonomy.transfer_progress();
  auto* progress = mission.mutable_progress();
  progress->set_item(static_cast<uint32_t>(std::max(0, p.item)));
  progress->set_item_count(static_cast<uint32_t>(std::max(0, p.item_count)));
  progress->set_attempts(static_cast<uint32_t>(std::max(0, p.attempts)));
  progress->set_detail(p.setback.empty() ? route_ : route_ + "; last setback: " + p.setback);
  const auto& objects = autonomy.transfers();
  if (!objects.empty()) ToProto(objects, mission.mutable_transfer_objects());
}

TaskOutcome TransferObjectsTask::Tick(MissionContext& ctx, v1::Mission& mission,
                                      autonomy::CommandFrame& command) {
  auto* progress = mission.mutable_progress();
  progress->set_elapsed(ctx.sim_time - started_);
  if (stage_ == Stage::kFailed) {
    mission.set_error(error_);
    command.base = {};
    return TaskOutcome::kFailed;
  }
  command = ctx.autonomy.Act(ctx.sensors);
  const autonomy::BehaviorStatus& st = ctx.autonomy.status();
  progress->set_distance_travelled(st.distance_travelled);
  if (stage_ == Stage::kExploring || stage_ == Stage::kIdentifying) {
    const bool exploring = stage_ == Stage::kExploring;
    progress->set_fraction(Fraction(st.fraction));
    if (!st.phase.empty()) mission.set_phase((exploring ? "exploring: " : "identifying: ") + st.phase);
    switch (st.state) {
      case autonomy::BehaviorState::kIdle:
      case autonomy::BehaviorState::kRunning:
        return TaskOutcome::kRunning;
      case autonomy::BehaviorState::kSucceeded:
        if (exploring) {
          if (identify_stage_) BeginIdentify(ctx, mission);
          else BeginTransfer(ctx, mission);
        } else {
          // The chain's identification is a result of its own: ListTables and the map
          // serve it from the autonomy.
          BeginTransfer(ctx, mission);
        }
        command.base = {};
        return TaskOutcome::kRunning;  // a failed resolve ends the mission next tick
      case autonomy::BehaviorState::kFailed:
        mission.set_error(std::string(exploring ? "exploring" : "identifying tables") + " failed: " +
                          (st.error.empty() ? "no reason given" : st.error));
        command.base = {};
        return TaskOutcome::kFailed;
      case autonomy::BehaviorState::kCanceled:
        command.base = {};
        return TaskOutcome::kCanceled;
    }
    return TaskOutcome::kRunning;
  }

  // Transferring.
  CopyTransfer(ctx.autonomy, mission);
  double f = st.fraction;
  if (f <= 0.0 && progress->item_count() > 0 && progress->item() > 0)
    f = static_cast<double>(progress->item() - 1) / progress->item_count();
  progress->set_fraction(Fraction(f));
  if (!st.phase.empty()) mission.set_phase(st.phase);
  const TaskOutcome outcome = OutcomeOf(st, "the transfer failed without a reason", mission, command);
  if (outcome == TaskOutcome::kSucceeded && !mission.has_transfer_objects()) mission.mutable_transfer_objects();
  return outcome;
}

void TransferObjectsTask::Stop(autonomy::Autonomy& autonomy) {
  if (!stopped_) autonomy.Cancel();
  stopped_ = true;
}

bool TransferObjectsTask::WindingDown(const autonomy::Autonomy& autonomy) const {
  return stopped_ && !gave_up_wind_down_ && stage_ == Stage::kTransferring &&
         autonomy.status().state == autonomy::BehaviorState::kRunning;
}

void TransferObjectsTask::WindDown(MissionContext& ctx, v1::Mission& mission, autonomy::CommandFrame& command) {
  if (stop_time_ < 0.0) stop_time_ = ctx.sim_time;
  mission.mutable_progress()->set_elapsed(ctx.sim_time - started_);
  if (ctx.sim_time - stop_time_ > kMaxWindDown) {
    gave_up_wind_down_ = true;
    mission.set_error("canceled; the arm did not reach a safe pose within " +
                      std::to_string(static_cast<int>(kMaxWindDown)) + " s of sim time");
    command = {};
    return;
  }
  command = ctx.autonomy.Act(ctx.sensors);
  command.base = {};
  CopyTransfer(ctx.autonomy, mission);
  const autonomy::BehaviorStatus& st = ctx.autonomy.status();
  mission.set_phase("canceling: " + (st.phase.empty() ? std::string("stowing") : st.phase));
}

}  // namespace youbot::server
