// Probability values of occupancy grids, as Cartographer's mapping/probability_values.h.
//
// A cell stores its occupancy probability p in [kMinProbability, kMaxProbability] as a
// 15-bit value 1..32767; 0 means unknown. An update multiplies the cell's odds
// p / (1 - p) by the odds of a hit or a miss; the products are precomputed into lookup
// tables, one per update kind. While a scan is being inserted, updated cells carry
// kUpdateMarker (bit 15) so that each cell is updated at most once per scan.
#ifndef YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_VALUES_H_
#define YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_VALUES_H_

#include <cstdint>
#include <vector>

namespace youbot::autonomy::slam {

inline constexpr float kMinProbability = 0.1f;
inline constexpr float kMaxProbability = 1.0f - kMinProbability;
inline constexpr uint16_t kUnknownValue = 0;
inline constexpr uint16_t kUpdateMarker = 1u << 15;
inline constexpr int kValueCount = 32768;

inline float Odds(float probability) { return probability / (1.0f - probability); }
inline float ProbabilityFromOdds(float odds) { return odds / (odds + 1.0f); }

// Clamps p into [kMinProbability, kMaxProbability] and maps it to 1..32767.
uint16_t ProbabilityToValue(float probability);

// value (0..32767, no marker) -> probability; unknown maps to kMinProbability.
const std::vector<float>& ValueToProbabilityTable();

inline float ValueToProbability(uint16_t value) { return ValueToProbabilityTable()[value & 0x7fff]; }

// The table that applies `odds` to a cell value; results carry kUpdateMarker. An
// unknown cell becomes the probability of `odds` itself.
std::vector<uint16_t> ComputeLookupTableToApplyOdds(float odds);

}  // namespace youbot::autonomy::slam

#endif  // YOUBOT_SERVER_AUTONOMY_SLAM_PROBABILITY_VALUES_H_
