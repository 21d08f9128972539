// HolonomicPathFollower: carrot-chasing (pure pursuit for a holonomic base) along a
// polyline path.
//
// The base translates toward a carrot `lookahead` metres ahead of its projection on the
// path, in any direction, and turns on its own. While much path is left it puts one of
// its axes along the direction of travel: forward, or sideways when that needs less
// turning (the mecanum base is fastest along its axes, and the 240 deg lidar still sees
// the way at +-90 deg; it never drives backwards into its blind sector). Near the end it
// turns until `look_at` is within look_tolerance of straight ahead. Turning slows
// down near obstacles (turn_clearance), where a swinging corner could touch them.
//
// The speed is the least of: max_speed, the speed that can slow to end_speed at the goal
// (sqrt(v_end^2 + 2 a d)), the speed that can slow to a corner's limit before each vertex
// within turn_slowdown_distance (the limit falls linearly from max_speed at 0 rad to
// min_turn_speed at pi/2 and beyond), and a speed that falls with clearance to
// obstacles. Travel towards the lidar's blind rear sector (beyond max_travel_bearing
// from the forward axis) slows to a stop at blind_bearing while the base turns.
// Acceleration and wheel-speed limits apply last.
#ifndef YOUBOT_SERVER_AUTONOMY_CONTROL_HOLONOMIC_PATH_FOLLOWER_H_
#define YOUBOT_SERVER_AUTONOMY_CONTROL_HOLONOMIC_PATH_FOLLOWER_H_

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/control/velocity_limits.h"
#include "server/autonomy/io/robot_io.h"

namespace youbot::autonomy::control {

struct PathFollowerOptions {
  VelocityLimits limits;
  double deceleration = 0.8;              // m/s^2 planned for stops and corners
  double lookahead_min = 0.35;            // m
  double lookahead_max = 0.8;             // m
  double lookahead_time = 0.8;            // s, lookahead = clamp(speed * time)
  double turn_slowdown_distance = 1.5;    // m
  double min_turn_speed = 0.25;           // m/s, at a right-angle corner
  double slow_clearance = 0.55;           // m, slower below this distance to obstacles
  double stop_clearance = 0.30;           // m, the slowest speed at this clearance
  double min_clearance_speed = 0.2;       // m/s
  double goal_tolerance = 0.08;           // m, the goal is reached this close
  double end_speed = 0.0;                 // m/s at the goal (> 0: pass through it, a waypoint)
  double face_travel_distance = 0.6;      // m of path left below which the base stops facing travel
  double yaw_gain = 2.5;                  // 1/s
  double yaw_tolerance = 0.05;            // rad
  bool sideways = true;                   // may travel along the base's y axis
  double sideways_penalty = 0.25;         // rad, forward travel is preferred by this much
  double heading_hysteresis = 0.35;       // rad, the current choice of axis is kept by this much
  double look_tolerance = 1.1;            // rad, look_at may be this far off straight ahead
  double turn_clearance = 0.45;           // m, below this clearance the yaw rate falls
  double min_turn_rate = 0.4;             // rad/s, at stop_clearance
  // Travel this far off the forward axis and more slows down, to a stop at blind_bearing
  // (the lidar sees +-120 deg from the front: the base turns before it goes that way).
  double max_travel_bearing = 1.75;       // rad
  double blind_bearing = 2.0;             // rad
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PathFollowerOptions, limits, deceleration, lookahead_min,
                                                lookahead_max, lookahead_time, turn_slowdown_distance,
                                                min_turn_speed, slow_clearance, stop_clearance, min_clearance_speed,
                                                goal_tolerance, end_speed, face_travel_distance, yaw_gain, yaw_tolerance, sideways,
                                                sideways_penalty, heading_hysteresis, look_tolerance, turn_clearance,
                                                min_turn_rate, max_travel_bearing, blind_bearing)

struct FollowerState {
  bool goal_reached = false;
  size_t segment = 0;             // index of the path segment the base is on
  Eigen::Vector2d projection = Eigen::Vector2d::Zero();
  Eigen::Vector2d carrot = Eigen::Vector2d::Zero();
  double remaining = 0.0;         // m of path left
  double cross_track = 0.0;       // m from the path
  // The speed limits of the last Compute (m/s): to stop at the goal, for the corners
  // ahead, for the clearance to obstacles.
  double stop_speed = 0.0;
  double corner_speed = 0.0;
  double clearance_speed = 0.0;
  int travel_axis = 0;            // the base axis along the travel: 0 forward, +1 left side first, -1 right
};

class HolonomicPathFollower {
 public:
  explicit HolonomicPathFollower(const PathFollowerOptions& options = {});

  // A new path; progress restarts at its first segment.
  void SetPath(std::vector<Eigen::Vector2d> path, std::optional<Eigen::Vector2d> look_at = std::nullopt);
  void Clear();
  bool has_path() const { return path_.size() >= 2; }
  const std::vector<Eigen::Vector2d>& path() const { return path_; }

  // The command for this tick. `pose` in the map frame, `previous` the last command sent,
  // `clearance` the distance from the base centre to the nearest obstacle (m).
  BaseVelocity Compute(const Eigen::Vector3d& pose, const BaseVelocity& previous, double clearance, double dt);
  // Turning in place toward `yaw` (translation braked to zero), with the same yaw-rate
  // limits as Compute (slower near obstacles).
  BaseVelocity Turn(const Eigen::Vector3d& pose, double yaw, const BaseVelocity& previous, double clearance,
                    double dt) const;
  // A test of the straight line between two points (map frame); when set, the carrot
  // is pulled back along the path until the line to it passes, so the base does not
  // cut corners into obstacles.
  using LineCheck = std::function<bool(const Eigen::Vector2d&, const Eigen::Vector2d&)>;
  void set_line_check(LineCheck check) { line_check_ = std::move(check); }

  const FollowerState& state() const { return state_; }
  const PathFollowerOptions& options() const { return options_; }

 private:
  void UpdateProgress(const Eigen::Vector2d& position);
  Eigen::Vector2d PointAhead(double distance) const;
  double CornerSpeedLimit() const;
  // The yaw rate toward `desired_yaw`, limited (more so near obstacles).
  double YawRate(double desired_yaw, double yaw, double clearance) const;
  // The heading that puts a base axis along `travel` (and remembers the axis).
  double TravelHeading(double travel, double yaw);
  // The heading that brings look_at within look_tolerance of straight ahead.
  double LookHeading(const Eigen::Vector2d& position, double yaw) const;

  PathFollowerOptions options_;
  std::vector<Eigen::Vector2d> path_;
  std::vector<double> cumulative_;  // path length at each vertex
  std::optional<Eigen::Vector2d> look_at_;
  FollowerState state_;
  double progress_ = 0.0;  // m along the path of the projection
  LineCheck line_check_;
};

}  // namespace youbot::autonomy::control

#endif  // YOUBOT_SERVER_AUTONOMY_CONTROL_HOLONOMIC_PATH_FOLLOWER_H_
