// ExploreBehavior: frontier exploration until no reachable frontier is left.
//
// Each tick, given the map, the pose and the raw-scan safety layer, it returns the base
// command. Phases:
//   selecting   find frontiers, evaluate them (reachability, path length, gain), let the
//               strategy choose a goal and the global planner plan to it; a goal that
//               cannot be planned to is blacklisted;
//   navigating  follow the path; every tick check the rest of it against the costmap
//               and replan when new obstacles cut it; every reselect_period re-run the
//               strategy (which favours the current goal, so the robot keeps moving on);
//               a reached goal is remembered so it is not chosen again;
//   recovering  no progress for stuck_timeout: back away from the nearest obstacle,
//               then replan; after max_failures the goal is blacklisted.
// It succeeds when no candidate is left (after one retry of the blacklisted goals if
// the map changed since they were blacklisted).
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_EXPLORE_BEHAVIOR_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_EXPLORE_BEHAVIOR_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/control/holonomic_path_follower.h"
#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/exploration/exploration_strategy.h"
#include "server/autonomy/exploration/frontier_detector.h"
#include "server/autonomy/exploration/frontier_evaluator.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/planning/global_planner.h"
#include "server/autonomy/planning/theta_star_planner.h"
#include "server/autonomy/planning/visibility_graph_planner.h"

namespace youbot::autonomy::missions {

struct ExploreBehaviorOptions {
  std::string strategy = "information_gain";  // or nearest_frontier, lidar_ahead
  std::string planner = "theta_star";         // or visibility_graph
  exploration::FrontierOptions frontiers;
  exploration::FrontierEvaluatorOptions evaluator;
  exploration::InformationGainOptions information_gain;
  planning::ThetaStarOptions theta_star;
  planning::VisibilityGraphOptions visibility_graph;
  control::PathFollowerOptions follower;
  double reselect_period = 1.0;     // s
  double stuck_timeout = 4.0;       // s without stuck_progress
  double stuck_progress = 0.15;     // m
  double backoff_speed = 0.15;      // m/s
  double backoff_time = 1.0;        // s
  int max_failures = 2;             // per goal, then it is blacklisted
  double blacklist_radius = 0.5;    // m
  double visited_radius = 0.35;     // m, around a reached goal
  int blacklist_retries = 1;
  double escape_radius = 0.35;      // m, the path check ignores blocked cells this close
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ExploreBehaviorOptions, strategy, planner, frontiers, evaluator,
                                                information_gain, theta_star, visibility_graph, follower,
                                                reselect_period, stuck_timeout, stuck_progress, backoff_speed,
                                                backoff_time, max_failures, blacklist_radius, visited_radius,
                                                blacklist_retries, escape_radius)

struct ExploreTickInput {
  double time = 0.0;
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();          // map frame
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();      // map frame
  std::optional<Eigen::Vector2d> lidar_ahead;              // map frame
  BaseVelocity previous;                                   // the last command sent
  double dt = 0.05;
};

class ExploreBehavior {
 public:
  ExploreBehavior(const ExploreBehaviorOptions& options, const ExploreOptions& request, double start_time,
                  double start_distance);

  // The base command for this tick (before the safety layer).
  BaseVelocity Tick(const ExploreTickInput& input, const mapping::Mapper& mapper, const control::SafetyLayer& safety,
                    double distance_travelled);

  const BehaviorStatus& status() const { return status_; }
  void Cancel();
  const planning::Path& path() const { return follower_.path(); }
  const std::vector<exploration::Frontier>& frontiers() const { return frontiers_; }
  const std::optional<Eigen::Vector2d>& goal() const { return goal_; }
  // Bumped when the path, goal or frontiers change.
  uint64_t plan_version() const { return plan_version_; }

  // Figures for benchmarks.
  const std::vector<double>& planning_ms() const { return planning_ms_; }
  int replans() const { return replans_; }

 private:
  enum class Phase { kSelecting, kNavigating, kRecovering, kDone };

  void BindLineCheck(const mapping::Mapper& mapper);
  void RefreshCandidates(const ExploreTickInput& input, const mapping::Mapper& mapper);
  // Chooses a goal and plans to it; false when none can be had this tick.
  bool SelectAndPlan(const ExploreTickInput& input, const mapping::Mapper& mapper, bool keep_current);
  bool PlanTo(const Eigen::Vector2d& goal, const Eigen::Vector2d& look_at, const ExploreTickInput& input,
              const mapping::Mapper& mapper);
  void Blacklist(const Eigen::Vector2d& point, double radius);
  void Finish(BehaviorState state, const std::string& error = {});
  void UpdateStatus(const mapping::Mapper& mapper, double distance_travelled, double time);

  ExploreBehaviorOptions options_;
  ExploreOptions request_;
  std::unique_ptr<exploration::ExplorationStrategy> strategy_;
  std::unique_ptr<planning::GlobalPlanner> planner_;
  exploration::FrontierEvaluator evaluator_;
  control::HolonomicPathFollower follower_;
  BehaviorStatus status_;
  Phase phase_ = Phase::kSelecting;
  double start_distance_ = 0.0;

  std::vector<exploration::Frontier> frontiers_;
  std::vector<exploration::FrontierCandidate> candidates_;
  std::vector<exploration::BlacklistEntry> blacklist_;
  std::vector<exploration::BlacklistEntry> visited_;
  uint64_t blacklist_map_version_ = 0;
  int retries_left_ = 0;
  std::optional<Eigen::Vector2d> goal_;
  Eigen::Vector2d look_at_ = Eigen::Vector2d::Zero();
  std::optional<Eigen::Vector2d> failed_goal_;  // the goal of the last stuck episode
  int failed_count_ = 0;
  double last_reselect_ = -1e9;
  double progress_time_ = 0.0;
  double best_remaining_ = 1e9;
  double recovery_until_ = 0.0;
  Eigen::Vector2d recovery_direction_ = Eigen::Vector2d::Zero();  // base frame
  uint64_t plan_version_ = 0;
  std::vector<double> planning_ms_;
  int replans_ = 0;
  bool line_check_bound_ = false;
};

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_EXPLORE_BEHAVIOR_H_
