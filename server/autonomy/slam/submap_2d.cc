#include "server/autonomy/slam/submap_2d.h"

namespace youbot::autonomy::slam {
namespace {

MapLimits InitialLimits(const Eigen::Vector2d& origin, const SubmapsOptions& options) {
  MapLimits limits;
  limits.resolution = options.resolution;
  const int cells = std::max(8, static_cast<int>(options.initial_size / options.resolution));
  limits.width = cells;
  limits.height = cells;
  limits.origin = origin - 0.5 * cells * options.resolution * Eigen::Vector2d::Ones();
  return limits;
}

}  // namespace

Submap2D::Submap2D(const Eigen::Vector2d& origin, const SubmapsOptions& options)
    : local_pose_(Rigid2d::Translation(origin)), grid_(InitialLimits(origin, options)) {}

void Submap2D::InsertRangeData(const RangeData& range_data, const RangeDataInserter2D& inserter) {
  inserter.Insert(range_data, &grid_);
  ++num_range_data_;
}

void Submap2D::Finish() {
  grid_ = grid_.ComputeCroppedGrid();
  finished_ = true;
}

ActiveSubmaps2D::ActiveSubmaps2D(const SubmapsOptions& options)
    : options_(options), inserter_(options.range_data_inserter) {}

std::vector<std::shared_ptr<const Submap2D>> ActiveSubmaps2D::InsertRangeData(const RangeData& range_data) {
  if (submaps_.empty() || submaps_.back()->num_range_data() == options_.num_range_data) {
    AddSubmap(range_data.origin.cast<double>());
  }
  for (const auto& submap : submaps_) submap->InsertRangeData(range_data, inserter_);
  if (submaps_.front()->num_range_data() == 2 * options_.num_range_data) submaps_.front()->Finish();
  return submaps();
}

std::vector<std::shared_ptr<const Submap2D>> ActiveSubmaps2D::submaps() const {
  return {submaps_.begin(), submaps_.end()};
}

void ActiveSubmaps2D::AddSubmap(const Eigen::Vector2d& origin) {
  if (submaps_.size() >= 2) submaps_.erase(submaps_.begin());
  submaps_.push_back(std::make_shared<Submap2D>(origin, options_));
}

}  // namespace youbot::autonomy::slam
