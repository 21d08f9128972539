#include "server/missions/explore_mission.h"

#include <algorithm>

namespace youbot::server {

void ExploreTask::Start(MissionContext& ctx, v1::Mission& mission) {
  started_ = ctx.sim_time;
  autonomy::ExploreOptions options;
  options.max_duration = max_duration_;
  ctx.autonomy.StartExplore(options);
  mission.set_phase("starting");
}

TaskOutcome ExploreTask::Tick(MissionContext& ctx, v1::Mission& mission,
                              autonomy::CommandFrame& command) {
  command = ctx.autonomy.Act(ctx.sensors);
  const autonomy::BehaviorStatus& st = ctx.autonomy.status();
  auto* progress = mission.mutable_progress();
  progress->set_fraction(st.fraction);
  progress->set_coverage(st.known_free_area);
  progress->set_distance_travelled(st.distance_travelled);
  progress->set_frontier_count(static_cast<uint32_t>(std::max(0, st.frontier_count)));
  progress->set_elapsed(ctx.sim_time - started_);
  if (!st.phase.empty()) mission.set_phase(st.phase);
  const TaskOutcome outcome = OutcomeOf(st, "exploration failed", mission, command);
  if (outcome == TaskOutcome::kSucceeded) {
    auto* result = mission.mutable_explore();
    result->set_map_version(ctx.autonomy.map_version());
    result->set_explored_area(st.known_free_area);
    result->set_path_length(st.distance_travelled);
    result->set_duration(ctx.sim_time - started_);
  }
  return outcome;
}

void ExploreTask::Stop(autonomy::Autonomy& autonomy) {
  if (!stopped_) autonomy.Cancel();
  stopped_ = true;
}

}  // namespace youbot::server
