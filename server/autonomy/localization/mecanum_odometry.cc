#include "server/autonomy/localization/mecanum_odometry.h"

#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::localization {

Eigen::Vector3d ForwardKinematics(const std::array<double, 4>& w, const MecanumParameters& p) {
  const double r = p.wheel_radius;
  return {r / 4.0 * (w[0] + w[1] + w[2] + w[3]), r / 4.0 * (-w[0] + w[1] + w[2] - w[3]),
          r / (4.0 * (p.lx + p.ly)) * (-w[0] + w[1] - w[2] + w[3])};
}

std::array<double, 4> InverseKinematics(const BaseVelocity& v, const MecanumParameters& p) {
  const double l = p.lx + p.ly;
  const double r = p.wheel_radius;
  return {(v.forward - v.lateral - l * v.yaw_rate) / r, (v.forward + v.lateral + l * v.yaw_rate) / r,
          (v.forward + v.lateral - l * v.yaw_rate) / r, (v.forward - v.lateral + l * v.yaw_rate) / r};
}

MecanumOdometry::MecanumOdometry(const MecanumParameters& parameters) : parameters_(parameters) {}

void MecanumOdometry::Update(const WheelEncoders& encoders) {
  if (!previous_) {
    previous_ = encoders;
    return;
  }
  std::array<double, 4> increments;
  for (int i = 0; i < 4; ++i) increments[i] = encoders.angles[i] - previous_->angles[i];
  const double dt = encoders.stamp - previous_->stamp;
  previous_ = encoders;
  last_delta_ = ExpTwist(ForwardKinematics(increments, parameters_));
  pose_ = Compose(pose_, last_delta_);
  distance_ += last_delta_.head<2>().norm();
  if (dt > 1e-6) {
    const Eigen::Vector3d twist = ForwardKinematics(increments, parameters_) / dt;
    velocity_ = {twist.x(), twist.y(), twist.z()};
  }
}

}  // namespace youbot::autonomy::localization
