// TransferObjectsTask: the TRANSFER_OBJECTS mission, wired to Autonomy::StartTransferObjects/
// Act/status/transfers/transfer_progress/Cancel, and, for the full chain, to StartExplore
// and StartIdentifyTables first.
//
// Steps:
//  1. Stages. With full_chain, an unexplored map is explored first and a map without
//     identified tables is identified first; each stage shows in the phase ("exploring:
//     <phase>", "identifying: <phase>") and owns a share of progress.fraction. Without
//     full_chain, missing tables fail the mission (the RPC checks this before queuing).
//  2. Resolve. The source (EASY by default, HARD, or a table id) and the target (EMPTY by
//     default, or a table id) are looked up in the last identification
//     (Autonomy::tables()): ResolveTransfer names the field that does not match.
//  3. Transfer. The behaviour's phase, object n of N and grasp attempts are copied into
//     the mission every tick; its per-object outcomes become TransferObjectsResult.
//  4. Cancel. When the behaviour still needs ticks after Cancel (it stows the arm), the
//     mission stays CANCELING with phase "canceling: <phase>" and the base at rest, until
//     the behaviour stops or kMaxWindDown of sim time passed; then CANCELED.
#ifndef YOUBOT_SERVER_MISSIONS_TRANSFER_OBJECTS_MISSION_H_
#define YOUBOT_SERVER_MISSIONS_TRANSFER_OBJECTS_MISSION_H_

#include <string>
#include <vector>

#include <grpcpp/support/status.h>

#include "server/missions/mission_task.h"
#include "youbot/v1/common.pb.h"

namespace youbot::server {

// Which tables a TransferObjects request names. A non-empty id wins over the kind.
struct TransferSelection {
  v1::TableKind source_kind = v1::EASY;  // EASY or HARD
  std::string source_table_id;
  v1::TableKind target_kind = v1::EMPTY;  // EMPTY
  std::string target_table_id;
};

// Checks what needs no tables: the kinds allowed in each field and the id lengths.
// INVALID_ARGUMENT naming the field otherwise.
grpc::Status ValidateTransferSelection(const TransferSelection& selection);

// Looks the selection up in `tables` (the last identification). An id no table has is
// INVALID_ARGUMENT (naming the field and the known ids); a kind no table has, no tables
// at all, or the same table for source and target is FAILED_PRECONDITION. When several
// tables have the kind asked for, the most confident one is taken.
grpc::Status ResolveTransfer(const TransferSelection& selection,
                             const std::vector<autonomy::TableReport>& tables,
                             autonomy::TransferRequest* out);

// What a start (RPC or dashboard) checks before queuing the mission, given `identified`,
// the answer of SimRunner::RequireIdentifiedTables, and the tables it copied: the
// selection is valid, and it resolves against the tables, or, with full_chain and no
// tables yet, the mission identifies them first and resolves then.
grpc::Status CheckTransferStart(const TransferSelection& selection, bool full_chain,
                                const grpc::Status& identified,
                                const std::vector<autonomy::TableReport>& tables);

// The behaviour's per-object outcomes as the API's result.
void ToProto(const std::vector<autonomy::ObjectTransferReport>& objects,
             v1::TransferObjectsResult* out);

class TransferObjectsTask : public MissionTask {
 public:
  // Sim time a cancelled transfer may take to reach a safe state (arm stowed).
  static constexpr double kMaxWindDown = 30.0;  // s

  TransferObjectsTask(TransferSelection selection, bool full_chain)
      : selection_(std::move(selection)), full_chain_(full_chain) {}

  void Start(MissionContext& ctx, v1::Mission& mission) override;
  TaskOutcome Tick(MissionContext& ctx, v1::Mission& mission, autonomy::CommandFrame& command) override;
  void Stop(autonomy::Autonomy& autonomy) override;
  bool WindingDown(const autonomy::Autonomy& autonomy) const override;
  void WindDown(MissionContext& ctx, v1::Mission& mission, autonomy::CommandFrame& command) override;

 private:
  enum class Stage { kExploring, kIdentifying, kTransferring, kFailed };

  void BeginIdentify(MissionContext& ctx, v1::Mission& mission);
  void BeginTransfer(MissionContext& ctx, v1::Mission& mission);
  // progress.fraction for `stage_fraction` of the current stage.
  double Fraction(double stage_fraction) const;
  // Copies the behaviour's transfer progress and outcomes into the mission.
  void CopyTransfer(const autonomy::Autonomy& autonomy, v1::Mission& mission) const;

  TransferSelection selection_;
  bool full_chain_;
  Stage stage_ = Stage::kTransferring;
  bool explore_stage_ = false;   // the chain explores
  bool identify_stage_ = false;  // the chain identifies
  std::string error_;            // why the mission fails before the transfer starts
  std::string route_;            // "from table A to table B", the progress detail
  double started_ = 0.0;
  bool stopped_ = false;
  double stop_time_ = -1.0;      // sim time of Stop, once ticked
  bool gave_up_wind_down_ = false;
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_TRANSFER_OBJECTS_MISSION_H_
