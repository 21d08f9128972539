// IdentifyTablesTask: the IDENTIFY_TABLES mission, wired to Autonomy::StartIdentifyTables/
// Act/status/tables/Cancel. With explore_first it explores the house first when the map
// is not explored yet; without it, an unexplored map fails the mission with a message
// that says to explore.
#ifndef YOUBOT_SERVER_MISSIONS_IDENTIFY_TABLES_MISSION_H_
#define YOUBOT_SERVER_MISSIONS_IDENTIFY_TABLES_MISSION_H_

#include <vector>

#include "server/missions/mission_task.h"

namespace youbot::server {

class IdentifyTablesTask : public MissionTask {
 public:
  explicit IdentifyTablesTask(bool explore_first) : explore_first_(explore_first) {}

  void Start(MissionContext& ctx, v1::Mission& mission) override;
  TaskOutcome Tick(MissionContext& ctx, v1::Mission& mission, autonomy::CommandFrame& command) override;
  void Stop(autonomy::Autonomy& autonomy) override;

 private:
  bool explore_first_;
  bool exploring_ = false;
  bool unexplored_ = false;
  double started_ = 0.0;
  bool stopped_ = false;
};

// A table kind as the API's TableKind (kUnknown -> TABLE_KIND_UNSPECIFIED).
v1::TableKind ToProto(autonomy::TableKind kind);

// A table report as the API's TableObservation.
void ToProto(const autonomy::TableReport& table, v1::TableObservation* out);
// An object estimate as the API's ObservedObject (map frame).
void ToProto(const autonomy::ObservedObjectReport& object, v1::ObservedObject* out);

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_IDENTIFY_TABLES_MISSION_H_
