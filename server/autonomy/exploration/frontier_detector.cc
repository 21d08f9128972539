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
  std::vector<Frontier> frontiers;
  const auto& g = grid.geometry();
  // Frontier cells touch a known cell, so they lie in the known box grown by one.
  const mapping::CellBox box = grid.known_box().Grown(1).Clipped(g.width, g.height);
  if (box.empty()) return frontiers;
  const int bw = box.width();
  const int bh = box.height();
  std::vector<uint8_t> mark(static_cast<size_t>(bw) * bh, 0);  // 1 frontier, 2 clustered
  const uint8_t* state = grid.states().data();
  constexpr uint8_t kUnknown = static_cast<uint8_t>(mapping::CellState::kUnknown);
  constexpr uint8_t kFree = static_cast<uint8_t>(mapping::CellState::kFree);
  for (int y = box.min.y(); y <= box.max.y(); ++y) {
    for (int x = box.min.x(); x <= box.max.x(); ++x) {
      const int i = g.Index(x, y);
      if (state[i] != kUnknown) continue;
      const bool frontier = (x > 0 && state[i - 1] == kFree) || (x + 1 < g.width && state[i + 1] == kFree) ||
                            (y > 0 && state[i - g.width] == kFree) ||
                            (y + 1 < g.height && state[i + g.width] == kFree);
      if (frontier) mark[(y - box.min.y()) * bw + (x - box.min.x())] = 1;
    }
  }
  std::vector<int> stack;
  for (int seed = 0; seed < bw * bh; ++seed) {
    if (mark[seed] != 1) continue;
    Frontier frontier;
    stack.assign(1, seed);
    mark[seed] = 2;
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int lx = c % bw;
      const int ly = c / bw;
      frontier.cells.push_back(g.Index(lx + box.min.x(), ly + box.min.y()));
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = lx + dx;
          const int ny = ly + dy;
          if (nx < 0 || ny < 0 || nx >= bw || ny >= bh) continue;
          const int n = ny * bw + nx;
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
