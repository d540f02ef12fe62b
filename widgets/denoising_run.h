#pragma once
// A finished sampling run as the denoising panel and the guidance studio show it: the proposal (candidates,
// trace, clearance per step) with the options it was made with, and the verdict colours both use.
#include <QColor>
#include <QString>
#include <memory>
#include <vector>

#include "poise/ml/proposal.h"

namespace poise::ml {
class GuidanceLoss;
}
namespace poise::app {
class SampleJob;
}

namespace poise::gui {

/// A candidate's verdict: valid, or the first condition it fails (in the validity report's order).
enum class Verdict { Valid, Penetrating, NotInContact, Unstable };
Verdict verdictOf(const ValidityReport& report);
QString verdictName(Verdict verdict);
QColor verdictColor(Verdict verdict);

struct DenoisingRun {
  ml::Proposal proposal;
  ml::ProposalOptions options;

  int candidateCount() const { return static_cast<int>(proposal.candidates.size()); }
  /// 0 = x_T, then one per denoising step, then the settled pose when settling
  int stepCount() const;
  bool settled() const { return options.settle.has_value(); }
  Pose poseAt(int candidate, int step) const;
  /// the object's penetration and gap at that step
  const PoseClearance& clearanceAt(int candidate, int step) const;
  /// "γ = 0.1" (with "on the estimate" when guided there)
  QString label() const;
  double gamma() const { return options.sampling.guidance; }
  /// each scene point's share of the guidance's pair sum for candidate c at step s (the run's guidance
  /// options; empty without the scene in the proposal)
  std::vector<double> sceneShares(int candidate, int step) const;

 private:
  mutable std::shared_ptr<const ml::GuidanceLoss> loss_;  // built on first use
  // the last shares asked for: the overlay and the step text ask for the same step in turn
  mutable int sharesCandidate_ = -1, sharesStep_ = -1;
  mutable std::vector<double> shares_;
};

/// A finished job's runs, one per guidance setting in its order (its proposals are moved out).
std::vector<std::shared_ptr<const DenoisingRun>> takeRuns(app::SampleJob& job);

}  // namespace poise::gui
