#include "server/api/map_export.h"

#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace youbot::server::api {
namespace {
// The grid as image rows, top (largest y) first.
std::vector<uint8_t> Pixels(const v1::MapSnapshot& map) {
  const auto& g = map.grid();
  const size_t w = g.width(), h = g.height();
  std::vector<uint8_t> px(w * h, 205);
  const std::string& data = g.data();
  for (size_t row = 0; row < h; ++row)
    for (size_t col = 0; col < w; ++col) {
      const size_t i = row * w + col;
      if (i >= data.size()) continue;
      px[(h - 1 - row) * w + col] = PgmPixel(static_cast<int8_t>(data[i]));
    }
  return px;
}
}  // namespace

uint8_t PgmPixel(int8_t cell) {
  if (cell < 0) return 205;
  if (cell >= 65) return 0;
  if (cell <= 19) return 254;
  return 205;
}

std::vector<ExportedFile> ExportPgmYaml(const v1::MapSnapshot& map, const std::string& name) {
  const auto& g = map.grid();
  std::vector<uint8_t> px = Pixels(map);
  ExportedFile pgm{name + ".pgm", {}};
  char header[160];
  std::snprintf(header, sizeof header, "P5\n# CREATOR: youbot-server %.3f m/pix\n%u %u\n255\n",
                g.resolution(), g.width(), g.height());
  pgm.data = header;
  pgm.data.append(reinterpret_cast<const char*>(px.data()), px.size());
  ExportedFile yaml{name + ".yaml", {}};
  char body[512];
  std::snprintf(body, sizeof body,
                "image: %s.pgm\nmode: trinary\nresolution: %.6f\norigin: [%.6f, %.6f, %.6f]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
                name.c_str(), g.resolution(), g.origin().x(), g.origin().y(), g.origin().yaw());
  yaml.data = body;
  return {std::move(pgm), std::move(yaml)};
}

bool ExportPng(const v1::MapSnapshot& map, const std::string& name, ExportedFile* out,
               std::string* error) {
  const auto& g = map.grid();
  if (g.width() == 0 || g.height() == 0) {
    *error = "the map is empty";
    return false;
  }
  std::vector<uint8_t> px = Pixels(map);
  cv::Mat image(static_cast<int>(g.height()), static_cast<int>(g.width()), CV_8UC1, px.data());
  std::vector<uchar> buf;
  try {
    if (!cv::imencode(".png", image, buf)) {
      *error = "PNG encoding failed";
      return false;
    }
  } catch (const cv::Exception& e) {
    *error = std::string("PNG encoding failed: ") + e.what();
    return false;
  }
  out->name = name + ".png";
  out->data.assign(reinterpret_cast<const char*>(buf.data()), buf.size());
  return true;
}

}  // namespace youbot::server::api
