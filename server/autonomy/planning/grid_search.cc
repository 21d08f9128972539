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

}  // namespace

GridSearch::GridSearch(const GridSearchOptions& options) : options_(options) {}

void GridSearch::Prepare(const InflationCostmap& costmap) {
  if (!(costmap.geometry() == geometry_) || stamp_.size() != static_cast<size_t>(costmap.geometry().size())) {
    geometry_ = costmap.geometry();
    g_.assign(geometry_.size(), kUnreached);
    parent_.assign(geometry_.size(), -1);
    stamp_.assign(geometry_.size(), 0);
    closed_.assign(geometry_.size(), 0);
    current_ = 0;
  }
  if (++current_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    std::fill(closed_.begin(), closed_.end(), 0);
    current_ = 1;
  }
  escape_cells_ = static_cast<int>(std::ceil(options_.start_escape_radius / geometry_.resolution));
}

bool GridSearch::Enterable(const InflationCostmap& costmap, int start, int cell) const {
  const uint8_t cost = costmap.cost(cell);
  if (cost < InflationCostmap::kInscribed) return true;
  if (cost != InflationCostmap::kInscribed) return false;
  const auto& g = costmap.geometry();
  const Eigen::Vector2i d = g.CellOf(cell) - g.CellOf(start);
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
      if (d2 >= best_d2 || !g.Contains(n)) continue;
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
  Prepare(costmap);
  const auto& g = geometry_;
  const double res = g.resolution;
  const Eigen::Vector2i goal_cell = g.CellOf(goal);
  start_cell_ = g.CellOf(start);
  auto heuristic = [&](int cell) {
    const Eigen::Vector2i c = g.CellOf(cell);
    const int dx = std::abs(c.x() - goal_cell.x());
    const int dy = std::abs(c.y() - goal_cell.y());
    return static_cast<float>(res * (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy)));
  };
  heap_.clear();
  g_[start] = 0.0f;
  parent_[start] = -1;
  stamp_[start] = current_;
  heap_.emplace_back(heuristic(start), start);
  const int r2 = escape_cells_ * escape_cells_;
  const double diagonal = res * std::sqrt(2.0);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), HeapLess);
    const int cell = heap_.back().second;
    heap_.pop_back();
    if (closed_[cell] == current_) continue;
    closed_[cell] = current_;
    if (cell == goal) {
      std::vector<int> path;
      for (int c = goal; c != -1; c = parent_[c]) path.push_back(c);
      std::reverse(path.begin(), path.end());
      return path;
    }
    const int cx = cell % g.width;
    const int cy = cell / g.width;
    for (int k = 0; k < 8; ++k) {
      const int nx = cx + kDx[k];
      const int ny = cy + kDy[k];
      if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
      const int n = ny * g.width + nx;
      if (closed_[n] == current_) continue;
      const uint8_t cost = costmap.cost(n);
      if (cost >= InflationCostmap::kInscribed) {
        if (cost != InflationCostmap::kInscribed) continue;
        const int ex = nx - start_cell_.x();
        const int ey = ny - start_cell_.y();
        if (ex * ex + ey * ey > r2) continue;
      }
      const float tentative = g_[cell] + static_cast<float>(StepCost(costmap, n, k < 4 ? res : diagonal));
      if (stamp_[n] != current_ || tentative < g_[n]) {
        stamp_[n] = current_;
        g_[n] = tentative;
        parent_[n] = cell;
        heap_.emplace_back(tentative + heuristic(n), n);
        std::push_heap(heap_.begin(), heap_.end(), HeapLess);
      }
    }
  }
  return std::nullopt;
}

void GridSearch::Dijkstra(const InflationCostmap& costmap, int start) {
  Prepare(costmap);
  const auto& g = geometry_;
  const double res = g.resolution;
  start_cell_ = g.CellOf(start);
  const int r2 = escape_cells_ * escape_cells_;
  const double diagonal = res * std::sqrt(2.0);
  // Step costs by cell cost, for the two step lengths.
  float step_cost[2][256];
  for (int c = 0; c < 256; ++c) {
    const double factor = 1.0 + options_.cost_weight * std::min(c, 252) / 252.0;
    step_cost[0][c] = static_cast<float>(res * factor);
    step_cost[1][c] = static_cast<float>(diagonal * factor);
  }
  // Dial's bucket queue with buckets as wide as the cheapest step: a cell cannot improve
  // another of its own bucket, so popping a bucket in any order is still exact.
  const float width = static_cast<float>(res);
  const int buckets = static_cast<int>(std::ceil(step_cost[1][255] / width)) + 2;
  buckets_.resize(buckets);
  for (auto& b : buckets_) b.clear();
  g_[start] = 0.0f;
  parent_[start] = -1;
  stamp_[start] = current_;
  buckets_[0].push_back(start);
  size_t pending = 1;
  const uint8_t* costs = costmap.costs().data();
  for (long bucket = 0; pending > 0; ++bucket) {
    auto& list = buckets_[bucket % buckets];
    for (size_t k = 0; k < list.size(); ++k) {
      const int cell = list[k];
      --pending;
      if (closed_[cell] == current_) continue;
      closed_[cell] = current_;
      const float d = g_[cell];
      const int cx = cell % g.width;
      const int cy = cell / g.width;
      for (int j = 0; j < 8; ++j) {
        const int nx = cx + kDx[j];
        const int ny = cy + kDy[j];
        if (nx < 0 || ny < 0 || nx >= g.width || ny >= g.height) continue;
        const int n = ny * g.width + nx;
        if (closed_[n] == current_) continue;
        const uint8_t cost = costs[n];
        if (cost >= InflationCostmap::kInscribed) {
          if (cost != InflationCostmap::kInscribed) continue;
          const int ex = nx - start_cell_.x();
          const int ey = ny - start_cell_.y();
          if (ex * ex + ey * ey > r2) continue;
        }
        const float tentative = d + step_cost[j < 4 ? 0 : 1][cost];
        if (stamp_[n] != current_ || tentative < g_[n]) {
          stamp_[n] = current_;
          g_[n] = tentative;
          parent_[n] = cell;
          buckets_[static_cast<long>(tentative / width) % buckets].push_back(n);
          ++pending;
        }
      }
    }
    list.clear();
  }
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
