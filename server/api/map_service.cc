#include <cctype>

#include "server/api/map_export.h"
#include "server/api/services.h"
#include "server/api/stream_slot.h"
#include "server/missions/identify_tables_mission.h"

namespace youbot::server::api {
namespace {
grpc::Status NoMap() {
  return {grpc::StatusCode::FAILED_PRECONDITION,
          "no map yet: the autonomy has not inserted a lidar scan since the last Reset; wait a "
          "moment (the sim must be running) or start Explore"};
}
}  // namespace

grpc::Status MapServiceImpl::GetMap(grpc::ServerContext*, const v1::GetMapRequest*,
                                    v1::MapSnapshot* resp) {
  auto map = c_.hub.map.Get();
  if (!map) return NoMap();
  *resp = *map;
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::StreamMap(grpc::ServerContext* ctx, const v1::StreamMapRequest* req,
                                       grpc::ServerWriter<v1::MapSnapshot>* writer) {
  double rate = 0;
  if (auto s = StreamRate(req->max_rate_hz(), kMapRateDefault, kMapRateMax, &rate); !s.ok())
    return s;
  auto lease = c_.streams.Acquire();
  if (!lease.ok()) return c_.streams.Exhausted();
  return StreamSlot(c_.hub.map, c_.hub, rate, ctx, writer);
}

grpc::Status MapServiceImpl::ExportMap(grpc::ServerContext* ctx, const v1::ExportMapRequest* req,
                                       grpc::ServerWriter<v1::ExportMapChunk>* writer) {
  v1::MapFormat format = req->format();
  if (format == v1::MAP_FORMAT_UNSPECIFIED) format = v1::PGM_YAML;
  if (format != v1::PGM_YAML && format != v1::PNG)
    return Invalid("format: unknown value " + std::to_string(req->format()) +
                   "; use PGM_YAML or PNG");
  std::string name = req->name().empty() ? "map" : req->name();
  if (name.size() > 64) return Invalid("name must be at most 64 characters");
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      return Invalid("name may hold only letters, digits, '_', '-' and '.'; got '" + name + "'");
  if (name.find("..") != std::string::npos || name.front() == '.')
    return Invalid("name must not start with '.' or contain '..'");
  auto map = c_.hub.map.Get();
  if (!map) return NoMap();
  std::vector<ExportedFile> files;
  if (format == v1::PGM_YAML) {
    files = ExportPgmYaml(*map, name);
  } else {
    ExportedFile png;
    std::string error;
    if (!ExportPng(*map, name, &png, &error)) return {grpc::StatusCode::INTERNAL, error};
    files.push_back(std::move(png));
  }
  for (const auto& f : files) {
    size_t offset = 0;
    do {
      if (ctx->IsCancelled()) return {grpc::StatusCode::CANCELLED, "client left"};
      v1::ExportMapChunk chunk;
      chunk.set_file_name(f.name);
      chunk.set_total_size(f.data.size());
      chunk.set_offset(offset);
      const size_t n = std::min(kExportChunkBytes, f.data.size() - offset);
      chunk.set_data(f.data.substr(offset, n));
      offset += n;
      if (!writer->Write(chunk)) return grpc::Status::OK;
    } while (offset < f.data.size());
  }
  return grpc::Status::OK;
}

grpc::Status MapServiceImpl::ListTables(grpc::ServerContext*, const v1::ListTablesRequest*,
                                        v1::ListTablesResponse* resp) {
  // The current world's last identification, whichever mission ran it (IdentifyTables or
  // a TransferObjects full chain); empty before one succeeded since the last Reset.
  std::vector<autonomy::TableReport> tables;
  if (c_.runner.RequireIdentifiedTables(&tables).ok())
    for (const auto& t : tables) ToProto(t, resp->add_tables());
  return grpc::Status::OK;
}

}  // namespace youbot::server::api
