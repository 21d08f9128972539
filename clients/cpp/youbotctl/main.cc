// youbotctl: the youbot robot service from the command line.
//
//   youbotctl [--target HOST:PORT] [--token TOKEN] [--json] COMMAND [ARGS] [FLAGS]
//
// Exit codes: 0 done, 1 an RPC failed (its status code name and message are printed) or a
// waited-for mission did not succeed, 2 a usage error, 130 interrupted.
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "clients/cpp/youbotctl/args.h"
#include "clients/cpp/youbotctl/commands.h"
#include "clients/cpp/youbotctl/format.h"
#include "clients/cpp/youbotctl/interrupts.h"
#include "clients/cpp/youbotctl/session.h"

namespace youbot::ctl {
namespace {

std::string FlagUsage(const FlagSpec& flag) {
  std::string text = "--" + std::string(flag.name);
  if (flag.takes_value()) text.append(" ").append(flag.value);
  return text;
}

std::string Usage() {
  std::string out = "usage: youbotctl [global flags] COMMAND [ARGS] [FLAGS]\n\ncommands:\n";
  for (const Command& command : Commands()) {
    std::string left = std::string(command.name);
    if (!command.synopsis.empty()) left.append(" ").append(command.synopsis);
    out += Fmt("  %-28s %s\n", left.c_str(), std::string(command.summary).c_str());
  }
  out += "\nglobal flags:\n";
  for (const FlagSpec& flag : GlobalFlags()) {
    out += Fmt("  %-28s %s\n", FlagUsage(flag).c_str(), std::string(flag.help).c_str());
  }
  out += "\n'youbotctl COMMAND --help' lists a command's flags.\n";
  return out;
}

std::string CommandUsage(const Command& command) {
  std::string out = "usage: youbotctl " + std::string(command.name);
  if (!command.synopsis.empty()) out += " " + std::string(command.synopsis);
  for (const FlagSpec& flag : command.flags) out += " [" + FlagUsage(flag) + "]";
  out += "\n  " + std::string(command.summary) + "\n";
  if (!command.flags.empty()) out += "\nflags:\n";
  for (const FlagSpec& flag : command.flags) {
    out += Fmt("  %-24s %s\n", FlagUsage(flag).c_str(), std::string(flag.help).c_str());
  }
  return out;
}

bool TakesValue(std::span<const FlagSpec> flags, std::string_view token) {
  std::string_view name = token.substr(2);
  if (name.find('=') != std::string_view::npos) return false;
  for (const FlagSpec& flag : flags) {
    if (flag.name == name) return flag.takes_value();
  }
  return false;
}

struct Invocation {
  const Command* command = nullptr;  // null: no command given
  std::vector<std::string> rest;     // every token but the command's words
};

// Finds the command word(s), skipping the global flags before them.
Invocation FindCommand(const std::vector<std::string>& tokens) {
  Invocation invocation;
  size_t i = 0;
  for (; i < tokens.size(); ++i) {
    if (!tokens[i].starts_with("--")) break;
    invocation.rest.push_back(tokens[i]);
    if (TakesValue(GlobalFlags(), tokens[i]) && i + 1 < tokens.size()) {
      invocation.rest.push_back(tokens[++i]);
    }
  }
  if (i == tokens.size()) return invocation;
  const std::string& verb = tokens[i];
  const std::string pair = i + 1 < tokens.size() ? verb + " " + tokens[i + 1] : "";
  bool has_subcommands = false;
  for (const Command& command : Commands()) {
    if (command.name == verb) invocation.command = &command;
    if (!pair.empty() && command.name == pair) {
      invocation.command = &command;
      ++i;
      break;
    }
    if (command.name.starts_with(verb + " ")) has_subcommands = true;
  }
  if (invocation.command == nullptr) {
    if (has_subcommands) {
      std::string known;
      for (const Command& command : Commands()) {
        if (command.name.starts_with(verb + " ")) {
          known += (known.empty() ? "" : ", ") + std::string(command.name.substr(verb.size() + 1));
        }
      }
      throw UsageError(verb + ": expected one of " + known);
    }
    throw UsageError("unknown command \"" + verb + "\"");
  }
  invocation.rest.insert(invocation.rest.end(), tokens.begin() + static_cast<long>(i) + 1,
                         tokens.end());
  return invocation;
}

std::string FromEnv(const char* name, std::string fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::string(value) : fallback;
}

int Run(const std::vector<std::string>& tokens, Interrupts& interrupts) {
  const Command* command = nullptr;
  try {
    Invocation invocation = FindCommand(tokens);
    command = invocation.command;
    std::vector<FlagSpec> flags(GlobalFlags().begin(), GlobalFlags().end());
    if (command != nullptr) flags.insert(flags.end(), command->flags.begin(), command->flags.end());
    Args args = Args::Parse(invocation.rest, flags);
    if (args.Has("help")) {
      std::cout << (command != nullptr ? CommandUsage(*command) : Usage());
      return kExitOk;
    }
    if (command == nullptr) throw UsageError("no command given");
    const size_t given = args.positionals().size();
    if (given < command->min_args || given > command->max_args) {
      std::string expected =
          command->min_args == command->max_args
              ? std::to_string(command->min_args)
              : Fmt("%zu to %zu", command->min_args, command->max_args);
      throw UsageError(Fmt("%s: expected %s argument%s%s%s, got %zu",
                           std::string(command->name).c_str(), expected.c_str(),
                           command->max_args == 1 ? "" : "s",
                           command->synopsis.empty() ? "" : " ",
                           command->synopsis.empty()
                               ? ""
                               : ("(" + std::string(command->synopsis) + ")").c_str(),
                           given));
    }
    SessionOptions options;
    options.target = args.GetOr("target", FromEnv("YOUBOT_TARGET", options.target));
    options.token = args.GetOr("token", FromEnv("YOUBOT_TOKEN", ""));
    options.json = args.Has("json");
    options.tls = args.Has("tls");
    if (const std::string ca = args.GetOr("tls-ca", FromEnv("YOUBOT_TLS_CA", "")); !ca.empty()) {
      std::ifstream in(ca, std::ios::binary);
      if (!in) throw UsageError("--tls-ca: cannot read '" + ca + "'");
      options.tls_ca_pem.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (options.tls_ca_pem.find("-----BEGIN CERTIFICATE-----") == std::string::npos)
        throw UsageError("--tls-ca: '" + ca + "' holds no PEM certificate");
    }
    const double deadline = args.Number("deadline", 30.0);
    if (deadline <= 0) throw UsageError("--deadline must be above 0");
    options.deadline = std::chrono::milliseconds(static_cast<long long>(deadline * 1000));
    Session session(std::move(options), interrupts);
    return command->run(session, args);
  } catch (const UsageError& error) {
    std::cerr << "youbotctl: " << error.what() << "\n";
    if (command != nullptr) {
      std::cerr << "\n" << CommandUsage(*command);
    } else if (tokens.empty()) {
      std::cerr << "\n" << Usage();
    } else {
      std::cerr << "run 'youbotctl --help' for the commands\n";
    }
    return kExitUsage;
  } catch (const RpcError& error) {
    std::cerr << "youbotctl: " << error.what() << std::endl;
    return kExitFailure;
  } catch (const std::exception& error) {
    std::cerr << "youbotctl: " << error.what() << std::endl;
    return kExitFailure;
  }
}

}  // namespace
}  // namespace youbot::ctl

int main(int argc, char** argv) {
  youbot::ctl::Interrupts interrupts;  // first: it blocks SIGINT before any thread starts
  std::vector<std::string> tokens(argv + 1, argv + argc);
  for (std::string& token : tokens) {
    if (token == "-h") token = "--help";
  }
  return youbot::ctl::Run(tokens, interrupts);
}
