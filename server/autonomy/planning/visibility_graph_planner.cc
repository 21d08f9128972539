#include "server/autonomy/planning/visibility_graph_planner.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "server/autonomy/planning/grid_search.h"

namespace youbot::autonomy::planning {

using mapping::InflationCostmap;

std::vector<int> FindCorners(const InflationCostmap& costmap) {
  const auto& g = costmap.geometry();
  std::vector<int> corners;
  auto free = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < g.width && y < g.height && costmap.IsTraversable(g.Index(x, y));
  };
  for (int y = 1; y + 1 < g.height; ++y) {
    for (int x = 1; x + 1 < g.width; ++x) {
      if (!free(x, y)) continue;
      for (int dx : {-1, 1}) {
        bool corner = false;
        for (int dy : {-1, 1}) {
          if (!free(x + dx, y + dy) && free(x + dx, y) && free(x, y + dy)) corner = true;
        }
        if (corner) {
          corners.push_back(g.Index(x, y));
          break;
        }
      }
    }
  }
  return corners;
}

VisibilityGraphPlanner::VisibilityGraphPlanner(const VisibilityGraphOptions& options) : options_(options) {}

std::optional<Path> VisibilityGraphPlanner::Plan(const InflationCostmap& costmap, const Eigen::Vector2d& start,
                                                 const Eigen::Vector2d& goal) {
  const auto& g = costmap.geometry();
  const Eigen::Vector2i start_cell = g.CellAt(start);
  const Eigen::Vector2i goal_cell = g.CellAt(goal);
  if (!g.Contains(start_cell) || !g.Contains(goal_cell)) return std::nullopt;
  GridSearchOptions snap_options;
  snap_options.start_escape_radius = options_.start_escape_radius;
  snap_options.goal_snap_radius = options_.goal_snap_radius;
  const GridSearch snapper(snap_options);
  const auto goal_index = snapper.Snap(costmap, g.Index(start_cell), g.Index(goal_cell));
  if (!goal_index) return std::nullopt;
  if (costmap.version() != corners_version_) {
    corners_ = FindCorners(costmap);
    corners_version_ = costmap.version();
  }
  // Node 0 is the start, node 1 the goal, the rest corners.
  std::vector<Eigen::Vector2i> nodes{start_cell, g.CellOf(*goal_index)};
  nodes.reserve(corners_.size() + 2);
  for (int c : corners_) nodes.push_back(g.CellOf(c));
  const int n = static_cast<int>(nodes.size());
  const int escape = costmap.IsTraversable(g.Index(start_cell))
                         ? -1
                         : static_cast<int>(std::ceil(options_.start_escape_radius / g.resolution));
  const double max_edge = options_.max_edge_length / g.resolution;
  std::vector<double> dist(n, 1e30);
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  auto h = [&](int i) { return (nodes[i] - nodes[1]).cast<double>().norm(); };
  dist[0] = 0.0;
  open.emplace(h(0), 0);
  while (!open.empty()) {
    const int u = open.top().second;
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    if (u == 1) break;
    for (int v = 1; v < n; ++v) {
      if (closed[v]) continue;
      const double length = (nodes[v] - nodes[u]).cast<double>().norm();
      if (length > max_edge || dist[u] + length >= dist[v]) continue;
      if (!LineOfSight(costmap, nodes[u], nodes[v], InflationCostmap::kInscribed - 1, start_cell, escape)) continue;
      dist[v] = dist[u] + length;
      parent[v] = u;
      open.emplace(dist[v] + h(v), v);
    }
  }
  if (!closed[1]) return std::nullopt;
  std::vector<int> chain;
  for (int v = 1; v != -1; v = parent[v]) chain.push_back(v);
  std::reverse(chain.begin(), chain.end());
  Path path{start};
  for (size_t i = 1; i < chain.size(); ++i) path.push_back(g.CenterOf(nodes[chain[i]]));
  return path;
}

}  // namespace youbot::autonomy::planning
