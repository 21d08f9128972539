#include "server/autonomy/mapping/occupancy_grid.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::mapping {

LogOddsGrid::LogOddsGrid(const OccupancyGridOptions& options) : options_(options) {
  const int half = static_cast<int>(std::ceil(options_.initial_half_extent / options_.resolution));
  geometry_.resolution = options_.resolution;
  geometry_.width = geometry_.height = 2 * half;
  geometry_.origin = Eigen::Vector2d::Constant(-half * options_.resolution);
  log_odds_.assign(geometry_.size(), 0.0f);
  state_.assign(geometry_.size(), static_cast<uint8_t>(CellState::kUnknown));
  for (size_t i = 0; i < occupancy_lut_.size(); ++i) {
    const double l = options_.clamp_min + (options_.clamp_max - options_.clamp_min) * i / (occupancy_lut_.size() - 1);
    occupancy_lut_[i] = static_cast<int8_t>(std::lround(100.0 / (1.0 + std::exp(-l))));
  }
}

uint8_t LogOddsGrid::StateOf(float log_odds, uint8_t before) const {
  const bool was_occupied = before == static_cast<uint8_t>(CellState::kOccupied);
  const bool occupied = was_occupied ? log_odds >= options_.release_log_odds : log_odds > options_.occupied_log_odds;
  return static_cast<uint8_t>(occupied ? CellState::kOccupied : CellState::kFree);
}

bool LogOddsGrid::EnsureContains(const Eigen::Vector2d& min, const Eigen::Vector2d& max) {
  const Eigen::Vector2i lo = geometry_.CellAt(min);
  const Eigen::Vector2i hi = geometry_.CellAt(max);
  if (geometry_.Contains(lo) && geometry_.Contains(hi)) return false;
  const int margin = static_cast<int>(std::ceil(options_.growth_margin / options_.resolution));
  const int max_cells = static_cast<int>(options_.max_extent / options_.resolution);
  Eigen::Vector2i new_lo = lo.cwiseMin(Eigen::Vector2i::Zero());
  Eigen::Vector2i new_hi = hi.cwiseMax(Eigen::Vector2i(geometry_.width - 1, geometry_.height - 1));
  for (int axis = 0; axis < 2; ++axis) {
    if (new_lo[axis] < 0) new_lo[axis] -= margin;
    const int old_hi = axis == 0 ? geometry_.width - 1 : geometry_.height - 1;
    if (new_hi[axis] > old_hi) new_hi[axis] += margin;
    // Never beyond max_extent: keep the old cells and cut the growth evenly.
    const int old_size = old_hi + 1;
    int size = new_hi[axis] - new_lo[axis] + 1;
    if (size > max_cells) {
      const int allowed = std::max(old_size, max_cells) - old_size;
      const int below = -new_lo[axis];
      const int above = new_hi[axis] - old_hi;
      const int take_below = std::min(below, allowed * below / std::max(1, below + above));
      new_lo[axis] = -take_below;
      new_hi[axis] = old_hi + std::min(above, allowed - take_below);
      size = new_hi[axis] - new_lo[axis] + 1;
    }
  }
  GridGeometry grown = geometry_;
  grown.origin = geometry_.origin + new_lo.cast<double>() * options_.resolution;
  grown.width = new_hi.x() - new_lo.x() + 1;
  grown.height = new_hi.y() - new_lo.y() + 1;
  if (grown == geometry_) return false;
  std::vector<float> log_odds(grown.size(), 0.0f);
  std::vector<uint8_t> state(grown.size(), static_cast<uint8_t>(CellState::kUnknown));
  for (int y = 0; y < geometry_.height; ++y) {
    const int src = y * geometry_.width;
    const int dst = (y - new_lo.y()) * grown.width - new_lo.x();
    std::copy_n(log_odds_.begin() + src, geometry_.width, log_odds.begin() + dst);
    std::copy_n(state_.begin() + src, geometry_.width, state.begin() + dst);
  }
  if (!known_box_.empty()) known_box_ = {known_box_.min - new_lo, known_box_.max - new_lo};
  geometry_ = grown;
  log_odds_ = std::move(log_odds);
  state_ = std::move(state);
  obstacle_changes_ = ObstacleChanges{};
  state_changes_ = CellBox{};
  ++version_;
  ++geometry_version_;
  return true;
}

void LogOddsGrid::Update(int index, float delta) {
  const uint8_t before = state_[index];
  const float value = std::clamp(log_odds_[index] + delta, static_cast<float>(options_.clamp_min),
                                 static_cast<float>(options_.clamp_max));
  log_odds_[index] = value;
  const uint8_t after = StateOf(value, before);
  if (after == before) return;
  state_[index] = after;
  const Eigen::Vector2i cell = geometry_.CellOf(index);
  state_changes_.Extend(cell);
  if (before == static_cast<uint8_t>(CellState::kUnknown)) {
    known_box_.Extend(cell);
    obstacle_changes_.known.push_back(index);
    obstacle_changes_.known_box.Extend(cell);
  }
  constexpr uint8_t kOccupied = static_cast<uint8_t>(CellState::kOccupied);
  if ((before == kOccupied) != (after == kOccupied)) {
    (after == kOccupied ? obstacle_changes_.added : obstacle_changes_.removed).push_back(index);
    obstacle_changes_.box.Extend(cell);
  }
  constexpr uint8_t kFree = static_cast<uint8_t>(CellState::kFree);
  free_cells_ += (after == kFree) - (before == kFree);
  ++version_;
}

int8_t LogOddsGrid::OccupancyValue(int index) const {
  if (IsUnknown(index)) return -1;
  const double t = (log_odds_[index] - options_.clamp_min) / (options_.clamp_max - options_.clamp_min);
  const int i = std::clamp(static_cast<int>(t * (occupancy_lut_.size() - 1) + 0.5), 0,
                           static_cast<int>(occupancy_lut_.size()) - 1);
  return occupancy_lut_[i];
}

std::vector<int8_t> LogOddsGrid::ToOccupancy() const {
  std::vector<int8_t> cells(geometry_.size());
  for (int i = 0; i < geometry_.size(); ++i) cells[i] = OccupancyValue(i);
  return cells;
}

ObstacleChanges LogOddsGrid::TakeObstacleChanges() { return std::exchange(obstacle_changes_, ObstacleChanges{}); }
CellBox LogOddsGrid::TakeStateChanges() { return std::exchange(state_changes_, CellBox{}); }

}  // namespace youbot::autonomy::mapping
