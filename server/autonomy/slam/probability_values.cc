#include "server/autonomy/slam/probability_values.h"

#include <algorithm>
#include <cmath>

namespace youbot::autonomy::slam {

uint16_t ProbabilityToValue(float probability) {
  const float p = std::clamp(probability, kMinProbability, kMaxProbability);
  const float scaled = (p - kMinProbability) * (32766.0f / (kMaxProbability - kMinProbability));
  return static_cast<uint16_t>(1 + std::lround(scaled));
}

const std::vector<float>& ValueToProbabilityTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(kValueCount);
    t[0] = kMinProbability;
    for (int v = 1; v < kValueCount; ++v) {
      t[v] = kMinProbability + static_cast<float>(v - 1) * ((kMaxProbability - kMinProbability) / 32766.0f);
    }
    return t;
  }();
  return table;
}

std::vector<uint16_t> ComputeLookupTableToApplyOdds(float odds) {
  std::vector<uint16_t> table(kValueCount);
  table[0] = ProbabilityToValue(ProbabilityFromOdds(odds)) + kUpdateMarker;
  for (int v = 1; v < kValueCount; ++v) {
    const float p = ValueToProbabilityTable()[v];
    table[v] = ProbabilityToValue(ProbabilityFromOdds(odds * Odds(p))) + kUpdateMarker;
  }
  return table;
}

}  // namespace youbot::autonomy::slam
