// ExplorationStrategy: chooses the next exploration goal among the reachable frontier
// candidates (a small abstract class, as Nav2's plugin interfaces). Implementations:
//   InformationGainStrategy  ours: path length against expected gain, with hysteresis
//   NearestFrontierStrategy  baseline: the shortest path
//   LidarAheadStrategy       the source report's: the frontier cell nearest the point the
//                            straight-ahead lidar ray ends at
#ifndef YOUBOT_SERVER_AUTONOMY_EXPLORATION_EXPLORATION_STRATEGY_H_
#define YOUBOT_SERVER_AUTONOMY_EXPLORATION_EXPLORATION_STRATEGY_H_

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "server/autonomy/exploration/frontier_detector.h"
#include "server/autonomy/exploration/frontier_evaluator.h"

namespace youbot::autonomy::exploration {

struct ExplorationContext {
  const std::vector<Frontier>* frontiers = nullptr;
  const std::vector<FrontierCandidate>* candidates = nullptr;
  Eigen::Vector3d robot_pose = Eigen::Vector3d::Zero();         // map frame
  Eigen::Vector2d robot_velocity = Eigen::Vector2d::Zero();     // map frame, m/s
  std::optional<Eigen::Vector2d> current_goal;                  // the goal being pursued
  std::optional<Eigen::Vector2d> lidar_ahead;                   // end of the straight-ahead ray
  const mapping::GridGeometry* geometry = nullptr;
};

struct ExplorationGoal {
  int candidate = 0;                                     // index into context.candidates
  Eigen::Vector2d goal = Eigen::Vector2d::Zero();        // where to drive
  Eigen::Vector2d look_at = Eigen::Vector2d::Zero();     // what to face on arrival
};

class ExplorationStrategy {
 public:
  virtual ~ExplorationStrategy() = default;
  // The next goal, or nullopt when there is no candidate.
  virtual std::optional<ExplorationGoal> Select(const ExplorationContext& context) = 0;
  virtual std::string_view name() const = 0;
};

struct InformationGainOptions {
  double gain_weight = 0.3;       // m of path worth one m^2 of unknown area
  double gain_cap = 12.0;         // m^2, more unknown area counts no more
  double turn_weight = 1.0;       // m of path per rad between heading of travel and goal direction
  double size_weight = 0.0;       // m of path per frontier cell
  double hysteresis = 1.0;        // m, the current goal's advantage
  double hysteresis_radius = 0.6; // m, a candidate this close to the current goal is the same goal
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(InformationGainOptions, gain_weight, gain_cap, turn_weight,
                                                size_weight, hysteresis, hysteresis_radius)

// Cost = path length + turn_weight * |turn| - gain_weight * min(gain, cap)
//        - size_weight * size - hysteresis (for the current goal); the lowest wins.
class InformationGainStrategy final : public ExplorationStrategy {
 public:
  explicit InformationGainStrategy(const InformationGainOptions& options = {});
  std::optional<ExplorationGoal> Select(const ExplorationContext& context) override;
  std::string_view name() const override { return "information_gain"; }
  // The cost the strategy gives a candidate.
  double Cost(const ExplorationContext& context, const FrontierCandidate& candidate) const;

 private:
  InformationGainOptions options_;
};

class NearestFrontierStrategy final : public ExplorationStrategy {
 public:
  std::optional<ExplorationGoal> Select(const ExplorationContext& context) override;
  std::string_view name() const override { return "nearest_frontier"; }
};

class LidarAheadStrategy final : public ExplorationStrategy {
 public:
  std::optional<ExplorationGoal> Select(const ExplorationContext& context) override;
  std::string_view name() const override { return "lidar_ahead"; }
};

// "information_gain" (default), "nearest_frontier" or "lidar_ahead"; nullptr otherwise.
std::unique_ptr<ExplorationStrategy> MakeExplorationStrategy(std::string_view name,
                                                             const InformationGainOptions& options = {});

}  // namespace youbot::autonomy::exploration

#endif  // YOUBOT_SERVER_AUTONOMY_EXPLORATION_EXPLORATION_STRATEGY_H_
