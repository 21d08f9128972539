#include "sim/world/occupancy_truth.h"

#include <algorithm>
#include <cmath>

#include "sim/scenario/generator.h"

namespace youbot::sim {

bool OccupancyTruth::CellOf(const Eigen::Vector2d& p, int* x, int* y) const {
  const double fx = std::floor((p.x() - origin.x()) / resolution), fy = std::floor((p.y() - origin.y()) / resolution);
  if (!std::isfinite(fx) || !std::isfinite(fy) || fx < 0 || fy < 0 || fx >= width || fy >= height) return false;
  *x = static_cast<int>(fx);
  *y = static_cast<int>(fy);
  return true;
}

Eigen::Vector2d OccupancyTruth::CellCenter(int x, int y) const {
  return origin + resolution * Eigen::Vector2d(x + 0.5, y + 0.5);
}

OccupancyTruth ComputeOccupancyTruth(const Scenario& s, double resolution, double robot_radius, double margin) {
  OccupancyTruth g;
  g.resolution = std::clamp(std::isfinite(resolution) ? resolution : 0.05, 0.005, 1.0);
  if (s.walls.empty()) return g;
  Eigen::Vector2d lo = s.walls[0].start, hi = lo;
  for (const Wall& w : s.walls) {
    const Eigen::Vector2d t = Eigen::Vector2d::Constant(w.thickness / 2);
    lo = lo.cwiseMin(w.start - t).cwiseMin(w.end - t);
    hi = hi.cwiseMax(w.start + t).cwiseMax(w.end + t);
  }
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  g.origin = lo;
  g.width = std::clamp(static_cast<int>(std::ceil((hi.x() - lo.x()) / g.resolution)), 1, 20000);
  g.height = std::clamp(static_cast<int>(std::ceil((hi.y() - lo.y()) / g.resolution)), 1, 20000);
  const size_t n = static_cast<size_t>(g.width) * static_cast<size_t>(g.height);
  g.occupied.assign(n, 0);
  g.reachable.assign(n, 0);
  g.reachable_free.assign(n, 0);
  const double half_cell = g.resolution / 2;

  // Stamps cells within a world-space box [a, b] for which inside(center) holds.
  const auto stamp = [&](Eigen::Vector2d a, Eigen::Vector2d b, auto&& inside) {
    const int x0 = std::max(0, static_cast<int>(std::floor((a.x() - g.origin.x()) / g.resolution)));
    const int y0 = std::max(0, static_cast<int>(std::floor((a.y() - g.origin.y()) / g.resolution)));
    const int x1 = std::min(g.width - 1, static_cast<int>(std::floor((b.x() - g.origin.x()) / g.resolution)));
    const int y1 = std::min(g.height - 1, static_cast<int>(std::floor((b.y() - g.origin.y()) / g.resolution)));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (inside(g.CellCenter(x, y))) g.occupied[g.Index(x, y)] = 1;
      }
    }
  };
  for (const Wall& w : s.walls) {
    const Eigen::Vector2d pad = Eigen::Vector2d::Constant(w.thickness / 2 + g.resolution);
    stamp(w.start.cwiseMin(w.end) - pad, w.start.cwiseMax(w.end) + pad,
          [&](const Eigen::Vector2d& c) { return DistanceToWall(w, c) <= half_cell; });
  }
  for (const Table& t : s.tables) {
    const Eigen::Vector2d pad = Eigen::Vector2d::Constant(t.radius + g.resolution);
    stamp(t.center - pad, t.center + pad,
          [&](const Eigen::Vector2d& c) { return (c - t.center).norm() <= t.radius + half_cell; });
  }
  for (uint8_t o : g.occupied) g.occupied_count += o;

  // Disc offsets of the robot's radius, in cells.
  const int rc = static_cast<int>(std::ceil(robot_radius / g.resolution));
  std::vector<Eigen::Vector2i> disc;
  for (int dy = -rc; dy <= rc; ++dy) {
    for (int dx = -rc; dx <= rc; ++dx) {
      if (std::hypot(dx, dy) * g.resolution <= robot_radius) disc.emplace_back(dx, dy);
    }
  }
  // Configuration space: blocked within robot_radius of an occupied cell (stamped from
  // occupied cells that border free space only).
  std::vector<uint8_t> blocked = g.occupied;
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (!g.occupied[g.Index(x, y)]) continue;
      bool border = false;
      for (int k = 0; k < 4 && !border; ++k) {
        const int nx = x + (k == 0) - (k == 1), ny = y + (k == 2) - (k == 3);
        border = g.Contains(nx, ny) && !g.occupied[g.Index(nx, ny)];
      }
      if (!border) continue;
      for (const Eigen::Vector2i& o : disc) {
        if (g.Contains(x + o.x(), y + o.y())) blocked[g.Index(x + o.x(), y + o.y())] = 1;
      }
    }
  }
  // The grid's rim counts as blocked so the fill cannot leave it.
  for (int x = 0; x < g.width; ++x) blocked[g.Index(x, 0)] = blocked[g.Index(x, g.height - 1)] = 1;
  for (int y = 0; y < g.height; ++y) blocked[g.Index(0, y)] = blocked[g.Index(g.width - 1, y)] = 1;

  g.traversable.resize(n);
  for (size_t i = 0; i < n; ++i) {
    g.traversable[i] = !blocked[i];
    g.traversable_count += g.traversable[i];
  }

  int sx = 0, sy = 0;
  if (!g.CellOf(s.robot_start.head<2>(), &sx, &sy) || blocked[g.Index(sx, sy)]) return g;
  std::vector<Eigen::Vector2i> stack{{sx, sy}};
  g.reachable[g.Index(sx, sy)] = 1;
  while (!stack.empty()) {
    const Eigen::Vector2i c = stack.back();
    stack.pop_back();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = c.x() + dx, ny = c.y() + dy;
        if (!g.Contains(nx, ny)) continue;
        const size_t i = g.Index(nx, ny);
        if (blocked[i] || g.reachable[i]) continue;
        g.reachable[i] = 1;
        stack.emplace_back(nx, ny);
      }
    }
  }
  // Sweep the robot's disc over the reachable cells (from those on the border of the set).
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      const size_t i = g.Index(x, y);
      if (!g.reachable[i]) continue;
      g.reachable_free[i] = 1;
      bool border = false;
      for (int k = 0; k < 4 && !border; ++k) {
        const int nx = x + (k == 0) - (k == 1), ny = y + (k == 2) - (k == 3);
        border = !g.Contains(nx, ny) || !g.reachable[g.Index(nx, ny)];
      }
      if (!border) continue;
      for (const Eigen::Vector2i& o : disc) {
        const int nx = x + o.x(), ny = y + o.y();
        if (g.Contains(nx, ny) && !g.occupied[g.Index(nx, ny)]) g.reachable_free[g.Index(nx, ny)] = 1;
      }
    }
  }
  for (uint8_t r : g.reachable) g.reachable_count += r;
  for (uint8_t r : g.reachable_free) g.reachable_free_count += r;
  return g;
}

CoverageScore ScoreCoverage(const OccupancyTruth& truth, const MapRaster& map, int free_threshold) {
  CoverageScore score;
  score.reachable_free_cells = truth.reachable_free_count;
  const double cell_area = truth.resolution * truth.resolution;
  score.reachable_free_area = static_cast<double>(truth.reachable_free_count) * cell_area;
  const bool usable = map.cells != nullptr && map.width > 0 && map.height > 0 && map.resolution > 0.0 &&
                      map.cell_count >= static_cast<size_t>(map.width) * static_cast<size_t>(map.height);
  if (!usable || truth.reachable_free_count == 0) return score;
  // World point -> map frame: R(-yaw) (p - t).
  const double c = std::cos(map.map_in_world.z()), s = std::sin(map.map_in_world.z());
  for (int y = 0; y < truth.height; ++y) {
    for (int x = 0; x < truth.width; ++x) {
      if (!truth.reachable_free[truth.Index(x, y)]) continue;
      const Eigen::Vector2d d = truth.CellCenter(x, y) - map.map_in_world.head<2>();
      const Eigen::Vector2d m(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
      const double fx = std::floor((m.x() - map.origin.x()) / map.resolution);
      const double fy = std::floor((m.y() - map.origin.y()) / map.resolution);
      if (!(fx >= 0 && fy >= 0 && fx < map.width && fy < map.height)) continue;
      const int8_t v = map.cells[static_cast<size_t>(fy) * static_cast<size_t>(map.width) + static_cast<size_t>(fx)];
      if (v < 0) continue;
      ++score.mapped_cells;
      if (v < free_threshold) ++score.mapped_free_cells;
    }
  }
  const double n = static_cast<double>(truth.reachable_free_count);
  score.coverage = static_cast<double>(score.mapped_cells) / n;
  score.free_coverage = static_cast<double>(score.mapped_free_cells) / n;
  score.mapped_free_area = static_cast<double>(score.mapped_cells) * cell_area;
  return score;
}

}  // namespace youbot::sim
