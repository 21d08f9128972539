// ExploreBehavior: frontier exploration until no reachable frontier is left.
//
// Each tick, given the map, the pose and the raw-scan safety layer, it returns the base
// command. Phases:
//   selecting   find frontiers, evaluate them (one Dijkstra from the robot gives
//               reachability and path lengths), let the strategy choose a goal and the
//               global planner plan to it (Theta* reads the path off the same Dijkstra
//               field); a goal that cannot be planned to is blacklisted;
//   navigating  follow the path. It selects again (and so replans) only when needed:
//               the rest of the path crosses a new obstacle, the goal became blocked, the
//               target frontier has mostly been seen (less than target_seen_fraction of
//               its cells are still frontier: the robot moves on before it gets there),
//               the goal was reached, or every reselect_period (the strategy favours the
//               current goal, so the robot keeps moving on, not back and forth);
//   looking     at the goal (or when the best goal is within min_goal_distance), turn in
//               place until the target is within the lidar's view (look_tolerance), it
//               was seen, or look_timeout passed; the place then counts as visited;
//   recovering  no progress (along the path, or of the base at all) for stuck_timeout,
//               or the safety layer stopping the base for blocked_timeout:
//               back away from the nearest obstacle, then select again; after
//               max_failures on the same goal it is blacklisted, with its frontier.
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
  // Exploration goals are waypoints: the base passes them at this speed (the follower's
  // end_speed and goal_tolerance), it need not stop.
  double waypoint_speed = 0.3;      // m/s
  double waypoint_tolerance = 0.2;  // m
  double reselect_period = 2.0;     // s
  double target_seen_fraction = 0.5;  // select again when fewer of the target's cells are frontier
  double min_reselect_interval = 0.5;  // s between selections for "target seen" and "period"
  double min_goal_distance = 0.3;   // m, a goal this close is looked at, not driven to
  double look_timeout = 3.0;        // s, turning to look at a frontier ends after this
  double stuck_timeout = 4.0;       // s without stuck_progress
  double blocked_timeout = 0.8;     // s of the safety layer stopping the base before recovery
  double stuck_progress = 0.15;     // m
  double backoff_speed = 0.15;      // m/s
  double backoff_time = 1.0;        // s
  int max_failures = 2;             // per goal, then it is blacklisted
  double blacklist_radius = 0.5;    // m
  double visited_radius = 0.35;     // m, around a reached goal
  int blacklist_retries = 1;
  double escape_radius = 0.6;       // m, the path check ignores blocked cells this close
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ExploreBehaviorOptions, strategy, planner, frontiers, evaluator,
                                                information_gain, theta_star, visibility_graph, follower,
                                                waypoint_speed, waypoint_tolerance,
                                                reselect_period, target_seen_fraction, min_reselect_interval,
                                                min_goal_distance, look_timeout, stuck_timeout, blocked_timeout, stuck_progress, backoff_speed,
                                                backoff_time, max_failures, blacklist_radius, visited_radius,
                                                blacklist_retries, escape_radius)

// An empty string when the options are usable, else what is wrong (an unknown strategy
// or planner name, a non-positive period or speed).
std::string ValidateExploreOptions(const ExploreBehaviorOptions& options);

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
  const control::HolonomicPathFollower& follower() const { return follower_; }
  std::string_view strategy_name() const { return strategy_->name(); }
  std::string_view planner_name() const { return planner_->name(); }
  const std::vector<exploration::Frontier>& frontiers() const { return frontiers_; }
  const std::optional<Eigen::Vector2d>& goal() const { return goal_; }
  // Bumped when the path, goal or frontiers change.
  uint64_t plan_version() const { return plan_version_; }

  // Figures for benchmarks: the wall time of every (re)plan (frontier search, evaluation,
  // goal choice and path), their count and the number of recoveries.
  const std::vector<double>& planning_ms() const { return planning_ms_; }
  int replans() const { return replans_; }
  int recoveries() const { return recoveries_; }
  // Why the last (re)plan happened: "no goal", "map grew", "goal blocked", "path blocked",
  // "target seen", "period", "goal reached" or "looked".
  const char* last_reason() const { return last_reason_; }
  const std::vector<exploration::BlacklistEntry>& blacklist() const { return blacklist_; }

 private:
  enum class Phase { kSelecting, kNavigating, kLooking, kRecovering, kDone };

  void BindLineCheck(const mapping::Mapper& mapper);
  void RefreshCandidates(const ExploreTickInput& input, const mapping::Mapper& mapper);
  // Chooses a goal and plans to it; false when none can be had this tick (and the
  // behaviour has succeeded when no candidate is left).
  bool SelectAndPlan(const ExploreTickInput& input, const mapping::Mapper& mapper);
  // Why the behaviour should select again this tick, or nullptr.
  const char* ReselectReason(const ExploreTickInput& input, const mapping::Mapper& mapper) const;
  // True when less than target_seen_fraction of the target frontier is still frontier.
  bool TargetSeen(const mapping::Mapper& mapper) const;
  // True when look_at is outside the follower's look tolerance from the current heading.
  bool NeedsLook(const Eigen::Vector3d& pose) const;
  // Turns to look at the target; the goal counts as reached.
  void StartLook(double time);
  // Starts backing away; true when the goal was given up (blacklisted).
  bool StartRecovery(const ExploreTickInput& input, const mapping::Mapper& mapper,
                     const control::SafetyLayer& safety);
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
  std::vector<exploration::BlacklistEntry> blacklisted_frontiers_;  // by centroid
  std::optional<Eigen::Vector2d> target_centroid_;
  uint64_t blacklist_map_version_ = 0;
  int retries_left_ = 0;
  std::optional<Eigen::Vector2d> goal_;
  Eigen::Vector2d look_at_ = Eigen::Vector2d::Zero();
  std::vector<int> target_cells_;       // the target frontier's cells when it was chosen
  uint64_t target_geometry_version_ = 0;
  std::optional<Eigen::Vector2d> failed_goal_;  // the goal of the last stuck episode
  int failed_count_ = 0;
  double last_reselect_ = -1e9;
  // Progress along the path to the current goal, and of the base itself.
  double progress_time_ = 0.0;
  double best_remaining_ = 1e9;
  Eigen::Vector2d motion_anchor_ = Eigen::Vector2d::Zero();
  double motion_time_ = 0.0;
  double blocked_since_ = -1.0;     // when the safety layer began stopping the base
  double recovery_until_ = 0.0;
  double look_until_ = 0.0;
  Eigen::Vector2d recovery_direction_ = Eigen::Vector2d::Zero();  // base frame
  uint64_t plan_version_ = 0;
  std::vector<double> planning_ms_;
  int replans_ = 0;
  int recoveries_ = 0;
  bool line_check_bound_ = false;
  const char* last_reason_ = "no goal";
};

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_EXPLORE_BEHAVIOR_H_
