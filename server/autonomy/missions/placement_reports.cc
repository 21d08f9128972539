#include "server/autonomy/missions/placement_reports.h"

#include <optional>

namespace youbot::autonomy::missions {

int MarkFallenOver(std::span<const perception::ObjectEstimate> objects, double radius,
                   const perception::ObjectModelOptions& model, std::vector<ObjectTransferReport>* reports) {
  int changed = 0;
  for (ObjectTransferReport& r : *reports) {
    if (!r.moved || !r.standing || !r.spot) continue;
    const perception::PlacedObject placed =
        perception::FindPlacedObject(objects, r.spot->head<2>(), radius, std::nullopt, model);
    if (!placed.seen || placed.standing) continue;
    r.standing = false;
    r.reason = "set down standing, but a later scan of the target shows it fallen over";
    ++changed;
  }
  return changed;
}

}  // namespace youbot::autonomy::missions
