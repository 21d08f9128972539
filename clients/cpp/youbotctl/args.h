// Command-line arguments of youbotctl: long flags (--name value, --name=value, or a bare
// --name for switches) and positional arguments. Only "--" starts a flag, so negative
// numbers such as "-0.5" are positional values.
#ifndef YOUBOT_CLIENTS_CPP_YOUBOTCTL_ARGS_H_
#define YOUBOT_CLIENTS_CPP_YOUBOTCTL_ARGS_H_

#include <map>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace youbot::ctl {

// A mistake on the command line; youbotctl prints it with the usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FlagSpec {
  std::string_view name;  // without the leading "--"
  std::string_view value;  // placeholder shown in the usage ("HZ"); empty for a switch
  std::string_view help;
  bool takes_value() const { return !value.empty(); }
};

class Args {
 public:
  // Parses tokens against the allowed flags. Throws UsageError on an unknown flag, a
  // missing value or a repeated flag.
  static Args Parse(std::span<const std::string> tokens, std::span<const FlagSpec> flags);

  bool Has(std::string_view flag) const { return flags_.contains(std::string(flag)); }
  std::optional<std::string> Get(std::string_view flag) const;
  std::string GetOr(std::string_view flag, std::string_view fallback) const;
  // A finite number, or the fallback when the flag is absent.
  double Number(std::string_view flag, double fallback) const;
  // A whole number in [min, max], or the fallback when the flag is absent.
  long long Integer(std::string_view flag, long long fallback, long long min,
                    long long max) const;

  const std::vector<std::string>& positionals() const { return positionals_; }
  // The i-th positional as a finite number; `what` names it in the error.
  double NumberAt(size_t index, std::string_view what) const;

 private:
  std::map<std::string, std::string, std::less<>> flags_;
  std::vector<std::string> positionals_;
};

// Parses a finite floating-point number; throws UsageError naming `what`.
double ParseNumber(std::string_view text, std::string_view what);
// Parses a whole number in [min, max]; throws UsageError naming `what`.
long long ParseInteger(std::string_view text, std::string_view what, long long min,
                       long long max);

}  // namespace youbot::ctl

#endif  // YOUBOT_CLIENTS_CPP_YOUBOTCTL_ARGS_H_
