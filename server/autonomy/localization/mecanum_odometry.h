// MecanumOdometry: dead reckoning from the four wheel encoders of the mecanum base.
//
// Forward kinematics (wheel order FL, FR, RL, RR, a positive angle rolls forward):
//   vx = r/4 (w_fl + w_fr + w_rl + w_rr)
//   vy = r/4 (-w_fl + w_fr + w_rl - w_rr)
//   wz = r/(4 (lx + ly)) (-w_fl + w_fr - w_rl + w_rr)
// The wheel-angle increments of each tick give a body twist, integrated exactly on SE(2)
// (constant twist over the tick), so turns between ticks are not lost.
#ifndef YOUBOT_SERVER_AUTONOMY_LOCALIZATION_MECANUM_ODOMETRY_H_
#define YOUBOT_SERVER_AUTONOMY_LOCALIZATION_MECANUM_ODOMETRY_H_

#include <array>
#include <optional>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::localization {

struct MecanumParameters {
  double wheel_radius = 0.0475;  // m
  double lx = 0.235;             // m, half the wheelbase
  double ly = 0.15;              // m, half the track
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(MecanumParameters, wheel_radius, lx, ly)

// Body twist (vx, vy, wz) from wheel rates (or the body displacement from wheel-angle increments).
Eigen::Vector3d ForwardKinematics(const std::array<double, 4>& wheel, const MecanumParameters& p);
// Wheel rates (rad/s) that produce the body velocity.
std::array<double, 4> InverseKinematics(const BaseVelocity& velocity, const MecanumParameters& p);

class MecanumOdometry {
 public:
  explicit MecanumOdometry(const MecanumParameters& parameters = {});

  // Integrates the encoder increments since the previous reading. The first reading
  // only sets the reference.
  void Update(const WheelEncoders& encoders);

  // Pose in the odometry frame (the pose at the first reading is the origin).
  const Eigen::Vector3d& pose() const { return pose_; }
  // The body displacement of the last update, and the velocity it implies.
  const Eigen::Vector3d& last_delta() const { return last_delta_; }
  const BaseVelocity& velocity() const { return velocity_; }
  double distance_travelled() const { return distance_; }

 private:
  MecanumParameters parameters_;
  std::optional<WheelEncoders> previous_;
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_delta_ = Eigen::Vector3d::Zero();
  BaseVelocity velocity_;
  double distance_ = 0.0;
};

}  // namespace youbot::autonomy::localization

#endif  // YOUBOT_SERVER_AUTONOMY_LOCALIZATION_MECANUM_ODOMETRY_H_
