#include "server/autonomy/exploration/frontier_detector.h"

namespace youbot::autonomy::exploration {

bool IsFrontierCell(const mapping::LogOddsGrid& grid, int index) {
  if (!grid.IsUnknown(index)) return false;
  const auto& g = grid.geometry();
  const int x = index % g.width;
  const int y = index / g.width;
  return (x > 0 && grid.IsFree(index - 1)) || (x + 1 < g.width && grid.IsFree(index + 1)) ||
         (y > 0 && grid.IsFree(index - g.width)) || (y + 1 < g.height && grid.IsFree(index + g.width));
}

std::vector<Frontier> FindFrontiers(const mapping::LogOddsGrid& grid, const FrontierOptions& options) {
  const auto& g = grid.geometry();
  std::vector<uint8_t> mark(g.size(), 0);  // 1 frontier, 2 clustered
  for (int i = 0; i < g.size(); ++i) {
    if (IsFrontierCell(grid, i)) mark[i] = 1;
  }
  std::vector<Frontier> frontiers;
  std::vector<int> stack;
  for (int seed = 0; seed < g.size(); ++seed) {
    if (mark[seed] != 1) continue;
    Frontier frontier;
    stack.assign(1, seed);
    mark[seed] = 2;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      frontier.cells.push_back(c);
      const int x = c % g.width;
      const int y = c / g.width;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
          const int n = ny * g.width + nx;
          if (mark[n] == 1) {
            mark[n] = 2;
            stack.push_back(n);
          }
        }
      }
    }
    if (frontier.size() < options.min_cluster_size) continue;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (int c : frontier.cells) sum += g.CenterOf(c);
    frontier.centroid = sum / frontier.size();
    frontiers.push_back(std::move(frontier));
  }
  return frontiers;
}

}  // namespace youbot::autonomy::exploration
