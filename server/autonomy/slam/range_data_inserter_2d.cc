#include "server/autonomy/slam/range_data_inserter_2d.h"

#include <cmath>

namespace youbot::autonomy::slam {

RangeDataInserter2D::RangeDataInserter2D(const RangeDataInserterOptions& options)
    : options_(options),
      hit_table_(ComputeLookupTableToApplyOdds(Odds(static_cast<float>(options.hit_probability)))),
      miss_table_(ComputeLookupTableToApplyOdds(Odds(static_cast<float>(options.miss_probability)))) {}

void RangeDataInserter2D::Insert(const RangeData& range_data, ProbabilityGrid* grid) const {
  const Eigen::Vector2d origin = range_data.origin.cast<double>();
  grid->GrowLimits(origin);
  for (const Eigen::Vector2f& p : range_data.returns) grid->GrowLimits(p.cast<double>());
  for (const Eigen::Vector2f& p : range_data.misses) grid->GrowLimits(p.cast<double>());
  const MapLimits& limits = grid->limits();
  const double inv = 1.0 / limits.resolution;
  for (const Eigen::Vector2f& p : range_data.returns) {
    grid->ApplyLookupTable(limits.CellIndex(p.cast<double>()), hit_table_);
  }
  if (!options_.insert_free_space) {
    grid->FinishUpdate();
    return;
  }
  const double bx = (origin.x() - limits.origin.x()) * inv;
  const double by = (origin.y() - limits.origin.y()) * inv;
  auto cast = [&](const Eigen::Vector2f& end, bool include_end) {
    const double ex = (end.x() - limits.origin.x()) * inv;
    const double ey = (end.y() - limits.origin.y()) * inv;
    const int end_x = static_cast<int>(std::floor(ex));
    const int end_y = static_cast<int>(std::floor(ey));
    TraverseGrid(bx, by, ex, ey, [&](int x, int y) {
      if (!include_end && x == end_x && y == end_y) return false;
      grid->ApplyLookupTable(Eigen::Array2i(x, y), miss_table_);
      return true;
    });
  };
  for (const Eigen::Vector2f& p : range_data.returns) cast(p, false);
  for (const Eigen::Vector2f& p : range_data.misses) cast(p, true);
  grid->FinishUpdate();
}

}  // namespace youbot::autonomy::slam
