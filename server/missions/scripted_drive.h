// ScriptedDrive: the demo mission — forward, sideways, turn, stop — on a fixed timetable.
#ifndef YOUBOT_SERVER_MISSIONS_SCRIPTED_DRIVE_H_
#define YOUBOT_SERVER_MISSIONS_SCRIPTED_DRIVE_H_

#include <memory>
#include <vector>

#include "server/missions/mission_task.h"

namespace youbot::server {

class ScriptedDriveTask : public MissionTask {
 public:
  struct Segment {
    const char* phase;
    autonomy::BaseVelocity velocity;
    double duration;  // s of sim time
  };
  // speed_scale in (0, 1] scales every segment's velocity.
  explicit ScriptedDriveTask(double speed_scale = 1.0);

  void Start(MissionContext& ctx, v1::Mission& mission) override;
  TaskOutcome Tick(MissionContext& ctx, v1::Mission& mission,
                   autonomy::CommandFrame& command) override;
  void Stop(autonomy::Autonomy& autonomy) override {}

  // Sum of every segment's duration, s.
  double total_duration() const;
  const std::vector<Segment>& segments() const { return segments_; }

 private:
  std::vector<Segment> segments_;
  double started_ = 0.0;
  double start_odometry_ = 0.0;
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_SCRIPTED_DRIVE_H_
