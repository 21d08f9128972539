#include "server/autonomy/slam/motion_filter.h"

#include <cmath>

namespace youbot::autonomy::slam {

bool MotionFilter::IsSimilar(double time, const Rigid2d& pose) {
  if (last_time_ && time - *last_time_ <= options_.max_time_seconds &&
      (pose.translation() - last_pose_.translation()).norm() <= options_.max_distance_meters &&
      std::abs(NormalizeAngle(pose.rotation() - last_pose_.rotation())) <= options_.max_angle_radians) {
    return true;
  }
  last_time_ = time;
  last_pose_ = pose;
  return false;
}

}  // namespace youbot::autonomy::slam
