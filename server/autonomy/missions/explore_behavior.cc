#include "server/autonomy/missions/explore_behavior.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "server/autonomy/missions/behavior_common.h"
#include "server/autonomy/planning/path_checker.h"

namespace youbot::autonomy::missions {
namespace {

control::PathFollowerOptions WaypointFollower(const ExploreBehaviorOptions& options) {
  control::PathFollowerOptions follower = options.follower;
  follower.end_speed = options.waypoint_speed;
  follower.goal_tolerance = options.waypoint_tolerance;
  return follower;
}

double Wrap(double a) {
  a = std::fmod(a + std::numbers::pi, 2.0 * std::numbers::pi);
  if (a < 0) a += 2.0 * std::numbers::pi;
  return a - std::numbers::pi;
}

std::unique_ptr<planning::GlobalPlanner> MakePlanner(const ExploreBehaviorOptions& options) {
  if (options.planner == "visibility_graph") {
    return std::make_unique<planning::VisibilityGraphPlanner>(options.visibility_graph);
  }
  return std::make_unique<planning::ThetaStarPlanner>(options.theta_star);
}

}  // namespace

std::string ValidateExploreOptions(const ExploreBehaviorOptions& options) {
  if (!exploration::MakeExplorationStrategy(options.strategy)) {
    return "explore.strategy \"" + options.strategy +
           "\" is unknown; use information_gain, nearest_frontier or lidar_ahead";
  }
  if (options.planner != "theta_star" && options.planner != "visibility_graph") {
    return "explore.planner \"" + options.planner + "\" is unknown; use theta_star or visibility_graph";
  }
  if (!(options.reselect_period > 0.0) || !(options.stuck_timeout > 0.0) || !(options.blocked_timeout > 0.0)) {
    return "explore.reselect_period, stuck_timeout and blocked_timeout must be positive";
  }
  if (!(options.follower.limits.max_speed > 0.0) || !(options.follower.limits.max_acceleration > 0.0)) {
    return "explore.follower.limits.max_speed and max_acceleration must be positive";
  }
  if (options.max_failures < 1) return "explore.max_failures must be at least 1";
  return {};
}

ExploreBehavior::ExploreBehavior(const ExploreBehaviorOptions& options, const ExploreOptions& request,
                                 double start_time, double start_distance)
    : options_(options),
      request_(request),
      strategy_(exploration::MakeExplorationStrategy(options.strategy, options.information_gain)),
      planner_(MakePlanner(options)),
      evaluator_(options.evaluator),
      follower_(WaypointFollower(options)),
      start_distance_(start_distance),
      retries_left_(options.blacklist_retries) {
  if (!strategy_) strategy_ = exploration::MakeExplorationStrategy("", options.information_gain);
  status_.state = BehaviorState::kRunning;
  status_.phase = "selecting";
  status_.started = start_time;
  progress_time_ = start_time;
  motion_time_ = start_time;
}

void ExploreBehavior::BindLineCheck(const mapping::Mapper& mapper) {
  if (line_check_bound_) return;
  line_check_bound_ = true;
  follower_.set_line_check(CostmapLineCheck(mapper.costmap(), options_.escape_radius));
}

void ExploreBehavior::Cancel() {
  if (status_.state == BehaviorState::kRunning) Finish(BehaviorState::kCanceled);
}

void ExploreBehavior::Finish(BehaviorState state, const std::string& error) {
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kDone;
  EndStatus(state, error, status_);
  ++plan_version_;
}

void ExploreBehavior::Blacklist(const Eigen::Vector2d& point, double radius) {
  blacklist_.push_back({point, radius});
}

void ExploreBehavior::RefreshCandidates(const ExploreTickInput& input, const mapping::Mapper& mapper) {
  frontiers_ = exploration::FindFrontiers(mapper.grid(), options_.frontiers);
  std::vector<exploration::BlacklistEntry> excluded = blacklist_;
  excluded.insert(excluded.end(), visited_.begin(), visited_.end());
  candidates_ = evaluator_.Evaluate(mapper.grid(), mapper.costmap(), frontiers_, input.pose.head<2>(), excluded,
                                    blacklisted_frontiers_);
  ++plan_version_;
}

bool ExploreBehavior::SelectAndPlan(const ExploreTickInput& input, const mapping::Mapper& mapper) {
  const auto start = std::chrono::steady_clock::now();
  auto record = [&] {
    planning_ms_.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    ++replans_;
  };
  last_reselect_ = input.time;
  RefreshCandidates(input, mapper);
  if (candidates_.empty() && (!blacklist_.empty() || !blacklisted_frontiers_.empty()) && retries_left_ > 0 &&
      mapper.grid().version() != blacklist_map_version_) {
    // The map changed since those goals failed: give them one more chance.
    blacklist_.clear();
    blacklisted_frontiers_.clear();
    --retries_left_;
    blacklist_map_version_ = mapper.grid().version();
    RefreshCandidates(input, mapper);
  }
  if (candidates_.empty()) {
    record();
    Finish(BehaviorState::kSucceeded);
    return false;
  }
  exploration::ExplorationContext context;
  context.frontiers = &frontiers_;
  context.candidates = &candidates_;
  context.robot_pose = input.pose;
  context.robot_velocity = input.velocity;
  context.current_goal = goal_;
  context.lidar_ahead = input.lidar_ahead;
  context.geometry = &mapper.grid().geometry();
  const Eigen::Vector2d position = input.pose.head<2>();
  for (int attempt = 0; attempt < 3 && !candidates_.empty();) {
    const auto selection = strategy_->Select(context);
    if (!selection) break;
    if ((selection->goal - position).norm() < options_.min_goal_distance) {
      // Already there: look at the target, or, when it is in view, count the place as
      // visited and choose again (the cluster's next viewpoint lies farther away).
      goal_ = selection->goal;
      look_at_ = selection->look_at;
      if (NeedsLook(input.pose)) {
        target_cells_ = frontiers_[candidates_[selection->candidate].frontier].cells;
        target_geometry_version_ = mapper.grid().geometry_version();
        follower_.Clear();
        StartLook(input.time);
        ++plan_version_;
        record();
        return true;
      }
      visited_.push_back({position, options_.visited_radius});
      goal_.reset();
      candidates_.erase(candidates_.begin() + selection->candidate);
      continue;
    }
    ++attempt;
    auto path = planner_->PlanInField(evaluator_.field(), mapper.costmap(), position, selection->goal);
    if (path) {
      const bool same_goal =
          goal_ && (selection->goal - *goal_).norm() < options_.information_gain.hysteresis_radius;
      goal_ = selection->goal;
      look_at_ = selection->look_at;
      follower_.SetPath(std::move(*path), look_at_);
      target_cells_ = frontiers_[candidates_[selection->candidate].frontier].cells;
      target_centroid_ = candidates_[selection->candidate].centroid;
      target_geometry_version_ = mapper.grid().geometry_version();
      if (!same_goal) {
        best_remaining_ = std::numeric_limits<double>::infinity();
        progress_time_ = input.time;
      }
      phase_ = Phase::kNavigating;
      ++plan_version_;
      record();
      return true;
    }
    Blacklist(selection->goal, options_.blacklist_radius);
    blacklist_map_version_ = mapper.grid().version();
    candidates_.erase(candidates_.begin() + selection->candidate);
  }
  record();
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kSelecting;
  return false;
}

bool ExploreBehavior::NeedsLook(const Eigen::Vector3d& pose) const {
  const Eigen::Vector2d to = look_at_ - pose.head<2>();
  if (to.norm() < 0.2) return false;
  return std::abs(Wrap(std::atan2(to.y(), to.x()) - pose.z())) > options_.follower.look_tolerance;
}

void ExploreBehavior::StartLook(double time) {
  phase_ = Phase::kLooking;
  look_until_ = time + options_.look_timeout;
}

bool ExploreBehavior::TargetSeen(const mapping::Mapper& mapper) const {
  if (target_cells_.empty()) return false;
  int still = 0;
  for (int c : target_cells_) still += exploration::IsFrontierCell(mapper.grid(), c) ? 1 : 0;
  return still < options_.target_seen_fraction * static_cast<double>(target_cells_.size());
}

const char* ExploreBehavior::ReselectReason(const ExploreTickInput& input, const mapping::Mapper& mapper) const {
  if (phase_ == Phase::kLooking) {
    // Done looking: the target is in view, was seen, or the time is up.
    if (input.time >= look_until_ || !NeedsLook(input.pose) ||
        mapper.grid().geometry_version() != target_geometry_version_ || TargetSeen(mapper)) {
      return "looked";
    }
    return nullptr;
  }
  if (phase_ != Phase::kNavigating || !goal_ || !follower_.has_path()) return "no goal";
  const auto& costmap = mapper.costmap();
  const auto& g = costmap.geometry();
  // Cell indices (the target's, the path check's) are void once the grid grew.
  if (mapper.grid().geometry_version() != target_geometry_version_) return "map grew";
  const Eigen::Vector2i goal_cell = g.CellAt(*goal_);
  if (!g.Contains(goal_cell) || !costmap.IsTraversable(g.Index(goal_cell))) return "goal blocked";
  if (!planning::PathIsClear(costmap, follower_.path(), follower_.state().segment, input.pose.head<2>(),
                             options_.escape_radius)) {
    return "path blocked";
  }
  if (input.time - last_reselect_ < options_.min_reselect_interval) return nullptr;
  if (TargetSeen(mapper)) return "target seen";
  if (input.time - last_reselect_ >= options_.reselect_period) return "period";
  return nullptr;
}

bool ExploreBehavior::StartRecovery(const ExploreTickInput& input, const mapping::Mapper& mapper,
                                    const control::SafetyLayer& safety) {
  bool give_up = false;
  if (goal_) {
    if (failed_goal_ && (*goal_ - *failed_goal_).norm() < options_.blacklist_radius) {
      ++failed_count_;
    } else {
      failed_goal_ = goal_;
      failed_count_ = 1;
    }
    if (failed_count_ >= options_.max_failures) {
      // The place, and the frontier it was to look at: other viewpoints of the same
      // frontier are most likely no better.
      Blacklist(*goal_, options_.blacklist_radius);
      if (target_centroid_) blacklisted_frontiers_.push_back({*target_centroid_, options_.blacklist_radius});
      blacklist_map_version_ = mapper.grid().version();
      give_up = true;
    }
  }
  // Back away from the nearest point, or against the last motion.
  recovery_direction_ = safety.AwayFromNearestPoint({-input.previous.forward, -input.previous.lateral});
  recovery_until_ = input.time + options_.backoff_time;
  phase_ = Phase::kRecovering;
  ++recoveries_;
  follower_.Clear();
  goal_.reset();
  target_cells_.clear();
  ++plan_version_;
  return give_up;
}

void ExploreBehavior::UpdateStatus(const mapping::Mapper& mapper, double distance_travelled, double time) {
  const auto& grid = mapper.grid();
  const double cell_area = grid.geometry().resolution * grid.geometry().resolution;
  status_.known_free_area = grid.free_cells() * cell_area;
  status_.distance_travelled = distance_travelled - start_distance_;
  status_.frontier_count = static_cast<int>(frontiers_.size());
  if (status_.state == BehaviorState::kRunning) {
    double unknown = 0.0;
    for (const auto& c : candidates_) unknown += std::min(c.information_gain, 4.0);
    const double estimate = status_.known_free_area / std::max(1e-6, status_.known_free_area + unknown);
    status_.fraction = std::clamp(estimate, 0.0, 0.99);
    switch (phase_) {
      case Phase::kSelecting: status_.phase = "selecting"; break;
      case Phase::kNavigating: status_.phase = "navigating"; break;
      case Phase::kLooking: status_.phase = "looking"; break;
      case Phase::kRecovering: status_.phase = "recovering"; break;
      case Phase::kDone: break;
    }
  }
}

BaseVelocity ExploreBehavior::Tick(const ExploreTickInput& input, const mapping::Mapper& mapper,
                                   const control::SafetyLayer& safety, double distance_travelled) {
  BaseVelocity stop;
  if (status_.state != BehaviorState::kRunning) return stop;
  if (request_.max_duration > 0.0 && input.time - status_.started > request_.max_duration) {
    Finish(BehaviorState::kFailed, "exploration did not finish within max_duration (" +
                                       std::to_string(request_.max_duration) +
                                       " s of sim time); start it again to go on, or pass 0 for no limit");
    UpdateStatus(mapper, distance_travelled, input.time);
    return stop;
  }
  BindLineCheck(mapper);
  const auto& limits = options_.follower.limits;
  const Eigen::Vector2d position = input.pose.head<2>();
  // Braking within the acceleration limit: the command whenever there is nothing to follow.
  const BaseVelocity brake = control::LimitVelocity(stop, input.previous, input.dt, limits);
  auto finish_tick = [&](const BaseVelocity& command) {
    UpdateStatus(mapper, distance_travelled, input.time);
    return status_.state == BehaviorState::kRunning ? command : stop;
  };

  if (phase_ == Phase::kRecovering) {
    if (input.time < recovery_until_) {
      return finish_tick(
          BackOffCommand(recovery_direction_, options_.backoff_speed, input.previous, input.dt, limits));
    }
    phase_ = Phase::kSelecting;
    motion_anchor_ = position;
    motion_time_ = input.time;
  }
  if (const char* reason = ReselectReason(input, mapper)) {
    if (phase_ == Phase::kLooking) {
      if (goal_) visited_.push_back({*goal_, options_.visited_radius});
      visited_.push_back({position, options_.visited_radius});
      goal_.reset();
    }
    last_reason_ = reason;
    if (!SelectAndPlan(input, mapper)) return finish_tick(brake);
  }

  const double clearance = mapper.costmap().DistanceAt(position);
  auto look = [&] {
    // Turning in place on purpose is no lack of progress.
    motion_anchor_ = position;
    motion_time_ = progress_time_ = input.time;
    const Eigen::Vector2d to = look_at_ - position;
    return follower_.Turn(input.pose, std::atan2(to.y(), to.x()), input.previous, clearance, input.dt);
  };
  if (phase_ == Phase::kLooking) return finish_tick(look());
  BaseVelocity command = follower_.Compute(input.pose, input.previous, clearance, input.dt);
  if (follower_.state().goal_reached) {
    if (NeedsLook(input.pose)) {
      follower_.Clear();
      StartLook(input.time);
      ++plan_version_;
      return finish_tick(look());
    }
    if (goal_) visited_.push_back({*goal_, options_.visited_radius});
    goal_.reset();
    last_reason_ = "goal reached";
    if (!SelectAndPlan(input, mapper)) return finish_tick(brake);
    if (phase_ == Phase::kLooking) return finish_tick(look());
    command = follower_.Compute(input.pose, input.previous, clearance, input.dt);
  }
  // Stuck: no progress along the path to this goal, or no motion of the base, for a while.
  const double remaining = follower_.state().remaining;
  if (remaining < best_remaining_ - options_.stuck_progress) {
    best_remaining_ = remaining;
    progress_time_ = input.time;
  }
  if ((position - motion_anchor_).norm() > options_.stuck_progress) {
    motion_anchor_ = position;
    motion_time_ = input.time;
  }
  // The safety layer's report is of the last tick's command.
  const bool blocked = safety.report().blocked && std::hypot(command.forward, command.lateral) > 0.02;
  if (!blocked) {
    blocked_since_ = -1.0;
  } else if (blocked_since_ < 0.0) {
    blocked_since_ = input.time;
  }
  if (input.time - progress_time_ > options_.stuck_timeout || input.time - motion_time_ > options_.stuck_timeout ||
      (blocked_since_ >= 0.0 && input.time - blocked_since_ > options_.blocked_timeout)) {
    blocked_since_ = -1.0;
    StartRecovery(input, mapper, safety);
    progress_time_ = motion_time_ = input.time;
    best_remaining_ = std::numeric_limits<double>::infinity();
    command = BackOffCommand(recovery_direction_, options_.backoff_speed, input.previous, input.dt, limits);
  }
  return finish_tick(command);
}

}  // namespace youbot::autonomy::missions
