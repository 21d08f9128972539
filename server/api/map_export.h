// map_export: a MapSnapshot as files — PGM+YAML in ROS map_server format, or PNG.
//
// Pixels: 254 free (occupancy 0..19), 0 occupied (>= 65), 205 unknown or in between.
// The image's first row is the map's top (largest y), as map_server expects.
#ifndef YOUBOT_SERVER_API_MAP_EXPORT_H_
#define YOUBOT_SERVER_API_MAP_EXPORT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "youbot/v1/map.pb.h"

namespace youbot::server::api {

struct ExportedFile {
  std::string name;
  std::string data;
};

uint8_t PgmPixel(int8_t cell);
// "<name>.pgm" (P5) and "<name>.yaml".
std::vector<ExportedFile> ExportPgmYaml(const v1::MapSnapshot& map, const std::string& name);
// "<name>.png" (8-bit grey); false with *error when encoding fails.
bool ExportPng(const v1::MapSnapshot& map, const std::string& name, ExportedFile* out,
               std::string* error);

}  // namespace youbot::server::api

#endif  // YOUBOT_SERVER_API_MAP_EXPORT_H_
