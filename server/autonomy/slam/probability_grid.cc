#include "server/autonomy/slam/probability_grid.h"

#include <algorithm>

namespace youbot::autonomy::slam {

ProbabilityGrid::ProbabilityGrid(const MapLimits& limits)
    : limits_(limits), cells_(static_cast<size_t>(limits.width) * limits.height, kUnknownValue) {}

void ProbabilityGrid::SetProbability(const Eigen::Array2i& cell, float probability) {
  cells_[FlatIndex(cell)] = ProbabilityToValue(probability);
  MarkKnown(cell);
}

bool ProbabilityGrid::ApplyLookupTable(const Eigen::Array2i& cell, const std::vector<uint16_t>& table) {
  const int index = FlatIndex(cell);
  uint16_t& value = cells_[index];
  if (value >= kUpdateMarker) return false;
  update_indices_.push_back(index);
  value = table[value];
  MarkKnown(cell);
  return true;
}

void ProbabilityGrid::FinishUpdate() {
  for (const int index : update_indices_) cells_[index] -= kUpdateMarker;
  update_indices_.clear();
}

void ProbabilityGrid::GrowLimits(const Eigen::Vector2d& point) {
  constexpr int kMargin = 2;
  auto contains = [&](const MapLimits& limits) {
    const Eigen::Array2i cell = limits.CellIndex(point);
    return cell.x() >= kMargin && cell.y() >= kMargin && cell.x() < limits.width - kMargin &&
           cell.y() < limits.height - kMargin;
  };
  if (contains(limits_)) return;
  MapLimits grown = limits_;
  int shift_x = 0;
  int shift_y = 0;
  while (!contains(grown)) {
    const int add_x = std::max(grown.width, 8) / 2;
    const int add_y = std::max(grown.height, 8) / 2;
    shift_x += add_x;
    shift_y += add_y;
    grown.origin -= grown.resolution * Eigen::Vector2d(add_x, add_y);
    grown.width += 2 * add_x;
    grown.height += 2 * add_y;
  }
  std::vector<uint16_t> cells(static_cast<size_t>(grown.width) * grown.height, kUnknownValue);
  for (int y = 0; y < limits_.height; ++y) {
    std::copy_n(cells_.begin() + static_cast<size_t>(y) * limits_.width, limits_.width,
                cells.begin() + static_cast<size_t>(y + shift_y) * grown.width + shift_x);
  }
  for (int& index : update_indices_) {
    const int x = index % limits_.width;
    const int y = index / limits_.width;
    index = (y + shift_y) * grown.width + x + shift_x;
  }
  if (known_min_.x() <= known_max_.x()) {
    known_min_ += Eigen::Array2i(shift_x, shift_y);
    known_max_ += Eigen::Array2i(shift_x, shift_y);
  }
  limits_ = grown;
  cells_ = std::move(cells);
}

ProbabilityGrid ProbabilityGrid::ComputeCroppedGrid() const {
  if (known_min_.x() > known_max_.x()) {
    MapLimits empty = limits_;
    empty.width = 1;
    empty.height = 1;
    return ProbabilityGrid(empty);
  }
  const Eigen::Array2i lo = (known_min_ - 1).max(Eigen::Array2i::Zero());
  const Eigen::Array2i hi = (known_max_ + 1).min(Eigen::Array2i(limits_.width - 1, limits_.height - 1));
  MapLimits cropped;
  cropped.resolution = limits_.resolution;
  cropped.origin = limits_.origin + limits_.resolution * lo.cast<double>().matrix();
  cropped.width = hi.x() - lo.x() + 1;
  cropped.height = hi.y() - lo.y() + 1;
  ProbabilityGrid out(cropped);
  for (int y = 0; y < cropped.height; ++y) {
    std::copy_n(cells_.begin() + static_cast<size_t>(y + lo.y()) * limits_.width + lo.x(), cropped.width,
                out.cells_.begin() + static_cast<size_t>(y) * cropped.width);
  }
  out.known_min_ = known_min_ - lo;
  out.known_max_ = known_max_ - lo;
  return out;
}

}  // namespace youbot::autonomy::slam
