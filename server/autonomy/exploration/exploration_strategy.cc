#include "server/autonomy/exploration/exploration_strategy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace youbot::autonomy::exploration {
namespace {

double AngleBetween(double a, double b) {
  double d = std::fmod(a - b + std::numbers::pi, 2.0 * std::numbers::pi);
  if (d < 0) d += 2.0 * std::numbers::pi;
  return std::abs(d - std::numbers::pi);
}

}  // namespace

InformationGainStrategy::InformationGainStrategy(const InformationGainOptions& options) : options_(options) {}

double InformationGainStrategy::Cost(const ExplorationContext& context, const FrontierCandidate& c) const {
  const Eigen::Vector2d robot = context.robot_pose.head<2>();
  const Eigen::Vector2d to_goal = c.goal - robot;
  // The heading of travel: the velocity when moving, else where the base faces.
  const double heading = context.robot_velocity.norm() > 0.1
                             ? std::atan2(context.robot_velocity.y(), context.robot_velocity.x())
                             : context.robot_pose.z();
  const double turn = to_goal.norm() > 0.3 ? AngleBetween(std::atan2(to_goal.y(), to_goal.x()), heading) : 0.0;
  double cost = c.path_length + options_.turn_weight * turn -
                options_.gain_weight * std::min(c.information_gain, options_.gain_cap) - options_.size_weight * c.size;
  if (context.current_goal &&
      (c.goal - *context.current_goal).norm() < options_.hysteresis_radius) {
    cost -= options_.hysteresis;
  }
  return cost;
}

std::optional<ExplorationGoal> InformationGainStrategy::Select(const ExplorationContext& context) {
  const auto& candidates = *context.candidates;
  if (candidates.empty()) return std::nullopt;
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const double cost = Cost(context, candidates[i]);
    if (cost < best_cost) {
      best_cost = cost;
      best = static_cast<int>(i);
    }
  }
  return ExplorationGoal{best, candidates[best].goal, candidates[best].centroid};
}

std::optional<ExplorationGoal> NearestFrontierStrategy::Select(const ExplorationContext& context) {
  const auto& candidates = *context.candidates;
  if (candidates.empty()) return std::nullopt;
  const auto it = std::min_element(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.path_length < b.path_length;
  });
  return ExplorationGoal{static_cast<int>(it - candidates.begin()), it->goal, it->centroid};
}

std::optional<ExplorationGoal> LidarAheadStrategy::Select(const ExplorationContext& context) {
  const auto& candidates = *context.candidates;
  if (candidates.empty()) return std::nullopt;
  const Eigen::Vector2d ahead =
      context.lidar_ahead.value_or(context.robot_pose.head<2>() +
                                   Eigen::Vector2d(std::cos(context.robot_pose.z()), std::sin(context.robot_pose.z())));
  // The frontier cell nearest the straight-ahead point, over every reachable cluster.
  int best_candidate = 0;
  Eigen::Vector2d best_cell = candidates[0].centroid;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Frontier& f = (*context.frontiers)[candidates[i].frontier];
    for (int cell : f.cells) {
      const Eigen::Vector2d p = context.geometry->CenterOf(cell);
      const double d = (p - ahead).squaredNorm();
      if (d < best) {
        best = d;
        best_cell = p;
        best_candidate = static_cast<int>(i);
      }
    }
  }
  const auto& c = candidates[best_candidate];
  Eigen::Vector2d goal = c.goal;
  double nearest = std::numeric_limits<double>::infinity();
  for (const auto& v : c.viewpoints) {
    const double d = (v - best_cell).squaredNorm();
    if (d < nearest) {
      nearest = d;
      goal = v;
    }
  }
  return ExplorationGoal{best_candidate, goal, best_cell};
}

std::unique_ptr<ExplorationStrategy> MakeExplorationStrategy(std::string_view name,
                                                             const InformationGainOptions& options) {
  if (name.empty() || name == "information_gain") return std::make_unique<InformationGainStrategy>(options);
  if (name == "nearest_frontier") return std::make_unique<NearestFrontierStrategy>();
  if (name == "lidar_ahead") return std::make_unique<LidarAheadStrategy>();
  return nullptr;
}

}  // namespace youbot::autonomy::exploration
