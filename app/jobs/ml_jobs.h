#pragma once
// SampleJob: the diffusion model's sampler on a worker thread for the workbench's denoising stepper —
// the scene's clouds and robustness field, K candidates with the full trace, and each candidate's
// validity (penetration / contact / stability; the robustness after placing is left to the placement
// panel, which computes it for the pose the user looks at). QtCore only.
#include <memory>
#include <optional>
#include <vector>

#include "jobs/job.h"
#include "poise/ml/diffusion_model.h"
#include "poise/planner.h"
#include "poise/settle.h"

namespace poise::app {

class SampleJob : public Job {
  Q_OBJECT
 public:
  /// `scene` must have an object (SceneSpec::object); the model is shared, read-only, with the owner
  /// with `settle`, each candidate is then settled along gravity (beyond the paper) and validated there
  SampleJob(SceneSpec scene, std::shared_ptr<const ml::DiffusionModel> model, ml::SampleOptions options,
            PlannerOptions planner = {}, std::optional<SettleOptions> settle = std::nullopt, QObject* parent = nullptr);

  /// the sampled poses (before settling)
  const std::vector<Pose>& poses() const { return poses_; }
  /// one per candidate when settling was asked for, else empty
  const std::vector<SettleResult>& settled() const { return settled_; }
  const ml::SampleTrace& trace() const { return trace_; }
  /// validity of each final pose: the settled one when settling, else the sampled one
  const std::vector<ValidityReport>& reports() const { return reports_; }
  const ml::SampleTiming& timing() const { return timing_; }

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  std::shared_ptr<const ml::DiffusionModel> model_;
  ml::SampleOptions options_;
  PlannerOptions planner_;
  std::optional<SettleOptions> settle_;
  std::vector<Pose> poses_;
  std::vector<SettleResult> settled_;
  ml::SampleTrace trace_;
  std::vector<ValidityReport> reports_;
  ml::SampleTiming timing_;
};

/// Trains a model on a dataset folder (all scenes but `excludedScene`) with the default network config and
/// writes it to `outPath` (atomically); a checkpoint `<outPath>.ckpt` every 10 epochs and on cancel, so
/// `poise --no-gui train --resume` can continue it. epochDone() reports every epoch (queued to the owner).
class TrainJob : public Job {
  Q_OBJECT
 public:
  /// robustnessFeatureCap > 0: the encoder's robustness input (beyond the paper; `train --robustness-feature`)
  TrainJob(QString datasetDir, QString excludedScene, ml::TrainOptions options, QString outPath,
           double robustnessFeatureCap = 0, QObject* parent = nullptr);
  const std::vector<ml::EpochLog>& log() const { return log_; }
  QString outPath() const { return outPath_; }

 Q_SIGNALS:
  void epochDone(int epoch, double loss, double learningRate, double seconds);

 protected:
  void run(Progress& progress) override;

 private:
  QString dataset_, excluded_, outPath_;
  ml::TrainOptions options_;
  double robustnessFeatureCap_;
  std::vector<ml::EpochLog> log_;
};

}  // namespace poise::app
