#include "denoising_run.h"

#include <QObject>

#include "jobs/ml_jobs.h"
#include "poise/ml/guidance.h"
#include "poise/ml/pose_representation.h"

namespace poise::gui {

Verdict verdictOf(const ValidityReport& r) {
  if (r.valid) return Verdict::Valid;
  if (!r.penetrationFree) return Verdict::Penetrating;
  if (!r.inContact) return Verdict::NotInContact;
  return Verdict::Unstable;
}

QString verdictName(Verdict v) {
  switch (v) {
    case Verdict::Valid:
      return QObject::tr("valid");
    case Verdict::Penetrating:
      return QObject::tr("penetrating");
    case Verdict::NotInContact:
      return QObject::tr("not in contact");
    case Verdict::Unstable:
      return QObject::tr("unstable");
  }
  return {};
}

QColor verdictColor(Verdict v) {
  switch (v) {
    case Verdict::Valid:
      return QColor(46, 160, 67);
    case Verdict::Penetrating:
      return QColor(214, 39, 40);
    case Verdict::NotInContact:
      return QColor(90, 120, 200);
    case Verdict::Unstable:
      return QColor(240, 150, 20);
  }
  return {};
}

int DenoisingRun::stepCount() const { return static_cast<int>(proposal.trace.poses.size()) + (settled() ? 1 : 0); }

Pose DenoisingRun::poseAt(int candidate, int step) const {
  const ml::SampleTrace& trace = proposal.trace;
  const auto c = static_cast<std::size_t>(candidate);
  if (static_cast<std::size_t>(step) > trace.poses.size()) return proposal.candidates.at(c).X_WO;
  return ml::fromVector9(step == 0 ? trace.start.at(c) : trace.poses.at(static_cast<std::size_t>(step) - 1).at(c));
}

const PoseClearance& DenoisingRun::clearanceAt(int candidate, int step) const {
  return proposal.clearance.at(static_cast<std::size_t>(step)).at(static_cast<std::size_t>(candidate));
}

std::vector<double> DenoisingRun::sceneShares(int candidate, int step) const {
  const ml::SceneInput& scene = proposal.scene;
  if (scene.points.empty() || proposal.objectPoints.empty()) return {};
  if (!loss_) {
    ml::GuidanceOptions o = options.sampling.guidanceOptions;
    o.penetrationWeight = o.lateralWeight = 0;  // the pair sum only
    loss_ = std::make_shared<const ml::GuidanceLoss>(scene.points, scene.normals, scene.robustness,
                                                     proposal.objectPoints, proposal.objectNormals, o);
  }
  if (candidate != sharesCandidate_ || step != sharesStep_) {
    shares_ = loss_->sceneShares(ml::toVector9(poseAt(candidate, step)));
    sharesCandidate_ = candidate;
    sharesStep_ = step;
  }
  return shares_;
}

QString DenoisingRun::label() const {
  const ml::SampleOptions& so = options.sampling;
  const QString corrections = so.corrections() ? QObject::tr(", corrections") : QString();
  if (so.guidance == 0)
    return so.corrections() ? QObject::tr("γ = 0 (no gradient), corrections") : QObject::tr("γ = 0 (no guidance)");
  return QObject::tr("γ = %1 every %2%3%4")
      .arg(so.guidance, 0, 'g', 4)
      .arg(so.guidanceEvery)
      .arg(so.guideCleanEstimate ? QObject::tr(", on the estimate") : QString())
      .arg(corrections);
}

std::vector<std::shared_ptr<const DenoisingRun>> takeRuns(app::SampleJob& job) {
  std::vector<ml::Proposal> proposals = job.takeProposals();
  std::vector<std::shared_ptr<const DenoisingRun>> runs;
  for (std::size_t k = 0; k < proposals.size(); ++k) {
    auto run = std::make_shared<DenoisingRun>();
    run->proposal = std::move(proposals[k]);
    run->options = job.optionsOf(k);
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace poise::gui
