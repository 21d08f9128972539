// MotionFilter: lets a scan into the submaps (and the pose graph) only after the robot
// moved, turned or waited enough since the last one, as Cartographer's
// mapping/internal/motion_filter.h. Keeps the graph small when the robot stands still.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_MOTION_FILTER_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_MOTION_FILTER_H_

#include <optional>

#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct MotionFilterOptions {
  double max_time_seconds = 5.0;
  double max_distance_meters = 0.2;
  double max_angle_radians = 0.0175;  // 1 deg
};

class MotionFilter {
 public:
  explicit MotionFilter(const MotionFilterOptions& options = {}) : options_(options) {}

  // True when (time, pose) is close to the last accepted one, i.e. should be dropped.
  // Otherwise remembers it as the last accepted and returns false.
  bool IsSimilar(double time, const Rigid2d& pose);

 private:
  MotionFilterOptions options_;
  std::optional<double> last_time_;
  Rigid2d last_pose_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_MOTION_FILTER_H_
