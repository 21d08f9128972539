// ExploreTask: the EXPLORE mission, wired to Autonomy::StartExplore/Act/status/Cancel.
#ifndef YOUBOT_SERVER_MISSIONS_EXPLORE_MISSION_H_
#define YOUBOT_SERVER_MISSIONS_EXPLORE_MISSION_H_

#include "server/missions/mission_task.h"

namespace youbot::server {

class ExploreTask : public MissionTask {
 public:
  explicit ExploreTask(double max_duration) : max_duration_(max_duration) {}

  void Start(MissionContext& ctx, v1::Mission& mission) override;
  TaskOutcome Tick(MissionContext& ctx, v1::Mission& mission,
                   autonomy::CommandFrame& command) override;
  void Stop(autonomy::Autonomy& autonomy) override;

 private:
  double max_duration_;
  double started_ = 0.0;
  bool stopped_ = false;
};

}  // namespace youbot::server

#endif  // YOUBOT_SERVER_MISSIONS_EXPLORE_MISSION_H_
