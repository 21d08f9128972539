// AutonomyOptions: every tuning knob of the stack, loadable from JSON (absent fields keep
// their defaults), e.g. {"explore": {"strategy": "nearest_frontier"}}.
#ifndef YOUBOT_SERVER_AUTONOMY_AUTONOMY_OPTIONS_H_
#define YOUBOT_SERVER_AUTONOMY_AUTONOMY_OPTIONS_H_

#include <nlohmann/json.hpp>

#include "server/autonomy/control/safety_layer.h"
#include "server/autonomy/localization/localizer.h"
#include "server/autonomy/localization/slam_localizer.h"
#include "server/autonomy/mapping/mapper.h"
#include "server/autonomy/missions/explore_behavior.h"
#include "server/autonomy/missions/transfer_objects_behavior.h"

namespace youbot::autonomy {

struct AutonomyOptions {
  localization::LocalizerOptions localization;
  localization::SlamLocalizerOptions slam;  // modes NONE and GPS_PERIODIC
  mapping::MapperOptions mapping;
  control::SafetyOptions safety;
  missions::ExploreBehaviorOptions explore;
  missions::TransferObjectsOptions transfer;
  double control_period = 0.05;  // s
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AutonomyOptions, localization, slam, mapping, safety, explore,
                                                transfer, control_period)

}  // namespace youbot::autonomy

#endif  // YOUBOT_SERVER_AUTONOMY_AUTONOMY_OPTIONS_H_
