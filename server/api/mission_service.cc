#include <chrono>

#include "server/api/services.h"
#include "server/missions/explore_mission.h"
#include "server/missions/identify_tables_mission.h"
#include "server/missions/scripted_drive.h"
#include "server/missions/transfer_objects_mission.h"

namespace youbot::server::api {
namespace {
using Clock = std::chrono::steady_clock;
constexpr auto kPoll = std::chrono::milliseconds(100);

grpc::Status CheckRequestId(const std::string& id) {
  return CheckLength("request_id", id, MissionRunner::kMaxRequestIdBytes);
}

// One end ("source" or "target") of a TransferObjectsRequest: `<end>_kind` (unset or
// UNSPECIFIED keeps *kind's default) or `<end>_table_id`.
grpc::Status ReadTableEnd(const std::string& end, bool has_kind, v1::TableKind value, bool has_id,
                          const std::string& id, const char* kinds, v1::TableKind* kind,
                          std::string* table_id) {
  if (has_kind) {
    if (!v1::TableKind_IsValid(value))
      return Invalid(end + "_kind: unknown value " + std::to_string(value) + "; use " + kinds);
    if (value != v1::TABLE_KIND_UNSPECIFIED) *kind = value;
  }
  if (has_id) {
    if (id.empty())
      return Invalid(end + "_table_id is empty: give a table id from ListTables, or use " + end + "_kind");
    *table_id = id;
  }
  return grpc::Status::OK;
}

grpc::Status CheckId(const std::string& id) {
  if (id.empty()) return Invalid("id is required: the mission id that a start returned");
  return CheckLength("id", id, 128);
}
}  // namespace

grpc::Status MissionServiceImpl::Explore(grpc::ServerContext* ctx, const v1::ExploreRequest* req,
                                         v1::Mission* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRequestId(req->request_id()); !s.ok()) return s;
  if (auto s = CheckRange("max_duration", req->max_duration(), 0, 1e6, "s of sim time (0 = no limit)");
      !s.ok())
    return s;
  const double max_duration = req->max_duration();
  return c_.runner.StartMission(
      v1::EXPLORE, req->request_id(),
      [max_duration] { return std::make_unique<ExploreTask>(max_duration); }, resp);
}

grpc::Status MissionServiceImpl::IdentifyTables(grpc::ServerContext* ctx,
                                                const v1::IdentifyTablesRequest* req,
                                                v1::Mission* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRequestId(req->request_id()); !s.ok()) return s;
  const bool explore_first = req->explore_first();
  if (!explore_first) {
    if (auto s = c_.runner.RequireExploredMap(); !s.ok()) return s;
  }
  return c_.runner.StartMission(
      v1::IDENTIFY_TABLES, req->request_id(),
      [explore_first] { return std::make_unique<IdentifyTablesTask>(explore_first); }, resp);
}

grpc::Status MissionServiceImpl::TransferObjects(grpc::ServerContext* ctx,
                                                 const v1::TransferObjectsRequest* req,
                                                 v1::Mission* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRequestId(req->request_id()); !s.ok()) return s;
  TransferSelection selection;
  if (auto s = ReadTableEnd("source", req->source_case() == v1::TransferObjectsRequest::kSourceKind,
                            req->source_kind(),
                            req->source_case() == v1::TransferObjectsRequest::kSourceTableId,
                            req->source_table_id(), "EASY or HARD", &selection.source_kind,
                            &selection.source_table_id);
      !s.ok())
    return s;
  if (auto s = ReadTableEnd("target", req->target_case() == v1::TransferObjectsRequest::kTargetKind,
                            req->target_kind(),
                            req->target_case() == v1::TransferObjectsRequest::kTargetTableId,
                            req->target_table_id(), "EMPTY", &selection.target_kind,
                            &selection.target_table_id);
      !s.ok())
    return s;
  const bool full_chain = req->full_chain();
  std::vector<autonomy::TableReport> tables;
  const grpc::Status identified = c_.runner.RequireIdentifiedTables(&tables);
  if (auto s = CheckTransferStart(selection, full_chain, identified, tables); !s.ok()) return s;
  return c_.runner.StartMission(
      v1::TRANSFER_OBJECTS, req->request_id(),
      [selection, full_chain] { return std::make_unique<TransferObjectsTask>(selection, full_chain); },
      resp);
}

grpc::Status MissionServiceImpl::ScriptedDrive(grpc::ServerContext* ctx,
                                               const v1::ScriptedDriveRequest* req,
                                               v1::Mission* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckRequestId(req->request_id()); !s.ok()) return s;
  if (auto s = CheckRange("speed_scale", req->speed_scale(), 0, 1, "(0 = 1.0)"); !s.ok()) return s;
  const double scale = req->speed_scale() == 0 ? 1.0 : req->speed_scale();
  return c_.runner.StartMission(
      v1::SCRIPTED_DRIVE, req->request_id(),
      [scale] { return std::make_unique<ScriptedDriveTask>(scale); }, resp);
}

grpc::Status MissionServiceImpl::GetMission(grpc::ServerContext*, const v1::GetMissionRequest* req,
                                            v1::Mission* resp) {
  if (auto s = CheckId(req->id()); !s.ok()) return s;
  return c_.missions.Get(req->id(), resp);
}

grpc::Status MissionServiceImpl::ListMissions(grpc::ServerContext*,
                                              const v1::ListMissionsRequest* req,
                                              v1::ListMissionsResponse* resp) {
  const size_t limit = req->limit() == 0 ? MissionRunner::kDefaultHistory
                                         : std::min<size_t>(req->limit(), MissionRunner::kDefaultHistory);
  for (auto& m : c_.missions.List(limit)) *resp->add_missions() = std::move(m);
  return grpc::Status::OK;
}

grpc::Status MissionServiceImpl::WatchMission(grpc::ServerContext* ctx,
                                              const v1::WatchMissionRequest* req,
                                              grpc::ServerWriter<v1::Mission>* writer) {
  if (auto s = CheckId(req->id()); !s.ok()) return s;
  v1::Mission m;
  if (auto s = c_.missions.Get(req->id(), &m); !s.ok()) return s;
  auto lease = c_.streams.Acquire();
  if (!lease.ok()) return c_.streams.Exhausted();
  uint64_t seen = 0;
  while (!ctx->IsCancelled() && !c_.missions.closed() && !c_.hub.closed()) {
    uint64_t revision = 0;
    if (!c_.missions.WaitChange(req->id(), seen, Clock::now() + kPoll, &m, &revision))
      return {grpc::StatusCode::NOT_FOUND, "mission '" + req->id() + "' left the history"};
    if (revision <= seen) continue;
    seen = revision;
    if (!writer->Write(m)) break;
    if (IsTerminal(m.state())) break;
  }
  return grpc::Status::OK;  // closing a watch never cancels the mission
}

grpc::Status MissionServiceImpl::WaitMission(grpc::ServerContext* ctx,
                                             const v1::WaitMissionRequest* req, v1::Mission* resp) {
  if (auto s = CheckId(req->id()); !s.ok()) return s;
  if (auto s = CheckRange("timeout", req->timeout(), 0, 1e9, "s (0 = the server's limit of 600 s)");
      !s.ok())
    return s;
  const double timeout = req->timeout() == 0 ? kWaitMissionMax : std::min(req->timeout(), kWaitMissionMax);
  v1::Mission m;
  if (auto s = c_.missions.Get(req->id(), &m); !s.ok()) return s;
  auto lease = c_.streams.Acquire();
  if (!lease.ok()) return c_.streams.Exhausted();
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout));
  uint64_t seen = 0;
  while (!IsTerminal(m.state()) && !ctx->IsCancelled() && !c_.missions.closed() &&
         Clock::now() < deadline) {
    uint64_t revision = 0;
    if (!c_.missions.WaitChange(req->id(), seen, std::min(deadline, Clock::now() + kPoll), &m,
                                &revision))
      return {grpc::StatusCode::NOT_FOUND, "mission '" + req->id() + "' left the history"};
    seen = revision;
  }
  *resp = m;
  return grpc::Status::OK;
}

grpc::Status MissionServiceImpl::CancelMission(grpc::ServerContext* ctx,
                                               const v1::CancelMissionRequest* req,
                                               v1::Mission* resp) {
  if (auto s = CheckAuth(c_.auth, ctx); !s.ok()) return s;
  if (auto s = CheckId(req->id()); !s.ok()) return s;
  return c_.runner.CancelMission(req->id(), resp);
}

}  // namespace youbot::server::api
