// Handlers of the MissionService verbs: start, follow with a progress line, list, wait.
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <iostream>

#include "clients/cpp/youbotctl/calls.h"
#include "clients/cpp/youbotctl/commands.h"
#include "clients/cpp/youbotctl/format.h"

namespace youbot::ctl {
namespace {

using Stub = v1::MissionService::Stub;

// After a Ctrl-C has asked for cancellation, how long to wait for the terminal state.
constexpr auto kCancelGrace = std::chrono::seconds(15);

v1::Mission GetMission(Session& session, const std::string& id) {
  v1::GetMissionRequest request;
  request.set_id(id);
  return Unary(session, "GetMission", session.missions(), &Stub::GetMission, request);
}

v1::Mission CancelMission(Session& session, const std::string& id) {
  v1::CancelMissionRequest request;
  request.set_id(id);
  return Unary(session, "CancelMission", session.missions(), &Stub::CancelMission, request);
}

int MissionExitCode(const v1::Mission& mission) {
  return mission.state() == v1::SUCCEEDED ? kExitOk : kExitFailure;
}

// Shows each change of a watched mission: one JSON line, a progress line redrawn in place
// on a terminal, or one progress line per change otherwise.
class ProgressView {
 public:
  explicit ProgressView(const Session& session)
      : session_(session), redraw_(!session.options().json && isatty(STDOUT_FILENO)) {}
  ~ProgressView() { Finish(); }
  ProgressView(const ProgressView&) = delete;
  ProgressView& operator=(const ProgressView&) = delete;

  void Show(const v1::Mission& mission) {
    if (session_.options().json) {
      session_.PrintJson(mission);
      return;
    }
    std::string line = FormatProgress(mission);
    if (line == last_) return;
    last_ = line;
    if (redraw_) {
      std::cout << '\r' << line << "\033[K" << std::flush;
      drawn_ = true;
    } else {
      std::cout << line << std::endl;
    }
  }

  // Ends the redrawn line so that what follows starts on its own.
  void Finish() {
    if (drawn_) std::cout << std::endl;
    drawn_ = false;
  }

 private:
  const Session& session_;
  bool redraw_;
  bool drawn_ = false;
  std::string last_;
};

// Watches a mission until it is terminal. With cancel_on_interrupt, Ctrl-C cancels the
// mission and the watch goes on until the mission reports CANCELED (bounded by
// kCancelGrace); without it, Ctrl-C just ends youbotctl (closing a watch does not cancel).
int Follow(Session& session, const std::string& id, bool cancel_on_interrupt) {
  auto context = session.StreamContext();
  std::optional<Interrupts::Guard> armed;
  if (cancel_on_interrupt) armed.emplace(session.interrupts());
  ProgressView view(session);
  std::jthread canceler([&](std::stop_token stop) {
    if (!cancel_on_interrupt || !session.interrupts().Wait(stop)) return;
    std::cerr << "\ncanceling mission " << id << std::endl;
    try {
      CancelMission(session, id);
    } catch (const RpcError& error) {
      std::cerr << error.what() << std::endl;
    }
    if (!session.interrupts().WaitForStop(stop, kCancelGrace)) context->TryCancel();
  });

  v1::WatchMissionRequest request;
  request.set_id(id);
  auto reader = session.missions().WatchMission(context.get(), request);
  v1::Mission mission;
  v1::Mission last;
  while (reader->Read(&mission)) {
    last = mission;
    view.Show(last);
  }
  grpc::Status status = reader->Finish();
  canceler.request_stop();
  canceler.join();
  view.Finish();

  if (!IsTerminal(last.state())) {
    // Cut short by us or by the server: report what the mission is now.
    if (!status.ok() && status.error_code() != grpc::StatusCode::CANCELLED) {
      throw RpcError("WatchMission", status);
    }
    last = GetMission(session, id);
  }
  if (!session.options().json) session.PrintText(FormatMission(last));
  if (session.interrupts().interrupted() && !IsTerminal(last.state())) return kExitInterrupted;
  return MissionExitCode(last);
}

// Prints a freshly started mission, then follows it with --wait.
int Started(Session& session, const Args& args, const v1::Mission& mission) {
  if (!args.Has("wait")) {
    session.Print(mission, FormatMission);
    return kExitOk;
  }
  if (!session.options().json) {
    session.PrintText("started " + FormatMissionLine(mission) + "  (Ctrl-C cancels)");
  }
  return Follow(session, mission.id(), /*cancel_on_interrupt=*/true);
}

// "easy"/"hard"/"empty" as a table kind, or nothing when the text is a table id.
// A table kind in any case (easy, EASY), as the Python CLI and the dashboard take it;
// anything else is a table id.
std::optional<v1::TableKind> TableKindOf(std::string text) {
  for (auto& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (text == "empty") return v1::EMPTY;
  if (text == "easy") return v1::EASY;
  if (text == "hard") return v1::HARD;
  return std::nullopt;
}

}  // namespace

int RunExplore(Session& session, const Args& args) {
  v1::ExploreRequest request;
  request.set_request_id(args.GetOr("request-id", ""));
  request.set_max_duration(args.Number("max-duration", 0.0));
  if (request.max_duration() < 0) throw UsageError("--max-duration must be >= 0");
  return Started(session, args,
                 Unary(session, "Explore", session.missions(), &Stub::Explore, request));
}

int RunIdentify(Session& session, const Args& args) {
  v1::IdentifyTablesRequest request;
  request.set_request_id(args.GetOr("request-id", ""));
  request.set_explore_first(args.Has("explore-first"));
  return Started(session, args, Unary(session, "IdentifyTables", session.missions(),
                                      &Stub::IdentifyTables, request));
}

int RunTransfer(Session& session, const Args& args) {
  v1::TransferObjectsRequest request;
  request.set_request_id(args.GetOr("request-id", ""));
  request.set_full_chain(args.Has("full-chain"));
  if (auto from = args.Get("source")) {
    if (auto kind = TableKindOf(*from)) {
      request.set_source_kind(*kind);
    } else {
      request.set_source_table_id(*from);
    }
  }
  if (auto to = args.Get("target-table")) {
    if (auto kind = TableKindOf(*to)) {
      request.set_target_kind(*kind);
    } else {
      request.set_target_table_id(*to);
    }
  }
  return Started(session, args, Unary(session, "TransferObjects", session.missions(),
                                      &Stub::TransferObjects, request));
}

int RunScriptedDrive(Session& session, const Args& args) {
  v1::ScriptedDriveRequest request;
  request.set_request_id(args.GetOr("request-id", ""));
  request.set_speed_scale(args.Number("speed-scale", 0.0));
  if (request.speed_scale() < 0 || request.speed_scale() > 1) {
    throw UsageError("--speed-scale must be in (0, 1]");
  }
  return Started(session, args, Unary(session, "ScriptedDrive", session.missions(),
                                      &Stub::ScriptedDrive, request));
}

int RunMissions(Session& session, const Args& args) {
  v1::ListMissionsRequest request;
  request.set_limit(static_cast<uint32_t>(args.Integer("limit", 0, 0, 1'000'000)));
  auto response =
      Unary(session, "ListMissions", session.missions(), &Stub::ListMissions, request);
  session.Print(response, [](const v1::ListMissionsResponse& r) {
    std::string out = Fmt("%d missions\n", r.missions_size());
    for (const auto& m : r.missions()) out += FormatMissionLine(m) + "\n";
    return out;
  });
  return kExitOk;
}

int RunMissionGet(Session& session, const Args& args) {
  session.Print(GetMission(session, args.positionals().at(0)), FormatMission);
  return kExitOk;
}

int RunMissionWatch(Session& session, const Args& args) {
  return Follow(session, args.positionals().at(0), /*cancel_on_interrupt=*/false);
}

int RunMissionWait(Session& session, const Args& args) {
  v1::WaitMissionRequest request;
  request.set_id(args.positionals().at(0));
  const double timeout = args.Number("timeout", 0.0);
  if (timeout < 0) throw UsageError("--timeout must be >= 0");
  request.set_timeout(timeout);
  // The server gives up after `timeout` (600 s when 0); leave it room to answer.
  auto deadline = std::chrono::milliseconds(
      static_cast<long long>(1000 * ((timeout > 0 ? timeout : 600.0) + 30.0)));
  auto context = session.Context(deadline);
  v1::Mission mission;
  Check("WaitMission", session.missions().WaitMission(context.get(), request, &mission));
  session.Print(mission, FormatMission);
  return MissionExitCode(mission);
}

int RunMissionCancel(Session& session, const Args& args) {
  std::string id;
  if (!args.positionals().empty()) {
    id = args.positionals()[0];
  } else {
    id = Unary(session, "GetState", session.robot(), &v1::RobotService::Stub::GetState,
               v1::GetStateRequest())
             .active_mission_id();
    if (id.empty()) throw std::runtime_error("no mission is running; give its ID");
  }
  session.Print(CancelMission(session, id), FormatMission);
  return kExitOk;
}

}  // namespace youbot::ctl
