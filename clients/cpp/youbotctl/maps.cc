// Handlers of the MapService verbs.
#include <filesystem>
#include <fstream>
#include <map>

#include "clients/cpp/youbotctl/calls.h"
#include "clients/cpp/youbotctl/commands.h"
#include "clients/cpp/youbotctl/format.h"

namespace youbot::ctl {
namespace {

using Stub = v1::MapService::Stub;
namespace fs = std::filesystem;

// A file the server names must land inside the output folder: one plain path component.
bool IsPlainFileName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." &&
         name.find_first_of("/\\") == std::string::npos && name.find('\0') == std::string::npos;
}

// Collects ExportMap chunks into files under one folder.
class ExportWriter {
 public:
  explicit ExportWriter(fs::path dir) : dir_(std::move(dir)) {}

  void Add(const v1::ExportMapChunk& chunk) {
    if (!IsPlainFileName(chunk.file_name())) {
      throw std::runtime_error("server sent an unsafe file name \"" + chunk.file_name() + "\"");
    }
    if (chunk.offset() > chunk.total_size() ||
        chunk.data().size() > chunk.total_size() - chunk.offset()) {
      throw std::runtime_error("server sent a chunk past the end of " + chunk.file_name());
    }
    auto [it, fresh] = files_.try_emplace(chunk.file_name());
    File& file = it->second;
    if (fresh) {
      file.path = dir_ / chunk.file_name();
      file.total = chunk.total_size();
      file.out.open(file.path, std::ios::binary | std::ios::trunc);
      if (!file.out) throw std::runtime_error("cannot write " + file.path.string());
    }
    file.out.seekp(static_cast<std::streamoff>(chunk.offset()));
    file.out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    if (!file.out) throw std::runtime_error("cannot write " + file.path.string());
    file.written += chunk.data().size();
  }

  // Closes every file, checks its size and describes what was written.
  std::string Finish() {
    if (files_.empty()) throw std::runtime_error("server sent no map file");
    std::string out;
    for (auto& [name, file] : files_) {
      file.out.close();
      if (file.written != file.total) {
        throw std::runtime_error(Fmt("%s: got %llu of %llu bytes", name.c_str(),
                                     static_cast<unsigned long long>(file.written),
                                     static_cast<unsigned long long>(file.total)));
      }
      out += Fmt("wrote %s (%llu bytes)\n", file.path.string().c_str(),
                 static_cast<unsigned long long>(file.total));
    }
    return out;
  }

 private:
  struct File {
    fs::path path;
    std::ofstream out;
    uint64_t total = 0;
    uint64_t written = 0;
  };
  fs::path dir_;
  std::map<std::string, File> files_;
};

}  // namespace

int RunMapGet(Session& session, const Args&) {
  auto map = Unary(session, "GetMap", session.maps(), &Stub::GetMap, v1::GetMapRequest());
  session.Print(map, FormatMap);
  return kExitOk;
}

int RunMapStream(Session& session, const Args& args) {
  v1::StreamMapRequest request;
  request.set_max_rate_hz(args.Number("rate", 2.0));
  if (request.max_rate_hz() <= 0) throw UsageError("--rate must be above 0");
  const long long count = args.Integer("count", 0, 0, 1'000'000'000);
  long long seen = 0;
  ReadStream<v1::MapSnapshot>(
      session, "StreamMap",
      [&](grpc::ClientContext* context) { return session.maps().StreamMap(context, request); },
      [&](const v1::MapSnapshot& map) {
        if (session.options().json) {
          session.PrintJson(map);
        } else {
          session.PrintText(FormatMap(map));
        }
        return count == 0 || ++seen < count;
      });
  return kExitOk;
}

int RunMapExport(Session& session, const Args& args) {
  const std::string format = args.GetOr("format", "pgm");
  v1::ExportMapRequest request;
  if (format == "pgm") {
    request.set_format(v1::PGM_YAML);
  } else if (format == "png") {
    request.set_format(v1::PNG);
  } else {
    throw UsageError("--format: expected pgm or png, got \"" + format + "\"");
  }
  request.set_name(args.GetOr("name", "map"));
  const fs::path dir = args.GetOr("out", ".");
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw std::runtime_error("cannot create " + dir.string() + ": " + error.message());

  ExportWriter writer(dir);
  auto context = session.Context();
  auto reader = session.maps().ExportMap(context.get(), request);
  v1::ExportMapChunk chunk;
  try {
    while (reader->Read(&chunk)) writer.Add(chunk);
  } catch (const std::exception&) {
    context->TryCancel();
    while (reader->Read(&chunk)) {
    }
    reader->Finish();
    throw;
  }
  Check("ExportMap", reader->Finish());
  session.PrintText(writer.Finish());
  return kExitOk;
}

int RunTables(Session& session, const Args&) {
  auto tables =
      Unary(session, "ListTables", session.maps(), &Stub::ListTables, v1::ListTablesRequest());
  session.Print(tables, FormatTables);
  return kExitOk;
}

}  // namespace youbot::ctl
