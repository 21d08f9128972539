// Reading CARMEN logs (the Radish / Freiburg SLAM benchmark format).
//
//   FLASER n r1 .. rn x y theta odom_x odom_y odom_theta timestamp hostname logger_timestamp
//   ODOM x y theta tv rv accel timestamp hostname logger_timestamp
//
// Ranges are in metres, from -90 deg over 180 deg; poses in metres and radians.
// Timestamps are kept as integer microseconds, parsed from the text, so that they match
// the timestamps of a relations file exactly. Other lines (PARAM, comments, ...) are
// skipped. Files ending in .bz2 are read through `bzcat`.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_LOG_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_LOG_H_

#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/autonomy/io/robot_io.h"
#include "server/autonomy/slam/rigid2d.h"

namespace youbot::autonomy::slam {

struct CarmenLaserScan {
  int64_t timestamp_us = 0;
  std::vector<float> ranges;
  Rigid2d laser_pose;
  Rigid2d odometry;
};

struct CarmenOdometry {
  int64_t timestamp_us = 0;
  Rigid2d pose;
  double translational_velocity = 0.0;
  double rotational_velocity = 0.0;
};

struct CarmenLog {
  std::vector<CarmenLaserScan> scans;
  std::vector<CarmenOdometry> odometry;
  int malformed_lines = 0;
};

// "976052905.167303" -> 976052905167303. Up to 6 decimals; nullopt when malformed.
std::optional<int64_t> ParseTimestampMicros(std::string_view text);

std::optional<CarmenLaserScan> ParseFlaserLine(std::string_view line);
std::optional<CarmenOdometry> ParseOdomLine(std::string_view line);

// Reads FLASER and ODOM lines; stops after max_scans scans (0 = all).
CarmenLog ParseCarmenLog(std::istream& in, size_t max_scans = 0);
// From a file (.bz2 through bzcat). nullopt and *error when it cannot be read.
std::optional<CarmenLog> ReadCarmenLog(const std::string& path, size_t max_scans, std::string* error);

// A FLASER scan as a LidarScan: beams from -90 deg, n beams over 180 deg (1 deg apart
// for 180 beams); readings >= range_max are "no hit".
LidarScan ToLidarScan(const CarmenLaserScan& scan, double range_max);

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_CARMEN_LOG_H_
