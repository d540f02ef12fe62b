#pragma once
// SampleJob: the diffusion model's placement pipeline on a worker thread for the workbench's denoising
// stepper and the guidance studio's A/B runs and sweeps — the scene's clouds and robustness field, K candidates with
// the full trace, each validated (with the robustness after placing when the options ask). QtCore only.
#include <memory>
#include <optional>
#include <vector>

#include "jobs/job.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/proposal.h"
#include "poise/placement/dataset.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"

namespace poise::app {

/// One guidance setting of a batch: its weight γ, every how many steps it acts, and whether the
/// configuration's corrections act too (false: SamplerConfig::withoutCorrections()). The rest of the
/// configuration is the job's, held the same for every setting.
struct GuidanceSetting {
  double gamma = 0.03;
  int every = 2;
  bool corrections = true;
};

class SampleJob : public Job {
  Q_OBJECT
 public:
  ~SampleJob() override { stopWorker(); }
  /// `scene` must have an object (SceneSpec::object); the model is shared, read-only, with the owner. The
  /// pipeline is ml::proposePlacements (the CLI's `sample`) with the trace and every step's clearance kept,
  /// run once per guidance setting with the same seeds (none given: the options' own γ and n): an A/B
  /// comparison or a guidance sweep. The scene's clouds and robustness field are made once.
  SampleJob(SceneSpec scene, std::shared_ptr<const ml::DiffusionModel> model, ml::ProposalOptions options,
            std::vector<GuidanceSetting> settings = {}, PlannerOptions planner = {}, QObject* parent = nullptr);

  const std::vector<GuidanceSetting>& settings() const { return settings_; }
  /// the options of the k-th batch (the job's, with that setting's γ, n and corrections)
  ml::ProposalOptions optionsOf(std::size_t k) const;
  /// one per setting, in order
  const std::vector<ml::Proposal>& proposals() const { return proposals_; }
  /// the proposals moved out (after the job finished; a trace can be large)
  std::vector<ml::Proposal> takeProposals() { return std::move(proposals_); }
  const ml::ProposalOptions& options() const { return options_; }

 protected:
  void run(Progress& progress) override;

 private:
  SceneSpec scene_;
  std::shared_ptr<const ml::DiffusionModel> model_;
  ml::ProposalOptions options_;
  std::vector<GuidanceSetting> settings_;
  PlannerOptions planner_;
  std::vector<ml::Proposal> proposals_;
};

/// A run as `sample --out` writes it (seed, guidance, steps, settle, candidates, best, valid_count), with the
/// scene and model it came from; written atomically. Throws std::runtime_error naming the file.
void writeProposalFile(const std::string& path, const ml::Proposal& proposal, const ml::ProposalOptions& options,
                       const std::string& scene, const std::string& model);

/// Trains a model on a dataset folder (all scenes but `excludedScene`) with the default network config and
/// writes it to `outPath` (atomically); a checkpoint `<outPath>.ckpt` every 10 epochs and on cancel, so
/// `poise --no-gui train --resume` can continue it. epochDone() reports every epoch (queued to the owner).
class TrainJob : public Job {
  Q_OBJECT
 public:
  ~TrainJob() override { stopWorker(); }
  /// robustnessFeatureCap > 0: the encoder's robustness input (beyond the paper; `train --robustness-feature`)
  /// resume: continue `<outPath>.ckpt` (its network config; the data and options must be those it was
  /// started with) instead of starting afresh
  TrainJob(QString datasetDir, QString excludedScene, ml::TrainOptions options, QString outPath,
           double robustnessFeatureCap = 0, bool resume = false, QObject* parent = nullptr);
  bool resumes() const { return resume_; }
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
  bool resume_;
  std::vector<ml::EpochLog> log_;
};

/// The expert planner's training data (generateDataset, as `poise --no-gui dataset`): a seeded dataset folder
/// written in work units, so that a cancelled run keeps its finished units and the same job resumes it.
class DatasetJob : public Job {
  Q_OBJECT
 public:
  ~DatasetJob() override { stopWorker(); }
  DatasetJob(DatasetConfig config, QString outDir, QObject* parent = nullptr);
  const DatasetRunSummary& summary() const { return summary_; }
  QString outDir() const { return outDir_; }

 protected:
  void run(Progress& progress) override;

 private:
  DatasetConfig config_;
  QString outDir_;
  DatasetRunSummary summary_;
};

}  // namespace poise::app
