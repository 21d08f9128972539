#include "server/missions/identify_tables_mission.h"

#include <algorithm>

namespace youbot::server {
v1::TableKind ToProto(autonomy::TableKind kind) {
  switch (kind) {
    case autonomy::TableKind::kEmpty: return v1::EMPTY;
    case autonomy::TableKind::kEasy: return v1::EASY;
    case autonomy::TableKind::kHard: return v1::HARD;
    default: return v1::TABLE_KIND_UNSPECIFIED;
  }
}

namespace {

v1::ObjectShape ToProto(autonomy::ObjectShapeGuess shape) {
  switch (shape) {
    case autonomy::ObjectShapeGuess::kBox: return v1::BOX;
    case autonomy::ObjectShapeGuess::kCylinder: return v1::CYLINDER;
    default: return v1::OBJECT_SHAPE_UNSPECIFIED;
  }
}

}  // namespace

void ToProto(const autonomy::TableReport& t, v1::TableObservation* out) {
  out->set_id(t.id);
  out->set_x(t.center.x());
  out->set_y(t.center.y());
  out->set_radius(t.radius);
  out->set_kind(ToProto(t.kind));
  out->set_confidence(t.confidence);
  for (const auto& o : t.objects) ToProto(o, out->add_objects());
}

void ToProto(const autonomy::ObservedObjectReport& o, v1::ObservedObject* out) {
  out->set_x(o.center.x());
  out->set_y(o.center.y());
  out->set_z(o.center.z());
  out->mutable_size()->set_x(o.size.x());
  out->mutable_size()->set_y(o.size.y());
  out->mutable_size()->set_z(o.size.z());
  out->set_shape(ToProto(o.shape));
  out->set_yaw(o.yaw);
}

void IdentifyTablesTask::Start(MissionContext& ctx, v1::Mission& mission) {
  started_ = ctx.sim_time;
  if (!ctx.autonomy.explored() && !explore_first_) {
    unexplored_ = true;
    return;
  }
  if (!ctx.autonomy.explored()) {
    exploring_ = true;
    ctx.autonomy.StartExplore({});
    mission.set_phase("exploring");
    return;
  }
  ctx.autonomy.StartIdentifyTables();
  mission.set_phase("detecting");
}

TaskOutcome IdentifyTablesTask::Tick(MissionContext& ctx, v1::Mission& mission, autonomy::CommandFrame& command) {
  if (unexplored_) {
    mission.set_error("no explored map: run Explore first, or call IdentifyTables with explore_first");
    command.base = {};
    return TaskOutcome::kFailed;
  }
  command = ctx.autonomy.Act(ctx.sensors);
  const autonomy::BehaviorStatus& st = ctx.autonomy.status();
  auto* progress = mission.mutable_progress();
  progress->set_elapsed(ctx.sim_time - started_);
  progress->set_distance_travelled(st.distance_travelled);
  if (exploring_) {
    progress->set_fraction(0.5 * st.fraction);
    if (!st.phase.empty()) mission.set_phase("exploring: " + st.phase);
    if (st.state == autonomy::BehaviorState::kSucceeded) {
      exploring_ = false;
      ctx.autonomy.StartIdentifyTables();
      mission.set_phase("detecting");
      return TaskOutcome::kRunning;
    }
  } else {
    progress->set_fraction(explore_first_ ? 0.5 + 0.5 * st.fraction : st.fraction);
    progress->set_item_count(3);
    progress->set_item(static_cast<uint32_t>(std::max(0, st.frontier_count)));
    if (!st.phase.empty()) mission.set_phase(st.phase);
  }
  const TaskOutcome outcome = OutcomeOf(st, "table identification failed", mission, command);
  if (outcome == TaskOutcome::kSucceeded) {
    auto* result = mission.mutable_identify_tables();
    for (const auto& t : ctx.autonomy.tables()) ToProto(t, result->add_tables());
  }
  return outcome;
}

void IdentifyTablesTask::Stop(autonomy::Autonomy& autonomy) {
  if (!stopped_) autonomy.Cancel();
  stopped_ = true;
}

}  // namespace youbot::server
