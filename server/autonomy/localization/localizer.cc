#include "server/autonomy/localization/localizer.h"

#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::localization {

Localizer::Localizer(LocalizationMode mode, const LocalizerOptions& options)
    : mode_(mode), options_(options), odometry_(options.kinematics) {}

void Localizer::Update(const SensorFrame& sensors) {
  const Eigen::Vector3d odom_before = odometry_.pose();
  odometry_.Update(sensors.wheels);
  const Eigen::Vector3d delta = Between(odom_before, odometry_.pose());
  const auto& gps = sensors.gps;
  const bool use_gps = mode_ != LocalizationMode::kNone;
  if (!initialized_) {
    initialized_ = true;
    if (use_gps && gps.position && gps.yaw) {
      map_in_world_ = Eigen::Vector3d(gps.position->x(), gps.position->y(), *gps.yaw);
    }
    estimate_.pose.setZero();
  } else {
    estimate_.pose = Compose(estimate_.pose, delta);
    const double drift = options_.odometry_drift * delta.head<2>().norm();
    estimate_.covariance.diagonal() += Eigen::Vector3d(drift * drift, drift * drift, 0.25 * drift * drift);
  }
  if (use_gps && map_in_world_) {
    const double yaw_var = options_.gps_yaw_stddev * options_.gps_yaw_stddev;
    const double pos_var = options_.gps_position_stddev * options_.gps_position_stddev;
    if (gps.yaw) {
      estimate_.pose.z() = NormalizeAngle(*gps.yaw - map_in_world_->z());
      estimate_.covariance(2, 2) = yaw_var;
    }
    if (gps.position) {
      const Eigen::Vector3d world(gps.position->x(), gps.position->y(), 0.0);
      const Eigen::Vector3d in_map = Between(*map_in_world_, world);
      estimate_.pose.head<2>() = in_map.head<2>();
      estimate_.covariance(0, 0) = estimate_.covariance(1, 1) = pos_var;
    }
  }
  estimate_.stamp = sensors.time;
  estimate_.velocity = odometry_.velocity();
}

}  // namespace youbot::autonomy::localization
