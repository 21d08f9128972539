// SafetyLayer: the last word on base motion, computed from raw lidar points only.
//
// It keeps the points of the recent scans near the base, one per memory_resolution cell
// (they also cover the laser's blind rear sector while the base turns and moves), and limits a command so the footprint
// rectangle never comes within `stop_margin` of a point:
//  - translation: along the command's direction, the travel s until the footprint
//    would touch a point (a slab test per point); the speed is capped so that
//    v * latency + v^2 / (2 a) <= s - stop_margin;
//  - rotation: the footprint turned by the angle the base would sweep before stopping
//    must not come closer to a near point than it is now (or than stop_margin);
//    otherwise the yaw rate is zeroed.
// It never adds motion, only removes it.
#ifndef YOUBOT_SERVER_AUTONOMY_CONTROL_SAFETY_LAYER_H_
#define YOUBOT_SERVER_AUTONOMY_CONTROL_SAFETY_LAYER_H_

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::control {

struct SafetyOptions {
  double half_length = 0.285;      // m, footprint half extent along x
  double half_width = 0.18;        // m, along y
  double stop_margin = 0.04;       // m
  double max_deceleration = 1.2;   // m/s^2 the base surely achieves
  double latency = 0.1;            // s between a command and its effect
  double max_yaw_deceleration = 3.0;  // rad/s^2
  double memory_time = 4.0;        // s, points are kept this long
  double memory_range = 1.2;       // m, only points this close to the base are kept
  double memory_resolution = 0.02; // m, one remembered point per cell of this size
  double min_range = 0.05;         // m, shorter readings are ignored
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SafetyOptions, half_length, half_width, stop_margin, max_deceleration,
                                                latency, max_yaw_deceleration, memory_time, memory_range, memory_resolution,
                                                min_range)

struct SafetyReport {
  bool limited = false;            // the command was reduced
  bool blocked = false;            // translation stopped
  double free_travel = 1e9;        // m along the commanded direction
  double nearest = 1e9;            // m from the footprint to the nearest point
};

class SafetyLayer {
 public:
  explicit SafetyLayer(const SafetyOptions& options = {});

  // Stores the scan's hit points (map frame) taken at base pose `pose`.
  void AddScan(const LidarScan& scan, const Eigen::Vector3d& pose, double time);
  // Limits `command` for the base at `pose` (map frame).
  BaseVelocity Limit(const BaseVelocity& command, const Eigen::Vector3d& pose);
  const SafetyReport& report() const { return report_; }
  const SafetyOptions& options() const { return options_; }

  // Travel (m) along the unit direction `u` (base frame) until the footprint touches p,
  // or infinity; 0 when p is already inside.
  static double TravelToContact(const Eigen::Vector2d& p, const Eigen::Vector2d& u, double hx, double hy);
  // Signed distance from p to the footprint rectangle (negative inside).
  static double DistanceToFootprint(const Eigen::Vector2d& p, double hx, double hy);
  // The points near the base in the base frame.
  std::vector<Eigen::Vector2d> PointsInBase(const Eigen::Vector3d& pose) const;

 private:
  struct StoredPoint {
    Eigen::Vector2d point;  // map frame
    double time;
  };
  SafetyOptions options_;
  std::unordered_map<int64_t, StoredPoint> memory_;
  SafetyReport report_;
};

}  // namespace youbot::autonomy::control

#endif  // YOUBOT_SERVER_AUTONOMY_CONTROL_SAFETY_LAYER_H_
