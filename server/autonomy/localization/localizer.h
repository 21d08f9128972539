// Localizer: the robot's pose in the map frame, per localization mode.
//
// The map frame is the robot's pose at the first Update: with GPS, the world pose then;
// without, the odometry origin. Later SLAM modes keep this convention.
//   kGpsAlways   pose = GPS position and yaw, mapped into the map frame.
//   kGpsPeriodic yaw from GPS; position from the last fix plus odometry since.
//   kNone        odometry only (SLAM replaces this).
// Odometry is integrated every tick in every mode.
#ifndef YOUBOT_SERVER_AUTONOMY_LOCALIZATION_LOCALIZER_H_
#define YOUBOT_SERVER_AUTONOMY_LOCALIZATION_LOCALIZER_H_

#include <optional>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/localization/mecanum_odometry.h"

namespace youbot::autonomy::localization {

struct LocalizerOptions {
  MecanumParameters kinematics;
  double gps_position_stddev = 0.01;  // m
  double gps_yaw_stddev = 0.005;      // rad
  double odometry_drift = 0.02;       // stddev per metre travelled, m/m
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(LocalizerOptions, kinematics, gps_position_stddev, gps_yaw_stddev,
                                                odometry_drift)

class Localizer {
 public:
  Localizer(LocalizationMode mode, const LocalizerOptions& options = {});

  void Update(const SensorFrame& sensors);

  const PoseEstimate& estimate() const { return estimate_; }
  const MecanumOdometry& odometry() const { return odometry_; }
  // The map frame's pose in the world frame, once known (GPS at the first Update).
  const std::optional<Eigen::Vector3d>& map_in_world() const { return map_in_world_; }
  bool initialized() const { return initialized_; }

 private:
  LocalizationMode mode_;
  LocalizerOptions options_;
  MecanumOdometry odometry_;
  PoseEstimate estimate_;
  std::optional<Eigen::Vector3d> map_in_world_;
  bool initialized_ = false;
};

}  // namespace youbot::autonomy::localization

#endif  // YOUBOT_SERVER_AUTONOMY_LOCALIZATION_LOCALIZER_H_
