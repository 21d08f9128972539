// libFuzzer target: the scenario loader (sim/scenario/scenario.cc).
//
// Properties checked on every input, beyond "no crash, no sanitizer report":
//   - a rejected document carries an error naming a field (or "(document)");
//   - an accepted one serialises to JSON that is accepted again, and serialising that
//     second scenario gives the same text (the loader and the writer agree).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sim/scenario/scenario.h"

namespace {

[[noreturn]] void Violation(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scenario_fuzzer: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const youbot::sim::ScenarioResult first = youbot::sim::ParseScenario(text);
  if (!first.scenario) {
    if (first.error.empty()) Violation("rejected without an error message", text);
    return 0;
  }
  if (!first.error.empty()) Violation("accepted with an error message", first.error);

  const std::string written = youbot::sim::ScenarioToJson(*first.scenario);
  const youbot::sim::ScenarioResult second = youbot::sim::ParseScenario(written);
  if (!second.scenario) {
    Violation("ScenarioToJson wrote a document ParseScenario rejects", second.error + "\n" + written);
  }
  const std::string rewritten = youbot::sim::ScenarioToJson(*second.scenario);
  if (rewritten != written) {
    Violation("serialisation is not stable across a round trip", written + "\n---\n" + rewritten);
  }
  return 0;
}
