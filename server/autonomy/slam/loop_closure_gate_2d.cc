#include "server/autonomy/slam/loop_closure_gate_2d.h"

#include <cmath>
#include <cstdlib>

namespace youbot::autonomy::slam {

std::vector<LoopClosureCandidate> LoopClosureGate2D::Check(const LoopClosureCandidate& candidate) {
  if (!options_.enabled) {
    ++statistics_.accepted;
    return {candidate};
  }
  const double translation = candidate.correction.translation().norm();
  const double rotation = std::abs(candidate.correction.rotation());
  const double translation_bound = TranslationBound(candidate.distance);
  const double rotation_bound = RotationBound(candidate.distance);
  if (translation > translation_bound || rotation > rotation_bound) {
    ++statistics_.rejected_implausible;
    return {};
  }
  const bool large = translation > options_.large_correction * translation_bound ||
                     rotation > options_.large_correction * rotation_bound;
  if (!large || candidate.score >= options_.high_score) {
    ++statistics_.accepted;
    return {candidate};
  }
  if (pending_ && std::abs(pending_->node_id - candidate.node_id) <= options_.agreement_nodes &&
      (pending_->correction.translation() - candidate.correction.translation()).norm() <=
          options_.agreement_translation &&
      std::abs(NormalizeAngle(pending_->correction.rotation() - candidate.correction.rotation())) <=
          options_.agreement_rotation) {
    std::vector<LoopClosureCandidate> out = {*pending_, candidate};
    pending_.reset();
    statistics_.accepted += 2;
    ++statistics_.confirmed;
    return out;
  }
  pending_ = candidate;
  ++statistics_.held;
  return {};
}

}  // namespace youbot::autonomy::slam
