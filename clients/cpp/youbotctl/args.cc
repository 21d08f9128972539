#include "clients/cpp/youbotctl/args.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace youbot::ctl {

Args Args::Parse(std::span<const std::string> tokens, std::span<const FlagSpec> flags) {
  Args args;
  for (size_t i = 0; i < tokens.size(); ++i) {
    const std::string& token = tokens[i];
    if (!token.starts_with("--") || token == "--") {
      args.positionals_.push_back(token);
      continue;
    }
    std::string name = token.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name.resize(eq);
    }
    auto spec = std::find_if(flags.begin(), flags.end(),
                             [&](const FlagSpec& f) { return f.name == name; });
    if (spec == flags.end()) throw UsageError("unknown flag --" + name);
    if (args.flags_.contains(name)) throw UsageError("--" + name + " given twice");
    std::string value;
    if (spec->takes_value()) {
      if (inline_value) {
        value = *inline_value;
      } else if (i + 1 < tokens.size()) {
        value = tokens[++i];
      } else {
        throw UsageError("--" + name + " needs a value (" + std::string(spec->value) + ")");
      }
    } else if (inline_value) {
      throw UsageError("--" + name + " takes no value");
    }
    args.flags_.emplace(std::move(name), std::move(value));
  }
  return args;
}

std::optional<std::string> Args::Get(std::string_view flag) const {
  auto it = flags_.find(flag);
  if (it == flags_.end()) return std::nullopt;
  return it->second;
}

std::string Args::GetOr(std::string_view flag, std::string_view fallback) const {
  return Get(flag).value_or(std::string(fallback));
}

double Args::Number(std::string_view flag, double fallback) const {
  auto value = Get(flag);
  return value ? ParseNumber(*value, "--" + std::string(flag)) : fallback;
}

long long Args::Integer(std::string_view flag, long long fallback, long long min,
                        long long max) const {
  auto value = Get(flag);
  return value ? ParseInteger(*value, "--" + std::string(flag), min, max) : fallback;
}

double Args::NumberAt(size_t index, std::string_view what) const {
  if (index >= positionals_.size()) throw UsageError("missing " + std::string(what));
  return ParseNumber(positionals_[index], what);
}

double ParseNumber(std::string_view text, std::string_view what) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) {
    throw UsageError(std::string(what) + ": expected a finite number, got \"" +
                     std::string(text) + "\"");
  }
  return value;
}

long long ParseInteger(std::string_view text, std::string_view what, long long min,
                       long long max) {
  long long value = 0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || value < min || value > max) {
    throw UsageError(std::string(what) + ": expected a whole number in [" +
                     std::to_string(min) + ", " + std::to_string(max) + "], got \"" +
                     std::string(text) + "\"");
  }
  return value;
}

}  // namespace youbot::ctl
