#include "server/autonomy/missions/behavior_common.h"

#include <cmath>

#include "server/autonomy/planning/grid_search.h"

namespace youbot::autonomy::missions {

void EndStatus(BehaviorState state, const std::string& error, BehaviorStatus& status) {
  status.state = state;
  status.error = error;
  status.phase = state == BehaviorState::kSucceeded ? "done" : state == BehaviorState::kCanceled ? "canceled" : "failed";
  if (state == BehaviorState::kSucceeded) status.fraction = 1.0;
}

control::HolonomicPathFollower::LineCheck CostmapLineCheck(const mapping::InflationCostmap& costmap,
                                                           double escape_radius) {
  const mapping::InflationCostmap* map = &costmap;
  return [map, escape_radius](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const auto& g = map->geometry();
    return planning::LineOfSight(*map, g.CellAt(a), g.CellAt(b), mapping::InflationCostmap::kInscribed - 1,
                                 g.CellAt(a), static_cast<int>(std::ceil(escape_radius / g.resolution)));
  };
}

BaseVelocity BackOffCommand(const Eigen::Vector2d& direction, double speed, const BaseVelocity& previous, double dt,
                            const control::VelocityLimits& limits) {
  return control::LimitVelocity({direction.x() * speed, direction.y() * speed, 0.0}, previous, dt, limits);
}

}  // namespace youbot::autonomy::missions
