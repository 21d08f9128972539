// SafetyLayer: the last word on base motion, computed from raw lidar points only.
//
// It works in a frame that does not jump (the wheel-odometry frame: GPS fixes and SLAM
// corrections would shift remembered points) and keeps the hit points of recent scans
// near the base, one per memory_resolution cell. A remembered point stays until a later
// ray passes through it (it was not there, or it moved), until it is farther than
// memory_range from the base, or after memory_time; points outside the laser's field of
// view (its blind rear sector) or hidden behind nearer hits are kept, so the base does not
// forget a wall it is backing or turning towards. A command is limited so the footprint
// rectangle never comes within `stop_margin` of a point:
//  - translation: along the command's direction, the travel s until the footprint would
//    come within stop_margin of a point ahead, or the footprint grown by pass_margin
//    would touch a point it passes by (slab tests per point); the speed is capped so that
//    max(v, v_last) * latency + v^2 / (2 a) <= s (v_last: the speed it let through on
//    the last call, which the base keeps during the latency; call it once per tick); a
//    point already within pass_margin stops any motion that brings the footprint closer
//    to it (motion away or along stays free);
//  - rotation: the footprint turned by the angle the base would sweep before stopping
//    (while also translating as allowed) must not come closer to a near point than the
//    translation alone brings it (or than stop_margin); otherwise the yaw rate is zeroed.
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
  double stop_margin = 0.04;       // m kept from a point straight ahead
  double pass_margin = 0.02;       // m kept from a point passed by
  double max_deceleration = 1.2;   // m/s^2 the base surely achieves
  double latency = 0.15;           // s between a command and its effect (a tick and a half)
  double max_yaw_deceleration = 3.0;  // rad/s^2
  double memory_time = 60.0;       // s, points are kept at most this long
  double memory_range = 2.5;       // m, only points this close to the base are kept
  double memory_resolution = 0.02; // m, one remembered point per cell of this size
  double min_range = 0.05;         // m, shorter readings are ignored
  double clear_tolerance = 0.06;   // m, a ray this much longer than a point's range clears it
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SafetyOptions, half_length, half_width, stop_margin, pass_margin,
                                                max_deceleration,
                                                latency, max_yaw_deceleration, memory_time, memory_range, memory_resolution,
                                                min_range, clear_tolerance)

struct SafetyReport {
  bool limited = false;            // the command was reduced
  bool blocked = false;            // translation stopped
  bool turn_blocked = false;       // rotation stopped
  double free_travel = 1e9;        // m along the commanded direction
  double nearest = 1e9;            // m from the footprint to the nearest point
};

class SafetyLayer {
 public:
  explicit SafetyLayer(const SafetyOptions& options = {});

  // Stores the scan's hit points taken at base pose `pose` (safety frame) and forgets
  // remembered points the scan's rays pass through.
  void AddScan(const LidarScan& scan, const Eigen::Vector3d& pose, double time);
  // Limits `command` for the base at `pose` (safety frame).
  BaseVelocity Limit(const BaseVelocity& command, const Eigen::Vector3d& pose);
  const SafetyReport& report() const { return report_; }
  const SafetyOptions& options() const { return options_; }
  // The base pose of the last AddScan or Limit (safety frame).
  const Eigen::Vector3d& pose() const { return pose_; }
  size_t memory_size() const { return memory_.size(); }
  void Clear() { memory_.clear(); }

  // Travel (m) along the unit direction `u` (base frame) until the footprint touches p,
  // or infinity; 0 when p is already inside.
  static double TravelToContact(const Eigen::Vector2d& p, const Eigen::Vector2d& u, double hx, double hy);
  // Signed distance from p to the footprint rectangle (negative inside).
  static double DistanceToFootprint(const Eigen::Vector2d& p, double hx, double hy);
  // The remembered points near the base at `pose` (safety frame), in the base frame.
  std::vector<Eigen::Vector2d> PointsInBase(const Eigen::Vector3d& pose) const;
  // The same at the last pose.
  std::vector<Eigen::Vector2d> PointsInBase() const { return PointsInBase(pose_); }
  // The unit direction (base frame) straight away from the remembered point nearest the
  // footprint at the last pose, or `fallback` normalised when no point is remembered
  // (-x when `fallback` is zero): where a stuck base backs off to.
  Eigen::Vector2d AwayFromNearestPoint(const Eigen::Vector2d& fallback) const;

 private:
  struct StoredPoint {
    Eigen::Vector2d point;  // safety frame
    double time;
  };
  SafetyOptions options_;
  std::unordered_map<int64_t, StoredPoint> memory_;
  SafetyReport report_;
  Eigen::Vector3d pose_ = Eigen::Vector3d::Zero();
  double last_speed_ = 0.0;  // m/s of the last Limit's output
};

}  // namespace youbot::autonomy::control

#endif  // YOUBOT_SERVER_AUTONOMY_CONTROL_SAFETY_LAYER_H_
