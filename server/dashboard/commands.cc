#include "server/dashboard/commands.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "server/missions/explore_mission.h"
#include "server/missions/identify_tables_mission.h"
#include "server/missions/scripted_drive.h"
#include "server/missions/transfer_objects_mission.h"
#include "server/runtime/limits.h"
#include "sim/scenario/generator.h"

namespace youbot::server::dashboard {
namespace {
using nlohmann::json;

grpc::Status Invalid(const std::string& m) { return {grpc::StatusCode::INVALID_ARGUMENT, m}; }

// Reads an optional number field; INVALID_ARGUMENT when present but not a finite number.
grpc::Status Number(const json& j, const char* key, double lo, double hi, double* out) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return grpc::Status::OK;
  if (!it->is_number() || !std::isfinite(it->get<double>()))
    return Invalid(std::string(key) + " must be a finite number");
  const double v = it->get<double>();
  if (v < lo || v > hi)
    return Invalid(std::string(key) + " must be within [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "]");
  *out = v;
  return grpc::Status::OK;
}

grpc::Status String(const json& j, const char* key, size_t max, std::string* out) {
  auto it = j.find(key);
  if (it == j.end() || it->is_null()) return grpc::Status::OK;
  if (!it->is_string()) return Invalid(std::string(key) + " must be a string");
  const auto& s = it->get_ref<const std::string&>();
  if (s.size() > max) return Invalid(std::string(key) + " is longer than " + std::to_string(max));
  *out = s;
  return grpc::Status::OK;
}

bool Flag(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}

std::optional<sim::LocalizationMode> ParseMode(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "gps_always" || s == "a") return sim::LocalizationMode::kGpsAlways;
  if (s == "gps_periodic" || s == "b") return sim::LocalizationMode::kGpsPeriodic;
  if (s == "none" || s == "c") return sim::LocalizationMode::kNone;
  return std::nullopt;
}
}  // namespace

std::string CodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "UNKNOWN";
  }
}

v1::CommandReply CommandHandler::Execute(const std::string& text) {
  v1::CommandReply reply;
  auto finish = [&](const grpc::Status& st, const std::string& ok_message) {
    reply.set_ok(st.ok());
    reply.set_code(CodeName(st.error_code()));
    reply.set_message(st.ok() ? ok_message : st.error_message());
    return reply;
  };
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object())
    return finish(Invalid("a command must be a JSON object like {\"command\": \"estop\"}"), "");
  if (auto it = j.find("id"); it != j.end()) {
    if (it->is_string()) reply.set_id(it->get<std::string>().substr(0, 128));
    else if (it->is_number()) reply.set_id(it->dump());
  }
  std::string command;
  if (auto s = String(j, "command", 64, &command); !s.ok()) return finish(s, "");
  reply.set_command(command);
  if (command.empty()) return finish(Invalid("command is required"), "");

  if (command != "estop") {
    std::string token;
    auto it = j.find("token");
    const bool present = it != j.end() && it->is_string();
    if (present) token = it->get<std::string>();
    if (auto s = auth_.CheckToken(present, token); !s.ok()) return finish(s, "");
  }

  if (command == "estop") {
    std::string reason = "dashboard";
    if (auto it = j.find("reason"); it != j.end() && it->is_string())
      reason = it->get<std::string>().substr(0, 256);
    Ack a = runner_.EmergencyStop(reason);
    return finish(a.status, "emergency stop latched");
  }
  if (command == "release_estop")
    return finish(runner_.ReleaseEmergencyStop().status, "emergency stop released");
  if (command == "pause") return finish(runner_.Pause(nullptr), "paused");
  if (command == "resume") return finish(runner_.Resume(nullptr), "resumed");
  if (command == "set_speed") {
    double speed = -1;
    if (auto s = Number(j, "speed", 0, limits::kMaxSimSpeed, &speed); !s.ok()) return finish(s, "");
    if (speed < 0) return finish(Invalid("speed is required (0 = as fast as possible)"), "");
    return finish(runner_.SetSpeed(speed, nullptr), "speed set");
  }
  if (command == "reset") {
    ResetSpec spec;
    spec.cancel_mission = Flag(j, "cancel_mission");
    std::string mode;
    if (auto s = String(j, "mode", 32, &mode); !s.ok()) return finish(s, "");
    if (!mode.empty()) {
      spec.mode = ParseMode(mode);
      if (!spec.mode) return finish(Invalid("mode must be gps_always, gps_periodic or none"), "");
    }
    if (auto it = j.find("seed"); it != j.end() && !it->is_null()) {
      if (!it->is_number_integer() || it->get<int64_t>() < 0 ||
          it->get<int64_t>() > static_cast<int64_t>(UINT32_MAX))
        return finish(Invalid("seed must be a whole number in [0, 4294967295]"), "");
      try {
        spec.scenario = sim::GenerateHouse(static_cast<uint32_t>(it->get<int64_t>()));
      } catch (const std::exception& e) {
        return finish({grpc::StatusCode::INTERNAL, std::string("generator failed: ") + e.what()}, "");
      }
    } else if (Flag(j, "default")) {
      sim::ScenarioResult r = sim::LoadScenarioFile(default_scenario_path_);
      if (!r.scenario)
        return finish({grpc::StatusCode::FAILED_PRECONDITION,
                       "the default scenario cannot be loaded: " + r.error}, "");
      spec.scenario = std::move(*r.scenario);
    }
    return finish(runner_.Reset(std::move(spec), nullptr), "world reset");
  }
  if (command == "start_explore" || command == "scripted_drive") {
    std::string request_id;
    if (auto s = String(j, "request_id", MissionRunner::kMaxRequestIdBytes, &request_id); !s.ok())
      return finish(s, "");
    v1::Mission m;
    grpc::Status st;
    if (command == "start_explore") {
      double max_duration = 0;
      if (auto s = Number(j, "max_duration", 0, 1e6, &max_duration); !s.ok()) return finish(s, "");
      st = runner_.StartMission(v1::EXPLORE, request_id, [max_duration] {
        return std::make_unique<ExploreTask>(max_duration);
      }, &m);
    } else {
      double scale = 1.0;
      if (auto s = Number(j, "speed_scale", 0.01, 1, &scale); !s.ok()) return finish(s, "");
      st = runner_.StartMission(v1::SCRIPTED_DRIVE, request_id, [scale] {
        return std::make_unique<ScriptedDriveTask>(scale);
      }, &m);
    }
    return finish(st, "mission " + m.id() + " started");
  }
  if (command == "start_identify_tables") {
    std::string request_id;
    if (auto s = String(j, "request_id", MissionRunner::kMaxRequestIdBytes, &request_id); !s.ok())
      return finish(s, "");
    const bool explore_first = Flag(j, "explore_first");
    if (!explore_first) {
      if (auto s = runner_.RequireExploredMap(); !s.ok()) return finish(s, "");
    }
    v1::Mission m;
    const grpc::Status st = runner_.StartMission(v1::IDENTIFY_TABLES, request_id, [explore_first] {
      return std::make_unique<IdentifyTablesTask>(explore_first);
    }, &m);
    return finish(st, "mission " + m.id() + " started");
  }
  if (command == "start_transfer_objects") {
    // The same checks and answers as MissionService.TransferObjects.
    std::string request_id;
    if (auto s = String(j, "request_id", MissionRunner::kMaxRequestIdBytes, &request_id); !s.ok())
      return finish(s, "");
    TransferSelection selection;
    for (const char* key : {"source", "target"}) {
      const bool source = std::string(key) == "source";
      std::string kind;
      if (auto s = String(j, key, 16, &kind); !s.ok()) return finish(s, "");
      for (auto& c : kind) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (kind.empty()) continue;
      if (source && (kind == "EASY" || kind == "HARD")) {
        selection.source_kind = kind == "EASY" ? v1::EASY : v1::HARD;
      } else if (!source && kind == "EMPTY") {
        selection.target_kind = v1::EMPTY;
      } else {
        return finish(Invalid(source ? "source must be EASY or HARD (or give source_table_id)"
                                     : "target must be EMPTY (or give target_table_id)"), "");
      }
    }
    if (auto s = String(j, "source_table_id", 1024, &selection.source_table_id); !s.ok())
      return finish(s, "");
    if (auto s = String(j, "target_table_id", 1024, &selection.target_table_id); !s.ok())
      return finish(s, "");
    const bool full_chain = Flag(j, "full_chain");
    std::vector<autonomy::TableReport> tables;
    const grpc::Status identified = runner_.RequireIdentifiedTables(&tables);
    if (auto s = CheckTransferStart(selection, full_chain, identified, tables); !s.ok())
      return finish(s, "");
    v1::Mission m;
    const grpc::Status st = runner_.StartMission(v1::TRANSFER_OBJECTS, request_id, [selection, full_chain] {
      return std::make_unique<TransferObjectsTask>(selection, full_chain);
    }, &m);
    return finish(st, "mission " + m.id() + " started");
  }
  if (command == "cancel_mission") {
    std::string id;
    if (auto s = String(j, "mission_id", 128, &id); !s.ok()) return finish(s, "");
    if (id.empty()) id = missions_.active_id();
    if (id.empty())
      return finish({grpc::StatusCode::FAILED_PRECONDITION, "no mission is running"}, "");
    v1::Mission m;
    return finish(runner_.CancelMission(id, &m), "mission " + id + " canceled");
  }
  return finish(Invalid("unknown command '" + command +
                        "'; use estop, release_estop, reset, set_speed, pause, resume, "
                        "start_explore, start_identify_tables, start_transfer_objects, scripted_drive or "
                        "cancel_mission"),
                "");
}

}  // namespace youbot::server::dashboard
