// youbot-house: writes a generated house scenario as JSON.
//   youbot-house --seed N [--out FILE] [--width M] [--depth M] [--localization MODE]
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "sim/scenario/generator.h"
#include "sim/scenario/scenario.h"

namespace {

int Usage() {
  std::cerr << "usage: youbot-house --seed N [--out FILE] [--width M] [--depth M]\n"
               "                    [--localization gps_always|gps_periodic|none]\n"
               "Writes the house generated from seed N as scenario JSON (stdout by default).\n";
  return 2;
}

bool ParseNumber(const char* text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text, &end);
  return end && *end == '\0' && end != text;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace youbot::sim;
  GeneratorOptions options;
  long long seed = -1;
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    double v = 0;
    if (arg == "--help" || arg == "-h") return Usage(), 0;
    if (!has_value) return Usage();
    const char* value = argv[++i];
    if (arg == "--seed") {
      char* end = nullptr;
      seed = std::strtoll(value, &end, 10);
      if (!end || *end != '\0' || seed < 0 || seed > 0xffffffffLL) return Usage();
    } else if (arg == "--out") {
      out = value;
    } else if (arg == "--width" && ParseNumber(value, &v)) {
      options.width = v;
    } else if (arg == "--depth" && ParseNumber(value, &v)) {
      options.depth = v;
    } else if (arg == "--localization") {
      const std::string m = value;
      if (m == "gps_always") options.localization = LocalizationMode::kGpsAlways;
      else if (m == "gps_periodic") options.localization = LocalizationMode::kGpsPeriodic;
      else if (m == "none") options.localization = LocalizationMode::kNone;
      else return Usage();
    } else {
      return Usage();
    }
  }
  if (seed < 0) return Usage();
  const std::string json = ScenarioToJson(GenerateHouse(static_cast<uint32_t>(seed), options));
  // Check our own output against the loader.
  const ScenarioResult check = ParseScenario(json);
  if (!check.scenario) {
    std::cerr << "youbot-house: generated scenario does not validate: " << check.error << "\n";
    return 1;
  }
  if (out.empty()) {
    std::cout << json;
    return 0;
  }
  std::ofstream f(out, std::ios::binary);
  f << json;
  if (!f) {
    std::cerr << "youbot-house: cannot write " << out << "\n";
    return 1;
  }
  return 0;
}
