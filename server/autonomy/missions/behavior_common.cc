#include "server/autonomy/missions/behavior_common.h"

namespace youbot::autonomy::missions {

void EndStatus(BehaviorState state, const std::string& error, BehaviorStatus& status) {
  status.state = state;
  status.error = error;
  status.phase = state == BehaviorState::kSucceeded ? "done" : state == BehaviorState::kCanceled ? "canceled" : "failed";
  if (state == BehaviorState::kSucceeded) status.fraction = 1.0;
}

}  // namespace youbot::autonomy::missions
