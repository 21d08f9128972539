#include "server/autonomy/control/holonomic_path_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "server/autonomy/localization/pose_2d.h"

namespace youbot::autonomy::control {

HolonomicPathFollower::HolonomicPathFollower(const PathFollowerOptions& options) : options_(options) {}

void HolonomicPathFollower::SetPath(std::vector<Eigen::Vector2d> path, std::optional<Eigen::Vector2d> look_at) {
  path_ = std::move(path);
  look_at_ = look_at;
  cumulative_.assign(path_.size(), 0.0);
  for (size_t i = 1; i < path_.size(); ++i) cumulative_[i] = cumulative_[i - 1] + (path_[i] - path_[i - 1]).norm();
  const int axis = state_.travel_axis;  // a new path keeps the axis the base travels along
  state_ = FollowerState{};
  state_.travel_axis = axis;
  progress_ = 0.0;
}

void HolonomicPathFollower::Clear() {
  path_.clear();
  cumulative_.clear();
  look_at_.reset();
  state_ = FollowerState{};
  progress_ = 0.0;
}

void HolonomicPathFollower::UpdateProgress(const Eigen::Vector2d& position) {
  // The nearest point on the path within a window ahead of the current progress.
  const double window = progress_ + 2.0 * options_.lookahead_max + 0.5;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = state_.segment; i + 1 < path_.size() && cumulative_[i] <= window; ++i) {
    const Eigen::Vector2d a = path_[i];
    const Eigen::Vector2d ab = path_[i + 1] - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 1e-12 ? std::clamp((position - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d p = a + t * ab;
    const double along = cumulative_[i] + t * std::sqrt(len2);
    const double d = (position - p).squaredNorm();
    if (d < best - 1e-9) {
      best = d;
      state_.segment = i;
      state_.projection = p;
      progress_ = std::max(progress_, along);
    }
  }
  state_.cross_track = std::sqrt(best);
}

Eigen::Vector2d HolonomicPathFollower::PointAhead(double distance) const {
  const double target = std::min(progress_ + distance, cumulative_.back());
  for (size_t i = state_.segment; i + 1 < path_.size(); ++i) {
    if (cumulative_[i + 1] >= target) {
      const double len = cumulative_[i + 1] - cumulative_[i];
      const double t = len > 1e-9 ? (target - cumulative_[i]) / len : 1.0;
      return path_[i] + t * (path_[i + 1] - path_[i]);
    }
  }
  return path_.back();
}

double HolonomicPathFollower::YawRate(double desired_yaw, double yaw, double clearance) const {
  const auto& l = options_.limits;
  const double yaw_error = localization::NormalizeAngle(desired_yaw - yaw);
  double max_yaw_rate = l.max_yaw_rate;
  if (clearance < options_.turn_clearance) {
    const double t = std::clamp((clearance - options_.stop_clearance) /
                                    std::max(1e-6, options_.turn_clearance - options_.stop_clearance),
                                0.0, 1.0);
    max_yaw_rate = std::min(max_yaw_rate, options_.min_turn_rate + t * (l.max_yaw_rate - options_.min_turn_rate));
  }
  const double rate = std::abs(yaw_error) < options_.yaw_tolerance ? 0.0 : options_.yaw_gain * yaw_error;
  return std::clamp(rate, -max_yaw_rate, max_yaw_rate);
}

BaseVelocity HolonomicPathFollower::Turn(const Eigen::Vector3d& pose, double yaw, const BaseVelocity& previous,
                                         double clearance, double dt) const {
  return LimitVelocity({0.0, 0.0, YawRate(yaw, pose.z(), clearance)}, previous, dt, options_.limits);
}

double HolonomicPathFollower::TravelHeading(double travel, double yaw) {
  int best_axis = 0;
  double best = std::numeric_limits<double>::infinity();
  for (int axis : {0, 1, -1}) {
    if (axis != 0 && !options_.sideways) continue;
    // Travelling along the base's +y (left) axis means facing travel - pi/2.
    const double heading = travel - axis * std::numbers::pi / 2;
    double score = std::abs(localization::NormalizeAngle(heading - yaw));
    if (axis != 0) score += options_.sideways_penalty;
    if (axis != state_.travel_axis) score += options_.heading_hysteresis;
    if (score < best) {
      best = score;
      best_axis = axis;
    }
  }
  state_.travel_axis = best_axis;
  return travel - best_axis * std::numbers::pi / 2;
}

double HolonomicPathFollower::LookHeading(const Eigen::Vector2d& position, double yaw) const {
  if (!look_at_ || (*look_at_ - position).norm() <= 0.2) return yaw;
  const double bearing = std::atan2(look_at_->y() - position.y(), look_at_->x() - position.x());
  const double error = localization::NormalizeAngle(bearing - yaw);
  if (std::abs(error) <= options_.look_tolerance) return yaw;
  // Turn just far enough to bring look_at inside the tolerance (a little beyond it).
  return yaw + error - std::copysign(0.8 * options_.look_tolerance, error);
}

double HolonomicPathFollower::CornerSpeedLimit() const {
  const auto& l = options_.limits;
  double limit = l.max_speed;
  for (size_t k = state_.segment + 1; k + 1 < path_.size(); ++k) {
    const double ahead = cumulative_[k] - progress_;
    if (ahead > options_.turn_slowdown_distance) break;
    if (ahead < 0) continue;
    const Eigen::Vector2d in = path_[k] - path_[k - 1];
    const Eigen::Vector2d out = path_[k + 1] - path_[k];
    if (in.norm() < 1e-6 || out.norm() < 1e-6) continue;
    const double angle = std::acos(std::clamp(in.normalized().dot(out.normalized()), -1.0, 1.0));
    const double corner =
        l.max_speed - (l.max_speed - options_.min_turn_speed) * std::min(1.0, angle / (std::numbers::pi / 2));
    limit = std::min(limit, std::sqrt(corner * corner + 2.0 * options_.deceleration * ahead));
  }
  return limit;
}

BaseVelocity HolonomicPathFollower::Compute(const Eigen::Vector3d& pose, const BaseVelocity& previous,
                                            double clearance, double dt) {
  const auto& l = options_.limits;
  BaseVelocity desired;
  if (!has_path()) return LimitVelocity(desired, previous, dt, l);
  const Eigen::Vector2d position = pose.head<2>();
  UpdateProgress(position);
  const double to_goal = (path_.back() - position).norm();
  state_.remaining = std::max(cumulative_.back() - progress_, to_goal);
  const double yaw = pose.z();
  double desired_yaw = yaw;
  Eigen::Vector2d world_velocity = Eigen::Vector2d::Zero();
  if (to_goal <= options_.goal_tolerance) {
    state_.goal_reached = true;
  }
  if (!state_.goal_reached) {
    const double speed_now = std::hypot(previous.forward, previous.lateral);
    const double lookahead =
        std::clamp(speed_now * options_.lookahead_time, options_.lookahead_min, options_.lookahead_max);
    state_.carrot = PointAhead(lookahead);
    if (line_check_) {
      for (double l = lookahead; l > 0.1 && !line_check_(position, state_.carrot); l *= 0.7) {
        state_.carrot = PointAhead(l * 0.7);
      }
    }
    const Eigen::Vector2d to_carrot = state_.carrot - position;
    const double end = std::max(0.0, options_.end_speed);
    state_.stop_speed = std::sqrt(end * end + 2.0 * options_.deceleration *
                                                  std::max(0.0, state_.remaining - 0.5 * options_.goal_tolerance));
    // Near the end, a proportional approach so the base does not overshoot.
    if ((state_.carrot - path_.back()).norm() < 1e-6) {
      state_.stop_speed = std::min(state_.stop_speed, end + 1.5 * to_carrot.norm() + 0.05);
    }
    state_.corner_speed = CornerSpeedLimit();
    state_.clearance_speed = l.max_speed;
    if (clearance < options_.slow_clearance) {
      const double t = std::clamp((clearance - options_.stop_clearance) / (options_.slow_clearance - options_.stop_clearance), 0.0, 1.0);
      state_.clearance_speed = options_.min_clearance_speed + t * (l.max_speed - options_.min_clearance_speed);
    }
    const double speed = std::min({l.max_speed, state_.stop_speed, state_.corner_speed, state_.clearance_speed});
    if (to_carrot.norm() > 1e-6) world_velocity = to_carrot.normalized() * speed;
    if (state_.remaining > options_.face_travel_distance && to_carrot.norm() > 1e-6) {
      desired_yaw = TravelHeading(std::atan2(to_carrot.y(), to_carrot.x()), yaw);
    } else {
      desired_yaw = LookHeading(position, yaw);
    }
  } else {
    desired_yaw = LookHeading(position, yaw);
  }
  // Travel more than max_travel_bearing off the wanted heading (on the last stretch the
  // base keeps its yaw or turns to look_at): turn until the travel is on the side instead,
  // or the blind-sector limit below would hold the base still for good.
  if (world_velocity.norm() > 1e-9) {
    const double off = localization::NormalizeAngle(std::atan2(world_velocity.y(), world_velocity.x()) - desired_yaw);
    if (std::abs(off) > options_.max_travel_bearing) desired_yaw += off - std::copysign(std::numbers::pi / 2, off);
  }
  desired.yaw_rate = YawRate(desired_yaw, yaw, clearance);
  // Never into the lidar's blind rear sector: the base turns first.
  if (world_velocity.norm() > 1e-9) {
    const double bearing = std::abs(localization::NormalizeAngle(std::atan2(world_velocity.y(), world_velocity.x()) - yaw));
    if (bearing > options_.max_travel_bearing) {
      const double t = (options_.blind_bearing - bearing) /
                       std::max(1e-6, options_.blind_bearing - options_.max_travel_bearing);
      world_velocity *= std::clamp(t, 0.0, 1.0);
    }
  }
  const double mid_yaw = yaw + 0.5 * desired.yaw_rate * dt;
  const double c = std::cos(mid_yaw);
  const double s = std::sin(mid_yaw);
  desired.forward = c * world_velocity.x() + s * world_velocity.y();
  desired.lateral = -s * world_velocity.x() + c * world_velocity.y();
  return LimitVelocity(desired, previous, dt, l);
}

}  // namespace youbot::autonomy::control
