#pragma once
// Settling a proposed placement along gravity (beyond the paper; docs/model.md, "Settling"): the object moves
// along the vertical only — lifted out of any body it penetrates, or dropped onto the first body below
// it — so that it rests in contact. Exact for convex polyhedra: for each scene body B the translations
// s·up at which the object's hull meets B form an interval [lo_B, hi_B], found by two small LPs (CLP)
// over a point b ∈ B with b − s·up in the object's hull. Optionally it is then levelled: when one of its
// own faces is within maxTilt of lying flush on the face of B it rests on — the face whose interior holds
// the contact or, on an edge or corner of B (the object overhangs it), the most upward face meeting there
// — it is turned about the contact point until that face is flush, and dropped again.
#include <string>

#include "poise/placement/validity.h"

namespace poise {

struct SettleOptions {
  double maxShift = 0.1;       ///< m, the most each vertical move may take (else the candidate is left as it is)
  double clearance = 1e-4;     ///< m, gap left above the supporting surface (inside the contact tolerance)
  double maxTiltDegrees = 10;  ///< level the object onto its nearest face when tilted by at most this (0: never)
};

struct SettleResult {
  Pose X_WO;                   ///< the settled pose (the input pose when not settled)
  double shift = 0;            ///< m, the origin's displacement along up = −gravity/|gravity| (negative: dropped)
  bool settled = false;        ///< false: nothing below within maxShift, or it had to move farther
  std::string restingOn;       ///< the scene body it rests on after settling
  double levelledDegrees = 0;  ///< the rotation of the levelling (0: none)
};

/// Settles X_WO of the evaluator's object in the evaluator's scene (see the header comment).
SettleResult settleAlongGravity(const PlacementEvaluator& evaluator, const Pose& X_WO,
                                const SettleOptions& options = {});
/// The settling step of the batch pipelines: every pose settled, in order.
std::vector<SettleResult> settleBatch(const PlacementEvaluator& evaluator, const std::vector<Pose>& poses,
                                      const SettleOptions& options = {});

}  // namespace poise
