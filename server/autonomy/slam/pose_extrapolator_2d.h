// PoseExtrapolator2D: predicts the pose of the next scan in the local frame, the prior of
// scan matching (Cartographer's PoseExtrapolator, planar and without IMU integration).
//
// With odometry: the last matched pose composed with the odometry motion since then,
// local_k = local_last * (odom_last^-1 * odom_k). With an absolute yaw (IMU or compass),
// the rotation of that motion is replaced by the change of yaw. Without odometry: the
// last matched velocity, held constant.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_POSE_EXTRAPOLATOR_2D_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_POSE_EXTRAPOLATOR_2D_H_

#include <optional>

#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

class PoseExtrapolator2D {
 public:
  // The predicted local pose at `time` from the odometry pose and yaw at that time.
  Rigid2d Predict(double time, const std::optional<Rigid2d>& odometry, std::optional<double> yaw) const;

  // Records the matched local pose at `time` with the odometry and yaw it was predicted from.
  void AddPose(double time, const Rigid2d& local_pose, const std::optional<Rigid2d>& odometry,
               std::optional<double> yaw);

  bool has_pose() const { return last_time_.has_value(); }
  const Rigid2d& last_pose() const { return last_pose_; }

 private:
  std::optional<double> last_time_;
  Rigid2d last_pose_;
  std::optional<Rigid2d> last_odometry_;
  std::optional<double> last_yaw_;
  std::optional<double> previous_time_;
  Rigid2d previous_pose_;
};

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_POSE_EXTRAPOLATOR_2D_H_
