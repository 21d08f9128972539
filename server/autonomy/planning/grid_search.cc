#include "server/autonomy/planning/grid_search.h"

#include <algorithm>
#include <cmath>

#include "server/autonomy/mapping/ray_tracer.h"

namespace youbot::autonomy::planning {
namespace {

using mapping::InflationCostmap;

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};

bool HeapLess(const std::pair<float, int>& a, const std::pair<float, int>& b) { return a.first > b.first; }

bool OnBorder(const mapping::GridGeometry& g, int x, int y) {
  return x <= 0 || y <= 0 || x >= g.width - 1 || y >= g.height - 1;
}

}  // namespace

GridSearch::GridSearch(const GridSearchOptions& options) : options_(options) {}

void GridSearch::Prepare(const InflationCostmap& costmap, int start) {
  if (!(costmap.geometry() == geometry_) || mark_.size() != static_cast<size_t>(costmap.geometry().size())) {
    geometry_ = costmap.geometry();
    g_.assign(geometry_.size(), kUnreached);
    parent_.assign(geometry_.size(), -1);
    mark_.assign(geometry_.size(), 0);
    target_.assign(geometry_.size(), 0);
    border_.assign(geometry_.size(), 0);
    for (int y = 0; y < geometry_.height; ++y) {
      for (int x = 0; x < geometry_.width; ++x) {
        if (OnBorder(geometry_, x, y)) border_[geometry_.Index(x, y)] = 1;
      }
    }
    current_ = 0;
  }
  if (++current_ >= 0x7fffffffu) {
    std::fill(mark_.begin(), mark_.end(), 0);
    std::fill(target_.begin(), target_.end(), 0);
    current_ = 1;
  }
  const double res = geometry_.resolution;
  // The escape applies only to a start the robot could not be planned into.
  escape_cells_ = costmap.IsTraversable(start) ? 0 : static_cast<int>(std::ceil(options_.start_escape_radius / res));
  start_cell_ = geometry_.CellOf(start);
  source_ = start;
  expanded_ = 0;
  for (int c = 0; c < 256; ++c) {
    const double factor = 1.0 + options_.cost_weight * std::min(c, InflationCostmap::kInscribed - 1) /
                                    static_cast<double>(InflationCostmap::kInscribed - 1);
    step_cost_[0][c] = static_cast<float>(res * factor);
    step_cost_[1][c] = static_cast<float>(res * std::sqrt(2.0) * factor);
  }
}

bool GridSearch::MayEnter(int cell, int x, int y, uint8_t cost) const {
  if (border_[cell]) return false;
  if (cost < InflationCostmap::kInscribed) return true;
  if (cost != InflationCostmap::kInscribed) return false;
  const int ex = x - start_cell_.x();
  const int ey = y - start_cell_.y();
  return ex * ex + ey * ey <= escape_cells_ * escape_cells_;
}

bool GridSearch::Enterable(const InflationCostmap& costmap, int start, int cell) const {
  const auto& g = costmap.geometry();
  const Eigen::Vector2i c = g.CellOf(cell);
  if (OnBorder(g, c.x(), c.y())) return false;
  const uint8_t cost = costmap.cost(cell);
  if (cost < InflationCostmap::kInscribed) return true;
  if (cost != InflationCostmap::kInscribed || costmap.IsTraversable(start)) return false;
  const Eigen::Vector2i d = c - g.CellOf(start);
  const int r = static_cast<int>(std::ceil(options_.start_escape_radius / g.resolution));
  return d.squaredNorm() <= r * r;
}

double GridSearch::StepCost(const InflationCostmap& costmap, int cell, double step) const {
  const double c = std::min<int>(costmap.cost(cell), InflationCostmap::kInscribed - 1);
  return step * (1.0 + options_.cost_weight * c / (InflationCostmap::kInscribed - 1));
}

std::optional<int> GridSearch::Snap(const InflationCostmap& costmap, int start, int cell) const {
  const auto& g = costmap.geometry();
  if (Enterable(costmap, start, cell)) return cell;
  const int r = static_cast<int>(std::ceil(options_.goal_snap_radius / g.resolution));
  const Eigen::Vector2i c = g.CellOf(cell);
  std::optional<int> best;
  int best_d2 = r * r + 1;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int d2 = dx * dx + dy * dy;
      const Eigen::Vector2i n = c + Eigen::Vector2i(dx, dy);
      if (d2 >= best_d2 || !g.Contains(n) || OnBorder(g, n.x(), n.y())) continue;
      const int i = g.Index(n);
      if (costmap.cost(i) < InflationCostmap::kInscribed) {
        best = i;
        best_d2 = d2;
      }
    }
  }
  return best;
}

std::optional<std::vector<int>> GridSearch::AStar(const InflationCostmap& costmap, int start, int goal) {
  Prepare(costmap, start);
  const auto& g = geometry_;
  if (border_[start] || border_[goal]) return std::nullopt;
  const double res = g.resolution;
  const int w = g.width;
  const Eigen::Vector2i goal_cell = g.CellOf(goal);
  const float straight = static_cast<float>(res);
  const float diagonal_extra = static_cast<float>(res * (std::sqrt(2.0) - 1.0));
  auto heuristic = [&](int x, int y) {
    const int dx = std::abs(x - goal_cell.x());
    const int dy = std::abs(y - goal_cell.y());
    return straight * static_cast<float>(std::max(dx, dy)) + diagonal_extra * static_cast<float>(std::min(dx, dy));
  };
  const int offset[8] = {1, -1, w, -w, w + 1, -w + 1, w - 1, -w - 1};
  const uint8_t* costs = costmap.costs().data();
  const uint32_t open = open_mark();
  const uint32_t closed = closed_mark();
  heap_.clear();
  g_[start] = 0.0f;
  parent_[start] = -1;
  mark_[start] = open;
  heap_.emplace_back(heuristic(start_cell_.x(), start_cell_.y()), start);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), HeapLess);
    const int cell = heap_.back().second;
    heap_.pop_back();
    if (mark_[cell] == closed) continue;
    mark_[cell] = closed;
    ++expanded_;
    if (cell == goal) return PathTo(goal);
    const int cx = cell % w;
    const int cy = cell / w;
    const float d = g_[cell];
    for (int k = 0; k < 8; ++k) {
      const int n = cell + offset[k];
      const uint32_t m = mark_[n];
      if (m == closed) continue;
      const uint8_t cost = costs[n];
      const int nx = cx + kDx[k];
      const int ny = cy + kDy[k];
      if (!MayEnter(n, nx, ny, cost)) continue;
      const float tentative = d + step_cost_[k < 4 ? 0 : 1][cost];
      if (m != open || tentative < g_[n]) {
        mark_[n] = open;
        g_[n] = tentative;
        parent_[n] = cell;
        heap_.emplace_back(tentative + heuristic(nx, ny), n);
        std::push_heap(heap_.begin(), heap_.end(), HeapLess);
      }
    }
  }
  return std::nullopt;
}

void GridSearch::Dijkstra(const InflationCostmap& costmap, int start, int stop_at, float max_distance) {
  Prepare(costmap, start);
  int remaining = 0;
  if (stop_at >= 0 && stop_at < geometry_.size()) {
    target_[stop_at] = current_;
    remaining = 1;
  }
  RunDijkstra(costmap, start, remaining, max_distance);
}

void GridSearch::DijkstraToAll(const InflationCostmap& costmap, int start, const std::vector<int>& targets) {
  Prepare(costmap, start);
  int remaining = 0;
  for (int t : targets) {
    if (t < 0 || t >= geometry_.size() || target_[t] == current_) continue;
    target_[t] = current_;
    ++remaining;
  }
  // No target: nothing to settle (an empty list does not mean "search everything").
  if (remaining == 0) return;
  RunDijkstra(costmap, start, remaining, std::numeric_limits<float>::infinity());
}

void GridSearch::RunDijkstra(const InflationCostmap& costmap, int start, int remaining, float max_distance) {
  if (border_[start]) return;
  const auto& g = geometry_;
  const int w = g.width;
  // Dial's bucket queue with buckets as wide as the cheapest step: a cell cannot improve
  // another of its own bucket, so popping a bucket in any order is still exact. A ring
  // of buckets (a power of two) covers the costliest step.
  const float width = static_cast<float>(g.resolution);
  const float inverse_width = 1.0f / width;
  int ring = 1;
  while (ring < static_cast<int>(std::ceil(step_cost_[1][255] * inverse_width)) + 2) ring *= 2;
  const long mask = ring - 1;
  buckets_.resize(ring);
  for (auto& b : buckets_) b.clear();
  const int offset[8] = {1, -1, w, -w, w + 1, -w + 1, w - 1, -w - 1};
  const uint8_t* costs = costmap.costs().data();
  const uint8_t* border = border_.data();
  const uint32_t open = open_mark();
  const uint32_t closed = closed_mark();
  const uint32_t target = current_;
  const bool stop = remaining > 0;
  const int r2 = escape_cells_ * escape_cells_;
  g_[start] = 0.0f;
  parent_[start] = -1;
  mark_[start] = open;
  buckets_[0].push_back(start);
  size_t pending = 1;
  for (long bucket = 0; pending > 0; ++bucket) {
    if (static_cast<float>(bucket) * width > max_distance) break;
    auto& list = buckets_[bucket & mask];
    for (size_t k = 0; k < list.size(); ++k) {
      const int cell = list[k];
      --pending;
      if (mark_[cell] == closed) continue;
      mark_[cell] = closed;
      ++expanded_;
      if (stop && target_[cell] == target && --remaining == 0) {
        pending = 0;
        break;
      }
      const float d = g_[cell];
      int cx = -1;
      int cy = -1;
      for (int j = 0; j < 8; ++j) {
        const int n = cell + offset[j];
        const uint32_t m = mark_[n];
        if (m == closed || border[n]) continue;
        const uint8_t cost = costs[n];
        if (cost >= InflationCostmap::kInscribed) {
          if (cost != InflationCostmap::kInscribed) continue;
          if (cx < 0) {
            cx = cell % w;
            cy = cell / w;
          }
          const int ex = cx + kDx[j] - start_cell_.x();
          const int ey = cy + kDy[j] - start_cell_.y();
          if (ex * ex + ey * ey > r2) continue;
        }
        const float tentative = d + step_cost_[j < 4 ? 0 : 1][cost];
        if (m != open || tentative < g_[n]) {
          mark_[n] = open;
          g_[n] = tentative;
          parent_[n] = cell;
          const long index = std::max(bucket + 1, static_cast<long>(tentative * inverse_width));
          buckets_[index & mask].push_back(n);
          ++pending;
        }
      }
    }
    list.clear();
  }
  for (auto& b : buckets_) b.clear();
}

std::vector<int> GridSearch::PathTo(int cell) const {
  std::vector<int> path;
  if (!reached(cell)) return path;
  for (int c = cell; c != -1; c = parent_[c]) path.push_back(c);
  std::reverse(path.begin(), path.end());
  return path;
}

bool LineOfSight(const InflationCostmap& costmap, const Eigen::Vector2i& a, const Eigen::Vector2i& b,
                 uint8_t max_cost, const Eigen::Vector2i& escape_center, int escape_cells) {
  const auto& g = costmap.geometry();
  const uint8_t limit = std::min<uint8_t>(max_cost, InflationCostmap::kInscribed - 1);
  const int r2 = escape_cells * escape_cells;
  return mapping::TraceLine(a, b, [&](int x, int y) {
    if (x < 0 || y < 0 || x >= g.width || y >= g.height) return false;
    const uint8_t cost = costmap.cost(g.Index(x, y));
    if (cost <= limit) return true;
    if (cost != InflationCostmap::kInscribed || escape_cells < 0) return false;
    const int ex = x - escape_center.x();
    const int ey = y - escape_center.y();
    return ex * ex + ey * ey <= r2;
  });
}

}  // namespace youbot::autonomy::planning
