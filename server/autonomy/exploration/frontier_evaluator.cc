#include "server/autonomy/exploration/frontier_evaluator.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::exploration {

FrontierEvaluator::FrontierEvaluator(const FrontierEvaluatorOptions& options)
    : options_(options), search_(options.search) {}

std::vector<FrontierCandidate> FrontierEvaluator::Evaluate(const mapping::LogOddsGrid& grid,
                                                           const mapping::InflationCostmap& costmap,
                                                           const std::vector<Frontier>& frontiers,
                                                           const Eigen::Vector2d& robot,
                                                           const std::vector<BlacklistEntry>& blacklist,
                                                           const std::vector<BlacklistEntry>& excluded_frontiers) {
  std::vector<FrontierCandidate> candidates;
  const auto& g = costmap.geometry();
  const Eigen::Vector2i robot_cell = g.CellAt(robot);
  if (frontiers.empty() || !g.Contains(robot_cell) || !(grid.geometry() == g)) return candidates;

  if (label_.size() != static_cast<size_t>(g.size())) {
    label_.assign(g.size(), -1);
    depth_.assign(g.size(), 0);
    stamp_.assign(g.size(), 0);
    current_ = 0;
  }
  if (++current_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    current_ = 1;
  }
  // 1. Breadth-first from all frontier cells at once, each cell labelled by its cluster.
  std::vector<int>& queue = queue_;
  queue.clear();
  for (size_t f = 0; f < frontiers.size(); ++f) {
    for (int c : frontiers[f].cells) {
      stamp_[c] = current_;
      label_[c] = static_cast<int>(f);
      depth_[c] = 0;
      queue.push_back(c);
    }
  }
  const int max_depth = static_cast<int>(std::ceil(options_.view_radius / g.resolution));
  std::vector<std::vector<int>> viewpoints(frontiers.size());
  targets_.clear();
  const int w = g.width;
  const uint8_t* states = grid.states().data();
  constexpr uint8_t kFreeState = static_cast<uint8_t>(mapping::CellState::kFree);
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    const int x = c % w;
    const int y = c / w;
    if (depth_[c] > 0 && costmap.IsTraversable(c)) {
      viewpoints[label_[c]].push_back(c);
      targets_.push_back(c);
    }
    if (depth_[c] >= max_depth) continue;
    const int x0 = x > 0 ? -1 : 0, x1 = x + 1 < w ? 1 : 0;
    const int y0 = y > 0 ? -1 : 0, y1 = y + 1 < g.height ? 1 : 0;
    for (int dy = y0; dy <= y1; ++dy) {
      for (int dx = x0; dx <= x1; ++dx) {
        const int n = c + dy * w + dx;
        if (stamp_[n] == current_ || states[n] != kFreeState) continue;  // (the cell itself is stamped)
        stamp_[n] = current_;
        label_[n] = label_[c];
        depth_[n] = depth_[c] + 1;
        queue.push_back(n);
      }
    }
  }
  // 2. Path lengths from the robot.
  if (options_.stop_at_viewpoints) {
    search_.DijkstraToAll(costmap, g.Index(robot_cell), targets_);
  } else {
    search_.Dijkstra(costmap, g.Index(robot_cell));
  }
  // 3. Only reachable viewpoints count.
  for (auto& cells : viewpoints) {
    cells.erase(std::remove_if(cells.begin(), cells.end(), [&](int c) { return !search_.reached(c); }), cells.end());
  }
  // The unknown cells in the square around a centroid, counted directly (a few thousand
  // reads per cluster, cheaper than a table over the whole grid).
  const int gain_cells = static_cast<int>(std::ceil(options_.gain_radius / g.resolution));
  const uint8_t* state = grid.states().data();
  constexpr uint8_t kUnknown = static_cast<uint8_t>(mapping::CellState::kUnknown);
  auto unknown_in = [&](const Eigen::Vector2i& c) {
    const int x0 = std::clamp(c.x() - gain_cells, 0, g.width);
    const int x1 = std::clamp(c.x() + gain_cells + 1, 0, g.width);
    const int y0 = std::clamp(c.y() - gain_cells, 0, g.height);
    const int y1 = std::clamp(c.y() + gain_cells + 1, 0, g.height);
    int count = 0;
    for (int y = y0; y < y1; ++y) {
      const uint8_t* row = state + static_cast<size_t>(y) * g.width;
      for (int x = x0; x < x1; ++x) count += row[x] == kUnknown;
    }
    return count;
  };
  auto blacklisted = [&](const Eigen::Vector2d& p) {
    return std::any_of(blacklist.begin(), blacklist.end(),
                       [&](const BlacklistEntry& e) { return (p - e.point).squaredNorm() < e.radius * e.radius; });
  };
  auto excluded = [&](const Eigen::Vector2d& p) {
    return std::any_of(excluded_frontiers.begin(), excluded_frontiers.end(),
                       [&](const BlacklistEntry& e) { return (p - e.point).squaredNorm() < e.radius * e.radius; });
  };
  for (size_t f = 0; f < frontiers.size(); ++f) {
    if (excluded(frontiers[f].centroid)) continue;
    auto& cells = viewpoints[f];
    cells.erase(std::remove_if(cells.begin(), cells.end(), [&](int c) { return blacklisted(g.CenterOf(c)); }),
                cells.end());
    if (cells.empty()) continue;
    FrontierCandidate candidate;
    candidate.frontier = static_cast<int>(f);
    candidate.size = frontiers[f].size();
    candidate.centroid = frontiers[f].centroid;
    const int best = *std::min_element(cells.begin(), cells.end(),
                                       [&](int a, int b) { return search_.distance(a) < search_.distance(b); });
    candidate.goal = g.CenterOf(best);
    candidate.path_length = search_.distance(best);
    candidate.straight_distance = (candidate.goal - robot).norm();
    candidate.information_gain = unknown_in(g.CellAt(frontiers[f].centroid)) * g.resolution * g.resolution;
    const size_t step = std::max<size_t>(1, cells.size() / std::max(1, options_.max_viewpoints));
    for (size_t i = 0; i < cells.size(); i += step) candidate.viewpoints.push_back(g.CenterOf(cells[i]));
    candidates.push_back(std::move(candidate));
  }
  return candidates;
}

}  // namespace youbot::autonomy::exploration
