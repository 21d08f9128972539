// Keeping a transfer's reports true to the latest scan of the target table: an object set
// down standing can fall over later (a lying object set down next to it rolls into it, or
// the arm touches it), and each scan of the target that sees it says so.
#ifndef YOUBOT_SERVER_AUTONOMY_MISSIONS_PLACEMENT_REPORTS_H_
#define YOUBOT_SERVER_AUTONOMY_MISSIONS_PLACEMENT_REPORTS_H_

#include <functional>
#include <span>
#include <vector>

#include "server/autonomy/autonomy.h"
#include "server/autonomy/perception/object_estimator.h"

namespace youbot::autonomy::missions {

// Marks not standing every report of an object set down standing at its spot that
// `objects` (a scan of the target, map frame) shows there fallen over
// (perception::FindPlacedObject within `radius`, posture only), or gone from it: no
// estimate within `radius` although `top_seen(spot)` says the scan sees the table top all
// round the spot (a toppled object ends several centimetres away). A spot the scan does
// not cover keeps its report. Returns how many reports changed.
int MarkFallenOver(std::span<const perception::ObjectEstimate> objects, double radius,
                   const perception::ObjectModelOptions& model,
                   const std::function<bool(const Eigen::Vector2d&)>& top_seen,
                   std::vector<ObjectTransferReport>* reports);

}  // namespace youbot::autonomy::missions

#endif  // YOUBOT_SERVER_AUTONOMY_MISSIONS_PLACEMENT_REPORTS_H_
