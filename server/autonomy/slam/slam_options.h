// SlamOptions from and to JSON (nlohmann-json), in the spirit of Cartographer's Lua
// option dictionaries: every options struct keeps its defaults in its header; a JSON
// object overrides any subset of fields, with the same names, nested the same way.
// Unknown keys and wrong types are errors that name the offending path, so a typo never
// silently falls back to a default. Units are SI, angles in radians.
//
//   { "local": { "submaps": { "num_range_data": 60 } },
//     "pose_graph": { "loop_closure_loss": "cauchy" } }
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_OPTIONS_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_OPTIONS_H_

#include <string>

#include <nlohmann/json.hpp>

#include "server/autonomy/slam/slam_2d.h"

namespace youbot::autonomy::slam {

// Throws std::invalid_argument naming the path of a bad or unknown field.
SlamOptions SlamOptionsFromJson(const nlohmann::json& json, const SlamOptions& defaults = {});
nlohmann::json SlamOptionsToJson(const SlamOptions& options);
// Reads a JSON file; throws std::invalid_argument on I/O or parse errors.
SlamOptions LoadSlamOptionsFile(const std::string& path, const SlamOptions& defaults = {});

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_SLAM_OPTIONS_H_
