// Pieces the behaviours of this folder share.
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_

#include <string>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/control/holonomic_path_follower.h"
#include "server/autonomy/mapping/costmap.h"

namespace youbot::autonomy::missions {

// Ends `status` in `state` with `error`: the phase becomes "done", "canceled" or "failed",
// and the fraction 1 on success.
void EndStatus(BehaviorState state, const std::string& error, BehaviorStatus& status);

// The follower's line check on `costmap` (kept by pointer; it must outlive the check): every
// cell of the line below the inscribed cost, inscribed cells within escape_radius (m) of the
// line's start passing too.
control::HolonomicPathFollower::LineCheck CostmapLineCheck(const mapping::InflationCostmap& costmap,
                                                           double escape_radius);

// A stuck base's back-off: `speed` (m/s) along the unit `direction` (base frame), no turn,
// within `limits` from the `previous` command over `dt` (s).
BaseVelocity BackOffCommand(const Eigen::Vector2d& direction, double speed, const BaseVelocity& previous, double dt,
                            const control::VelocityLimits& limits);

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_BEHAVIOR_COMMON_H_
