#include "server/autonomy/missions/placement_reports.h"

#include <optional>

namespace youbot::autonomy::missions {

int MarkFallenOver(std::span<const perception::ObjectEstimate> objects, double radius,
                   const perception::ObjectModelOptions& model,
                   const std::function<bool(const Eigen::Vector2d&)>& top_seen,
                   std::vector<ObjectTransferReport>* reports) {
  int changed = 0;
  for (ObjectTransferReport& r : *reports) {
    if (!r.moved || !r.standing || !r.spot) continue;
    const Eigen::Vector2d spot = r.spot->head<2>();
    const perception::PlacedObject placed = perception::FindPlacedObject(objects, spot, radius, std::nullopt, model);
    if (placed.standing) continue;
    if (placed.seen) {
      r.reason = "set down standing, but a later scan of the target shows it fallen over";
    } else if (top_seen(spot)) {
      r.reason = "set down standing, but a later scan of the target shows its spot empty (knocked off it)";
    } else {
      continue;
    }
    r.standing = false;
    ++changed;
  }
  return changed;
}

}  // namespace youbot::autonomy::missions
