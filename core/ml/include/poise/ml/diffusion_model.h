#pragma once
// The diffusion placement model (docs/model.md): PointNet encoder of the local scene context and the object,
// a denoiser predicting x0 (1-D U-Net or residual MLP), trained on planner placements and sampled with
// per-step observation processing and optional robustness guidance. Public types are Eigen/std only.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "poise/base/progress.h"
#include "poise/ml/distributed.h"
#include "poise/ml/guidance.h"
#include "poise/ml/pose_representation.h"
#include "poise/ml/sampler_config.h"
#include "poise/placement/dataset.h"
#include "poise/placement/planner.h"

namespace poise::ml {

inline constexpr int kModelFormatVersion = 4;
/// formats 2 (no checksum) and 3 (the weights' checksum only, not the header's): read only to convert
/// them (`model upgrade`)
inline constexpr int kLegacyModelFormatVersion = 2;
inline constexpr int kUnsignedHeaderFormatVersion = 3;

struct ModelConfig {
  std::string denoiser = "unet";  ///< "unet" (Janner-style 1-D U-Net) or "mlp" (residual MLP)
  int timeSteps = 100;            ///< T of the squared-cosine schedule
  int sceneNetworkPoints = 256;   ///< context points fed to the encoder (subsampled, seeded)
  int objectNetworkPoints = 256;  ///< object points fed to the encoder
  std::string context = "knn";    ///< "knn" (docs/model.md: the union of the query points' k nearest scene
                                  ///< points) or "global" (the whole scene cloud, subsampled)
  int k = 16;                     ///< KNN context per query point
  int queryPoints = 64;           ///< object points whose k nearest scene points form the context
  int maxContext = 512;           ///< cap on the context's size
  int latent = 1024;              ///< encoder output
  int width = 256;                ///< denoiser width (MLP hidden size / U-Net channels × 4)
  int timeEmbedding = 64;
  double positionScale = 1.0;  ///< m per unit of the normalised position (set from the data)
  /// beyond the paper (docs/model.md: the network sees xyz + one-hot only): > 0 adds a sixth input channel,
  /// min(R, cap) / cap of each context point's robustness (+inf → 1; object points 0), with this cap in N
  double robustnessFeatureCap = 0;
  std::uint64_t seed = 0;  ///< weight initialisation
};

struct ModelMetadata {
  std::string datasetManifestHash, excludedScene, gitRevision;
  std::string objectName;  ///< the object its training data placed ("" in files written before it was kept)
  std::uint64_t trainingSeed = 0;
  int epochs = 0;
  double finalLoss = 0;
};

/// Why a model's placements of the object named `objectName` mean nothing — "was trained to place "cube",
/// not "plate"; …" — or "" when it was trained on that object or its file does not say which.
std::string objectMismatch(const ModelMetadata& model, const std::string& objectName);

/// One training example: the scene cloud (world frame) with normals, the object cloud (frame O), X_WO.
struct TrainingExample {
  const std::vector<Eigen::Vector3d>* scenePoints = nullptr;
  const std::vector<Eigen::Vector3d>* sceneNormals = nullptr;
  const std::vector<Eigen::Vector3d>* objectPoints = nullptr;
  Pose X_WO;
  const std::vector<double>* sceneRobustness = nullptr;  ///< per scene point; needed by a robustness-feature model
};

struct EpochLog {
  int epoch;
  double loss, learningRate, seconds;
};

struct TrainOptions {
  int epochs = 200;
  int batch = 32;
  double learningRate = 1e-3;
  double weightDecay = 1e-4;
  int warmupEpochs = 5;
  bool augment = true;  ///< rotation about z + translation per example per epoch (docs/scene-format.md ranges)
  /// beyond the paper: 0 = its plain x0 MSE averaged over t; γ > 0 = min-SNR weighting (Hang et al. 2023),
  /// each example's squared error × min(SNR_t, γ)/γ with SNR_t = ᾱ_t/(1 − ᾱ_t): the high-noise steps, whose
  /// error is mostly the irreducible ambiguity between placements, stop drowning out the low-noise ones
  double minSnrGamma = 0;
  std::uint64_t seed = 0;
  int threads = 2;  ///< torch intra-op threads and observation workers
  /// checkpoints (weights, optimiser, RNG, epoch, log): every N epochs (0 = never) and when cancelled
  int checkpointEvery = 0;
  /// also after the first epoch that ends this many minutes after the last checkpoint (or the start), so a
  /// killed run of long epochs or few epochs leaves something to resume; 0 = after every epoch, < 0 = never
  double checkpointMinutes = -1;
  std::string checkpointPath;  ///< "" = no checkpoints
  std::string resumeFrom;      ///< a checkpoint to continue exactly ("" = start fresh)
  /// model files of the run so far after these epochs (a learning curve from one run): `<snapshotStem>.epochN.pt`
  std::vector<int> snapshotEpochs;
  std::string snapshotStem;
  /// once the examples and the checkpoint to resume are checked, before the first epoch: the epochs done
  std::function<void(int)> onStart;
  /// after every epoch: the log so far (incl. resumed epochs); in a distributed run on rank 0 only
  std::function<void(const std::vector<EpochLog>&)> onEpoch;
  /// beyond the paper: one of several processes training together (data-parallel, the same global batch:
  /// each process takes its part of every batch and the gradients are summed). The same seed gives the
  /// same losses and model, to float rounding, whatever the number of processes.
  DistributedOptions distributed;
};

/// One batch's sampling: the sampler's configuration (SamplerConfig, the `poise` preset unless set) and the
/// run's own settings.
struct SampleOptions : SamplerConfig {
  SampleOptions() = default;
  explicit SampleOptions(const SamplerConfig& config) : SamplerConfig(config) {}
  int count = 10;  ///< candidates, denoised in one batch
  std::uint64_t seed = 0;
  int threads = 2;
  /// the network on the CPU kernels with packed weights (docs/model.md, "What got sampling there"); false: on
  /// torch's modules as in training — the reference the kernels are tested against (same candidates to
  /// float rounding)
  bool cpuKernels = true;
};

struct SceneInput {
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<double> robustness;    ///< for guidance (+inf allowed); may be empty without guidance
  std::vector<ConvexPlanes> bodies;  ///< the scene's convex bodies, for the optional penetration term
  Eigen::Vector3d objectCom_O = Eigen::Vector3d::Zero();  ///< the object's centre of mass, for the support step
  LoadPaths loads = {};  ///< what each body carries and where it rests, for the load step (may be empty)
};

/// The training examples of a dataset — every scene but `excludedScene` ("" = none; pointers into `data`,
/// which must outlive them) — and the position scale a model for them should use: the RMS coordinate of
/// the placements (at least 0.1 m), so that the normalised data roughly matches N(0, I).
struct TrainingSet {
  std::vector<TrainingExample> examples;
  double positionScale = 1;
  int scenes = 0;  ///< scenes used
};
TrainingSet trainingSet(const Dataset& data, const std::string& excludedScene = "");

/// The model's view of a planner's scene: its cloud with normals and robustness field, and the planes of
/// its convex bodies (for the penetration term).
SceneInput sceneInputFrom(const PlacementProblem& problem);

/// Everything the GUI stepper shows: the candidates after every step, and where guidance acted.
struct SampleTrace {
  std::vector<Vector9d> start;                   ///< x_T per candidate (metres)
  std::vector<int> timesteps;                    ///< t of each step, descending
  std::vector<char> guided;                      ///< was step s guided
  std::vector<std::vector<Vector9d>> poses;      ///< [step][candidate] after the step (metres)
  std::vector<std::vector<double>> J;            ///< [step][candidate], NaN on unguided steps
  std::vector<std::vector<Vector9d>> gradients;  ///< [step][candidate] dJ/dx (metres), zero if unguided
  /// [step][candidate] how far each part of the step moves the position (m): the denoising update
  /// (posterior mean − x_t) and the guidance step γ ∇J (0 if unguided)
  std::vector<std::vector<double>> denoiseMoves, guidanceMoves;
  /// [step][candidate] the guidance's change of the 9-D vector (position in m; the rotation columns as they
  /// are), as it reaches the sample (zero if unguided); its position part's norm is guidanceMoves
  std::vector<std::vector<Vector9d>> guidanceSteps;
  std::vector<double> noiseSigma;  ///< [step] the added noise's standard deviation per coordinate (m)
};

struct SampleTiming {
  double observation = 0, network = 0, guidance = 0, total = 0;  ///< seconds
};

class DiffusionModel {
 public:
  explicit DiffusionModel(const ModelConfig& config = {});
  ~DiffusionModel();
  DiffusionModel(DiffusionModel&&) noexcept;
  DiffusionModel& operator=(DiffusionModel&&) noexcept;

  const ModelConfig& config() const;
  const ModelMetadata& metadata() const;
  std::size_t parameterCount() const;

  /// "cpu" or "cuda"; throws std::invalid_argument naming the device if it is unknown or unavailable
  void setDevice(const std::string& device);
  std::string device() const;
  static bool cudaAvailable();

  /// Trains in place; one log row per epoch (with a resume: the earlier epochs too). When progress asks to
  /// stop, the current epoch is finished, a checkpoint written (if a path is set) and Cancelled thrown.
  /// Throws InputError naming the checkpoint if it cannot be resumed (other config, options or data).
  std::vector<EpochLog> train(const std::vector<TrainingExample>& examples, const TrainOptions& options,
                              Progress& progress, ModelMetadata metadata = {});

  /// K candidate poses of the object (cloud in frame O) in the scene, seeded.
  std::vector<Pose> sample(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                           const std::vector<Eigen::Vector3d>& objectNormals, const SampleOptions& options,
                           SampleTrace* trace = nullptr, SampleTiming* timing = nullptr) const;

  /// One file: format version, config, metadata, float32 weights. Written atomically.
  void save(const std::string& path) const;
  /// Throws InputError naming the file: unreadable, truncated/corrupted, wrong version, a configuration out
  /// of range, weights of another shape or failing their checksum, a header failing its own.
  /// allowUnverified also reads formats 2 (no checksum) and 3 (no header checksum), for converting them.
  static DiffusionModel load(const std::string& path, bool allowUnverified = false);
  /// The model a checkpoint continues (its config; weights are loaded by train() with resumeFrom).
  static DiffusionModel fromCheckpoint(const std::string& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::ml
