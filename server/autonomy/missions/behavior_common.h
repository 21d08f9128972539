// Pieces the behaviours of this folder share.
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_

#include <string>

#include "server/autonomy/autonomy.h"

namespace youbot::autonomy::missions {

// Ends `status` in `state` with `error`: the phase becomes "done", "canceled" or "failed",
// and the fraction 1 on success.
void EndStatus(BehaviorState state, const std::string& error, BehaviorStatus& status);

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_
