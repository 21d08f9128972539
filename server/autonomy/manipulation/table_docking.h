// Closed-loop docking around a round table: where the base is relative to the table, the
// dock pose it should reach, and the holonomic command that takes it there.
//
//   * DockBearingOf: the bearing (from the table centre) of the arm's j1 axis for a base
//     pose, the inverse of DockPose's parameter.
//   * DockError: translation and yaw error of a base pose against a dock pose. After each
//     depth scan the behaviour refits the table circle and recomputes the dock pose from it,
//     so the error is measured against the table as seen, not as it was mapped.
//   * OrbitTarget: a dock pose at most `max_step` radians further round the table towards a
//     wanted bearing, so moving between dock poses follows the dock circle (the chord would
//     cut towards the table) and is corrected every tick from the pose estimate.
//   * DockVelocity: a proportional holonomic command (map-frame error rotated into the base
//     frame) with speed and yaw-rate limits, slower when the goal is near.
//   * StagingPose: the dock pose pushed radially outwards, reachable by the global planner
//     (the dock pose itself lies inside the costmap's inflation of the table).
//   * AroundTable: waypoints from one pose next to a table to another (e.g. side-on grasp
//     dock to front-on nudge dock): radially out to `radius` from the centre keeping the
//     yaw, along that circle in steps of at most `step` rad while the yaw turns to the final
//     one (at that radius the turning base clears the table), radially in to the goal.
#ifndef YOUBOT_SERVER_AUTONOMY_MANIPULATION_TABLE_DOCKING_H_
#define YOUBOT_SERVER_AUTONOMY_MANIPULATION_TABLE_DOCKING_H_

#include <cmath>

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/manipulation/arm_kinematics.h"
#include "server/autonomy/manipulation/grasp_planner.h"

namespace youbot::autonomy::manipulation {

struct DockControlOptions {
  double gain = 1.2;             // 1/s, translation
  double yaw_gain = 1.5;         // 1/s
  double max_speed = 0.15;       // m/s
  double min_speed = 0.015;      // m/s while still outside the tolerance
  double max_yaw_rate = 0.5;     // rad/s
  double position_tolerance = 0.01;  // m
  double yaw_tolerance = 0.015;      // rad
  double orbit_step = 0.12;      // rad of bearing per orbit target
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(DockControlOptions, gain, yaw_gain, max_speed, min_speed,
                                                max_yaw_rate, position_tolerance, yaw_tolerance, orbit_step)

struct DockErrorValue {
  double distance = 0.0;  // m, xy
  double yaw = 0.0;       // rad, wrapped, target minus current
  bool within(const DockControlOptions& o) const {
    return distance <= o.position_tolerance && std::abs(yaw) <= o.yaw_tolerance;
  }
};

double DockBearingOf(const TableEstimate& table, const Eigen::Vector3d& base_pose, const ArmGeometry& arm = {});
DockErrorValue DockError(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& dock);
Eigen::Vector3d OrbitTarget(const TableEstimate& table, const Eigen::Vector3d& base_pose, double wanted_bearing,
                            const DockControlOptions& control = {}, const ArmGeometry& arm = {},
                            const DockOptions& dock = {});
BaseVelocity DockVelocity(const Eigen::Vector3d& base_pose, const Eigen::Vector3d& target,
                          const DockControlOptions& options = {});
Eigen::Vector3d StagingPose(const TableEstimate& table, double bearing, double offset, const ArmGeometry& arm = {},
                            const DockOptions& dock = {});
std::vector<Eigen::Vector3d> AroundTable(const TableEstimate& table, const Eigen::Vector3d& from,
                                         const Eigen::Vector3d& to, double radius, double step = 0.3);

}  // namespace youbot::autonomy::manipulation

#endif  // YOUBOT_SERVER_AUTONOMY_MANIPULATION_TABLE_DOCKING_H_
