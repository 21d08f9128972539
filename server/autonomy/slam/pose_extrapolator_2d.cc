#include "server/autonomy/slam/pose_extrapolator_2d.h"

namespace youbot::autonomy::slam {

Rigid2d PoseExtrapolator2D::Predict(double time, const std::optional<Rigid2d>& odometry,
                                    std::optional<double> yaw) const {
  if (!last_time_) {
    return Rigid2d::Identity();
  }
  Rigid2d delta;
  if (odometry && last_odometry_) {
    delta = last_odometry_->inverse() * (*odometry);
  } else if (previous_time_ && *last_time_ > *previous_time_) {
    // Constant velocity from the last two matched poses.
    const Rigid2d motion = previous_pose_.inverse() * last_pose_;
    const double ratio = (time - *last_time_) / (*last_time_ - *previous_time_);
    delta = Rigid2d(ratio * motion.translation(), ratio * motion.rotation());
  }
  if (yaw && last_yaw_) delta = Rigid2d(delta.translation(), NormalizeAngle(*yaw - *last_yaw_));
  return last_pose_ * delta;
}

void PoseExtrapolator2D::AddPose(double time, const Rigid2d& local_pose, const std::optional<Rigid2d>& odometry,
                                 std::optional<double> yaw) {
  if (last_time_) {
    previous_time_ = last_time_;
    previous_pose_ = last_pose_;
  }
  last_time_ = time;
  last_pose_ = local_pose;
  last_odometry_ = odometry;
  last_yaw_ = yaw;
}

}  // namespace youbot::autonomy::slam
