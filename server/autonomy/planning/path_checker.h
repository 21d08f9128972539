// Path validity against the costmap: is the rest of a path still clear of obstacles?
// Rasterizes each segment (Bresenham) and looks up the costs: cheap enough for every tick.
#ifndef YOUBOT_SERVER_AUTONOMY_PLANNING_PATH_CHECKER_H_
#define YOUBOT_SERVER_AUTONOMY_PLANNING_PATH_CHECKER_H_

#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/planning/global_planner.h"

namespace youbot::autonomy::planning {

// True when the path from `from` (a point on segment `segment`) to its end crosses no
// cell of cost >= kInscribed, except within `escape_radius` of `from` (where the robot
// stands and may be close to a wall). Checks at most `max_length` metres ahead.
bool PathIsClear(const mapping::InflationCostmap& costmap, const Path& path, size_t segment,
                 const Eigen::Vector2d& from, double escape_radius, double max_length = 1e9);

}  // namespace youbot::autonomy::planning

#endif  // YOUBOT_SERVER_AUTONOMY_PLANNING_PATH_CHECKER_H_
