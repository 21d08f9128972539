#include "server/missions/scripted_drive.h"

#include <algorithm>
#include <cmath>

namespace youbot::server {

ScriptedDriveTask::ScriptedDriveTask(double speed_scale) {
  const double s = std::clamp(speed_scale, 0.01, 1.0);
  segments_ = {
      {"forward", {0.3 * s, 0.0, 0.0}, 2.0},
      {"sideways", {0.0, 0.2 * s, 0.0}, 2.0},
      {"turn", {0.0, 0.0, 0.6 * s}, 2.0},
      {"settle", {0.0, 0.0, 0.0}, 0.5},
  };
}

double ScriptedDriveTask::total_duration() const {
  double t = 0.0;
  for (const auto& seg : segments_) t += seg.duration;
  return t;
}

void ScriptedDriveTask::Start(MissionContext& ctx, v1::Mission& mission) {
  started_ = ctx.sim_time;
  mission.set_phase(segments_.front().phase);
}

TaskOutcome ScriptedDriveTask::Tick(MissionContext& ctx, v1::Mission& mission,
                                    autonomy::CommandFrame& command) {
  const double elapsed = ctx.sim_time - started_;
  const double total = total_duration();
  auto* progress = mission.mutable_progress();
  progress->set_elapsed(elapsed);
  progress->set_fraction(std::clamp(elapsed / total, 0.0, 1.0));
  progress->set_item_count(static_cast<uint32_t>(segments_.size()));
  double t = 0.0;
  for (size_t i = 0; i < segments_.size(); ++i) {
    t += segments_[i].duration;
    if (elapsed < t) {
      command.base = segments_[i].velocity;
      mission.set_phase(segments_[i].phase);
      progress->set_item(static_cast<uint32_t>(i + 1));
      return TaskOutcome::kRunning;
    }
  }
  command.base = {};
  mission.set_phase("done");
  progress->set_fraction(1.0);
  progress->set_item(static_cast<uint32_t>(segments_.size()));
  return TaskOutcome::kSucceeded;
}

}  // namespace youbot::server
