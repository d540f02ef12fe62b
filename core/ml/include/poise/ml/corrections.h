#pragma once
// Poise's corrections of the network's clean estimate after each guided step (beyond the paper;
// docs/model.md): the contact step (with the drop), the level, support and load steps, each a Correction,
// applied in that order by one CorrectionChain, which the sampler calls once per candidate and guided step.
#include <memory>
#include <string>
#include <vector>

#include "poise/ml/guidance.h"
#include "poise/ml/pose_representation.h"

namespace poise::ml {

/// One correction: a move of a candidate given in normalised units (position / scale, the two rotation
/// columns), measured by the loss's scene geometry in metres.
class Correction {
 public:
  virtual ~Correction() = default;
  /// its setting's key ("contact_step", "level_step", "support_step", "load_step")
  virtual const char* key() const = 0;
  /// moves v in place; true when it moved it
  virtual bool apply(Vector9d& v, double scale) const = 0;
  /// a horizontal move (support, load): after a run of them that moved v, the chain takes the contact step
  /// once, so the candidate is brought back onto its support
  virtual bool horizontal() const { return false; }
};

class CorrectionChain {
 public:
  /// the corrections `options` switches on (a step above 0), in the order contact, level, support, load;
  /// `loss` (its geometry and options) must outlive the chain
  CorrectionChain(const GuidanceLoss& loss, const GuidanceOptions& options);
  ~CorrectionChain();
  CorrectionChain(CorrectionChain&&) noexcept;
  /// every correction on candidate v (normalised units, position / scale)
  void apply(Vector9d& v, double scale) const;
  bool empty() const { return steps_.empty(); }
  /// the keys of the corrections it holds, in order
  std::vector<std::string> keys() const;

 private:
  const GuidanceLoss* loss_;
  std::vector<std::unique_ptr<Correction>> steps_;
};

}  // namespace poise::ml
