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
  search_.Dijkstra(costmap, g.Index(robot_cell));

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
  // Breadth-first from all frontier cells at once, each cell labelled by its cluster.
  std::vector<int> queue;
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
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    const int x = c % g.width;
    const int y = c / g.width;
    if (depth_[c] > 0 && search_.reached(c) && costmap.IsTraversable(c)) viewpoints[label_[c]].push_back(c);
    if (depth_[c] >= max_depth) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx;
        const int ny = y + dy;
        if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
        const int n = ny * g.width + nx;
        if (stamp_[n] == current_ || !grid.IsFree(n)) continue;
        stamp_[n] = current_;
        label_[n] = label_[c];
        depth_[n] = depth_[c] + 1;
        queue.push_back(n);
      }
    }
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
