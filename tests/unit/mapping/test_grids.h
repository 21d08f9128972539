// Small synthetic occupancy grids for the mapping, exploration and planning unit tests.
#ifndef YOUBOT_TESTS_UNIT_MAPPING_TEST_GRIDS_H_
#define YOUBOT_TESTS_UNIT_MAPPING_TEST_GRIDS_H_

#include <random>
#include <string>
#include <vector>

#include "server/autonomy/mapping/costmap.h"
#include "server/autonomy/mapping/occupancy_grid.h"

namespace youbot::autonomy::testing {

// A square LogOddsGrid of 2 * half_cells cells a side at `resolution`, all unknown, with
// helpers to set cells free or occupied by their (x, y).
class TestGrid {
 public:
  explicit TestGrid(int half_cells, double resolution = 0.05) : grid_(Options(half_cells, resolution)) {}

  mapping::LogOddsGrid& grid() { return grid_; }
  const mapping::GridGeometry& geometry() const { return grid_.geometry(); }
  int width() const { return grid_.geometry().width; }
  int height() const { return grid_.geometry().height; }
  int Index(int x, int y) const { return grid_.geometry().Index(x, y); }

  void SetFree(int x, int y) { grid_.Update(Index(x, y), -10.0f); }
  void SetOccupied(int x, int y) { grid_.Update(Index(x, y), 10.0f); }
  void FillFree(int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) SetFree(x, y);
  }
  void FillOccupied(int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) SetOccupied(x, y);
  }
  // Sets the whole grid from rows of text, top row first ('#' occupied, '.' free,
  // '?' unknown); rows are padded with unknown cells.
  void FromText(const std::vector<std::string>& rows) {
    for (size_t r = 0; r < rows.size(); ++r) {
      const int y = static_cast<int>(rows.size() - 1 - r);
      for (size_t x = 0; x < rows[r].size(); ++x) {
        if (rows[r][x] == '#') SetOccupied(static_cast<int>(x), y);
        if (rows[r][x] == '.') SetFree(static_cast<int>(x), y);
      }
    }
  }
  // Every cell free, then each occupied with probability `density` (border left free).
  void Random(double density, uint32_t seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution obstacle(density);
    for (int y = 0; y < height(); ++y)
      for (int x = 0; x < width(); ++x) {
        if (obstacle(rng)) {
          SetOccupied(x, y);
        } else {
          SetFree(x, y);
        }
      }
  }

  mapping::InflationCostmap Costmap(const mapping::CostmapOptions& options = {}) const {
    mapping::InflationCostmap costmap(options);
    costmap.Rebuild(grid_);
    return costmap;
  }

 private:
  static mapping::OccupancyGridOptions Options(int half_cells, double resolution) {
    mapping::OccupancyGridOptions o;
    o.resolution = resolution;
    o.initial_half_extent = half_cells * resolution - 1e-9;  // exactly half_cells after ceil()
    return o;
  }
  mapping::LogOddsGrid grid_;
};

}  // namespace youbot::autonomy::testing

#endif  // YOUBOT_TESTS_UNIT_MAPPING_TEST_GRIDS_H_
