#include "server/autonomy/missions/explore_behavior.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "server/autonomy/planning/grid_search.h"
#include "server/autonomy/planning/path_checker.h"

namespace youbot::autonomy::missions {
namespace {

std::unique_ptr<planning::GlobalPlanner> MakePlanner(const ExploreBehaviorOptions& options) {
  if (options.planner == "visibility_graph") {
    return std::make_unique<planning::VisibilityGraphPlanner>(options.visibility_graph);
  }
  return std::make_unique<planning::ThetaStarPlanner>(options.theta_star);
}

}  // namespace

ExploreBehavior::ExploreBehavior(const ExploreBehaviorOptions& options, const ExploreOptions& request,
                                 double start_time, double start_distance)
    : options_(options),
      request_(request),
      strategy_(exploration::MakeExplorationStrategy(options.strategy, options.information_gain)),
      planner_(MakePlanner(options)),
      evaluator_(options.evaluator),
      follower_(options.follower),
      start_distance_(start_distance),
      retries_left_(options.blacklist_retries) {
  if (!strategy_) strategy_ = exploration::MakeExplorationStrategy("", options.information_gain);
  status_.state = BehaviorState::kRunning;
  status_.phase = "selecting";
  status_.started = start_time;
  progress_time_ = start_time;
}

void ExploreBehavior::BindLineCheck(const mapping::Mapper& mapper) {
  if (line_check_bound_) return;
  line_check_bound_ = true;
  const mapping::InflationCostmap* costmap = &mapper.costmap();
  const double escape = options_.escape_radius;
  follower_.set_line_check([costmap, escape](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const auto& g = costmap->geometry();
    return planning::LineOfSight(*costmap, g.CellAt(a), g.CellAt(b), mapping::InflationCostmap::kInscribed - 1,
                                 g.CellAt(a), static_cast<int>(std::ceil(escape / g.resolution)));
  });
}

void ExploreBehavior::Cancel() {
  if (status_.state != BehaviorState::kRunning) return;
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kDone;
  status_.state = BehaviorState::kCanceled;
  status_.phase = "canceled";
  ++plan_version_;
}

void ExploreBehavior::Finish(BehaviorState state, const std::string& error) {
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kDone;
  status_.state = state;
  status_.error = error;
  status_.phase = state == BehaviorState::kSucceeded ? "done" : "failed";
  if (state == BehaviorState::kSucceeded) status_.fraction = 1.0;
  ++plan_version_;
}

void ExploreBehavior::Blacklist(const Eigen::Vector2d& point, double radius) {
  blacklist_.push_back({point, radius});
}

void ExploreBehavior::RefreshCandidates(const ExploreTickInput& input, const mapping::Mapper& mapper) {
  frontiers_ = exploration::FindFrontiers(mapper.grid(), options_.frontiers);
  std::vector<exploration::BlacklistEntry> excluded = blacklist_;
  excluded.insert(excluded.end(), visited_.begin(), visited_.end());
  candidates_ = evaluator_.Evaluate(mapper.grid(), mapper.costmap(), frontiers_, input.pose.head<2>(), excluded);
  ++plan_version_;
}

bool ExploreBehavior::PlanTo(const Eigen::Vector2d& goal, const Eigen::Vector2d& look_at,
                             const ExploreTickInput& input, const mapping::Mapper& mapper) {
  const auto start = std::chrono::steady_clock::now();
  auto path = planner_->Plan(mapper.costmap(), input.pose.head<2>(), goal);
  planning_ms_.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  ++replans_;
  if (!path) return false;
  follower_.SetPath(std::move(*path), look_at);
  ++plan_version_;
  return true;
}

bool ExploreBehavior::SelectAndPlan(const ExploreTickInput& input, const mapping::Mapper& mapper, bool keep_current) {
  last_reselect_ = input.time;
  RefreshCandidates(input, mapper);
  if (candidates_.empty() && !blacklist_.empty() && retries_left_ > 0 &&
      mapper.grid().version() != blacklist_map_version_) {
    // The map changed since those goals failed: give them one more chance.
    blacklist_.clear();
    --retries_left_;
    blacklist_map_version_ = mapper.grid().version();
    RefreshCandidates(input, mapper);
  }
  if (candidates_.empty()) {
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
  for (int attempt = 0; attempt < 3 && !candidates_.empty(); ++attempt) {
    const auto selection = strategy_->Select(context);
    if (!selection) break;
    if (keep_current && goal_ && follower_.has_path() &&
        (selection->goal - *goal_).norm() < options_.information_gain.hysteresis_radius) {
      return true;
    }
    if (PlanTo(selection->goal, selection->look_at, input, mapper)) {
      goal_ = selection->goal;
      look_at_ = selection->look_at;
      best_remaining_ = std::numeric_limits<double>::infinity();
      progress_time_ = input.time;
      phase_ = Phase::kNavigating;
      return true;
    }
    Blacklist(selection->goal, options_.blacklist_radius);
    blacklist_map_version_ = mapper.grid().version();
    candidates_.erase(candidates_.begin() + selection->candidate);
  }
  follower_.Clear();
  goal_.reset();
  phase_ = Phase::kSelecting;
  return false;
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
  const auto& costmap = mapper.costmap();
  const Eigen::Vector2d position = input.pose.head<2>();
  BaseVelocity command = control::LimitVelocity(stop, input.previous, input.dt, options_.follower.limits);

  if (phase_ == Phase::kRecovering) {
    if (input.time < recovery_until_) {
      UpdateStatus(mapper, distance_travelled, input.time);
      return {recovery_direction_.x() * options_.backoff_speed, recovery_direction_.y() * options_.backoff_speed, 0.0};
    }
    phase_ = Phase::kSelecting;
    goal_.reset();
    follower_.Clear();
  }
  if (phase_ == Phase::kSelecting) {
    if (!SelectAndPlan(input, mapper, false)) {
      UpdateStatus(mapper, distance_travelled, input.time);
      return status_.state == BehaviorState::kRunning ? command : stop;
    }
  } else if (phase_ == Phase::kNavigating && input.time - last_reselect_ >= options_.reselect_period) {
    if (!SelectAndPlan(input, mapper, true)) {
      UpdateStatus(mapper, distance_travelled, input.time);
      return status_.state == BehaviorState::kRunning ? command : stop;
    }
  }
  if (phase_ == Phase::kNavigating) {
    // New obstacles on the rest of the path, or on the goal: replan.
    const bool goal_blocked = goal_ && !costmap.IsTraversable(costmap.geometry().Index(costmap.geometry().CellAt(*goal_)));
    if (goal_blocked) {
      if (!SelectAndPlan(input, mapper, false)) {
        UpdateStatus(mapper, distance_travelled, input.time);
        return status_.state == BehaviorState::kRunning ? command : stop;
      }
    } else if (!planning::PathIsClear(costmap, follower_.path(), follower_.state().segment, position,
                                      options_.escape_radius)) {
      if (!goal_ || !PlanTo(*goal_, look_at_, input, mapper)) {
        if (goal_) Blacklist(*goal_, options_.blacklist_radius);
        blacklist_map_version_ = mapper.grid().version();
        goal_.reset();
        if (!SelectAndPlan(input, mapper, false)) {
          UpdateStatus(mapper, distance_travelled, input.time);
          return status_.state == BehaviorState::kRunning ? command : stop;
        }
      }
    }
    const double clearance = costmap.DistanceAt(position);
    command = follower_.Compute(input.pose, input.previous, clearance, input.dt);
    if (follower_.state().goal_reached) {
      if (goal_) visited_.push_back({*goal_, options_.visited_radius});
      goal_.reset();
      if (SelectAndPlan(input, mapper, false)) {
        command = follower_.Compute(input.pose, input.previous, clearance, input.dt);
      } else {
        UpdateStatus(mapper, distance_travelled, input.time);
        return status_.state == BehaviorState::kRunning ? command : stop;
      }
    }
    // Stuck: no progress along the path for a while.
    const double remaining = follower_.state().remaining;
    if (remaining < best_remaining_ - options_.stuck_progress) {
      best_remaining_ = remaining;
      progress_time_ = input.time;
    } else if (input.time - progress_time_ > options_.stuck_timeout) {
      bool give_up = false;
      if (goal_) {
        if (failed_goal_ && (*goal_ - *failed_goal_).norm() < options_.blacklist_radius) {
          ++failed_count_;
        } else {
          failed_goal_ = goal_;
          failed_count_ = 1;
        }
        if (failed_count_ >= options_.max_failures) {
          Blacklist(*goal_, options_.blacklist_radius);
          blacklist_map_version_ = mapper.grid().version();
          give_up = true;
        }
      }
      // Back away from the nearest point, or against the last motion.
      Eigen::Vector2d away(-input.previous.forward, -input.previous.lateral);
      double nearest = std::numeric_limits<double>::infinity();
      const auto& so = safety.options();
      for (const auto& p : safety.PointsInBase(input.pose)) {
        const double d = control::SafetyLayer::DistanceToFootprint(p, so.half_length, so.half_width);
        if (d >= 0.0 && d < nearest) {
          nearest = d;
          away = -p;
        }
      }
      recovery_direction_ = away.norm() > 1e-6 ? Eigen::Vector2d(away.normalized()) : Eigen::Vector2d(-1.0, 0.0);
      recovery_until_ = input.time + options_.backoff_time;
      phase_ = Phase::kRecovering;
      progress_time_ = input.time;
      best_remaining_ = std::numeric_limits<double>::infinity();
      command = {recovery_direction_.x() * options_.backoff_speed, recovery_direction_.y() * options_.backoff_speed, 0.0};
      if (give_up) goal_.reset();
    }
  }
  UpdateStatus(mapper, distance_travelled, input.time);
  return command;
}

}  // namespace youbot::autonomy::missions
