// Training: the epochs over the examples (augmentation, min-SNR weighting, AdamW with warm-up and cosine
// rate), checkpoints and exact resumption, data-parallel runs.
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "model_internal.h"
#include "parallel_for.h"
#include "poise/base/diagnostics.h"
#include "poise/base/file_io.h"
#include "poise/ml/distributed.h"
#include "poise/version.h"

namespace poise::ml {
namespace {

using namespace internal;

// sums the parameters' gradients over the processes of a distributed run (zero where a process has none)
void sumGradients(ProcessGroup& group, const std::vector<Tensor>& params) {
  std::size_t total = 0;
  for (const auto& p : params) total += static_cast<std::size_t>(p.numel());
  std::vector<float> flat(total, 0.0f);
  std::size_t at = 0;
  for (const auto& p : params) {
    const auto count = static_cast<std::size_t>(p.numel());
    if (p.grad().defined()) {
      const Tensor g = p.grad().to(torch::kCPU, torch::kFloat32).contiguous();
      std::copy(g.data_ptr<float>(), g.data_ptr<float>() + count, flat.begin() + static_cast<long>(at));
    }
    at += count;
  }
  group.sum(flat.data(), flat.size());
  at = 0;
  for (auto p : params) {
    const Tensor summed =
        torch::from_blob(flat.data() + at, p.sizes(), torch::kFloat32).to(p.device(), p.scalar_type());
    if (p.grad().defined())
      p.mutable_grad().copy_(summed);
    else
      p.mutable_grad() = summed.clone();
    at += static_cast<std::size_t>(p.numel());
  }
}

// every process of a distributed run must run the same collectives: the same data, batches, epochs and
// model; a difference is an error on every rank, naming what differs, instead of mismatched collectives
void requireAgreement(ProcessGroup& group, const std::vector<std::pair<std::string, double>>& values) {
  std::vector<double> sums;
  for (const auto& [name, v] : values) {
    sums.push_back(v);
    sums.push_back(v * v);
  }
  group.sum(sums);
  const double n = group.size();
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i].second;
    if (sums[2 * i] != n * v || sums[2 * i + 1] != n * v * v) {
      throw std::runtime_error("distributed training: the processes disagree on the " + values[i].first + " (rank " +
                               std::to_string(group.rank()) + " has " + std::to_string(static_cast<long long>(v)) +
                               "); start every rank with the same data, options and checkpoint");
    }
  }
}

double cosineRate(const TrainOptions& o, int epoch) {
  if (epoch < o.warmupEpochs) return o.learningRate * (epoch + 1) / o.warmupEpochs;
  return o.learningRate * 0.5 *
         (1 + std::cos(M_PI * (epoch - o.warmupEpochs) / std::max(1, o.epochs - o.warmupEpochs)));
}

nlohmann::json trainOptionsJson(const TrainOptions& o) {
  return {{"epochs", o.epochs},
          {"batch", o.batch},
          {"learning_rate", o.learningRate},
          {"weight_decay", o.weightDecay},
          {"warmup_epochs", o.warmupEpochs},
          {"augment", o.augment},
          {"seed", o.seed},
          {"min_snr_gamma", o.minSnrGamma}};
}

using Processors = std::map<const void*, std::unique_ptr<ObservationProcessor>>;

// restores the weights, optimiser, generator and log of a checkpoint after checking that it belongs to this
// model, these options and this data; returns the epochs it had done
int resumeCheckpoint(const std::string& path, ModelCore& m, torch::optim::AdamW& optimizer, Rng& rng,
                     const nlohmann::json& optionsJson, const ModelMetadata& metadata, std::vector<EpochLog>& log) {
  torch::serialize::InputArchive archive;
  const nlohmann::json header = readHeader(archive, path, "poise_checkpoint", readFile(path));
  if (header.value("format", "") != kCheckpointFormat || header.value("version", 0) != kCheckpointFormatVersion) {
    throw InputError(path, "is not a training checkpoint of this Poise (format \"" + header.value("format", "") +
                               "\", version " + std::to_string(header.value("version", 0)) + ")");
  }
  if (header.at("config") != configJson(m.config)) {
    throw InputError(path, "was written for another model configuration; resume with the model it belongs to");
  }
  for (const auto& [key, value] : optionsJson.items()) {
    if (header.at("options").value(key, nlohmann::json()) != value) {
      throw InputError(path, "was trained with " + key + " = " +
                                 header.at("options").value(key, nlohmann::json()).dump() + ", this run asks for " +
                                 value.dump() + "; resume with the same training options");
    }
  }
  const auto& md = header.at("metadata");
  if (md.value("dataset_manifest_hash", "") != metadata.datasetManifestHash ||
      md.value("excluded_scene", "") != metadata.excludedScene) {
    throw InputError(path, "was trained on other data (dataset " + md.value("dataset_manifest_hash", "") +
                               ", excluded scene \"" + md.value("excluded_scene", "") +
                               "\"); resume with the same --data and --exclude-scene");
  }
  try {
    torch::serialize::InputArchive netArchive, optArchive;
    archive.read("net", netArchive);
    archive.read("optimizer", optArchive);
    // checkpoints from before the checksum carry none: their weights are loaded unverified
    loadWeights(m.net, netArchive, path, header.value("weights_fnv1a64", std::string()));
    m.net->to(m.device);
    optimizer.load(optArchive);
    rng.restore(header.at("rng").get<std::string>());
  } catch (const c10::Error&) {
    throw InputError(path, "weights or optimiser state do not match the model (corrupted checkpoint)");
  } catch (const std::invalid_argument&) {
    throw InputError(path, "has a corrupted random-generator state");
  }
  for (const auto& row : header.at("log")) {
    log.push_back({row.at(0).get<int>(), row.at(1).get<double>(), row.at(2).get<double>(), row.at(3).get<double>()});
  }
  return header.at("epochs_done").get<int>();
}

void writeCheckpoint(const std::string& path, const ModelCore& m, const torch::optim::AdamW& optimizer, const Rng& rng,
                     const nlohmann::json& optionsJson, const ModelMetadata& metadata, int epochsDone,
                     const std::vector<EpochLog>& log) {
  nlohmann::json header;
  header["format"] = kCheckpointFormat;
  header["version"] = kCheckpointFormatVersion;
  header["config"] = configJson(m.config);
  header["options"] = optionsJson;
  header["metadata"] = metadataJson(metadata);
  header["epochs_done"] = epochsDone;
  header["rng"] = rng.state();
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : log) rows.push_back({r.epoch, r.loss, r.learningRate, r.seconds});
  header["log"] = rows;
  header["weights_fnv1a64"] = weightsChecksum(m.net);
  torch::serialize::OutputArchive archive, netArchive, optArchive;
  archive.write("poise_checkpoint", c10::IValue(header.dump()));
  m.net->save(netArchive);
  optimizer.save(optArchive);
  archive.write("net", netArchive);
  archive.write("optimizer", optArchive);
  std::ostringstream bytes;
  archive.save_to(bytes);
  writeFileAtomically(path, bytes.str());
}

// one batch's network inputs: noisy centred poses, their clean targets, steps, min-SNR weights, point sets
struct NoisyBatch {
  Tensor xt, x0, t, weight, points;
};

// examples[order[begin + i]] for i < B, each noised and augmented from its own seeded stream
NoisyBatch noisyBatch(const ModelCore& m, const std::vector<TrainingExample>& examples,
                      const std::vector<std::size_t>& order, std::size_t begin, long B,
                      const std::vector<std::uint64_t>& seeds, const TrainOptions& options,
                      const Processors& processors) {
  const double scale = m.config.positionScale;
  const int T = m.config.timeSteps;
  auto xt = torch::zeros({B, 9}, torch::kFloat32), x0 = torch::zeros({B, 9}, torch::kFloat32);
  auto tt = torch::zeros({B}, torch::kFloat32), wt = torch::ones({B}, torch::kFloat32);
  std::vector<Tensor> points(static_cast<std::size_t>(B));
  auto xa = xt.accessor<float, 2>(), x0a = x0.accessor<float, 2>();
  auto ta = tt.accessor<float, 1>(), wa = wt.accessor<float, 1>();
  parallelFor(B, options.threads, [&](long i) {
    Rng er(seeds[static_cast<std::size_t>(i)]);
    const TrainingExample& e = examples[order[begin + static_cast<std::size_t>(i)]];
    // augmentation V: yaw about z and a translation (the scene moves with the pose)
    Pose V;
    if (options.augment) {
      V.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(er.uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()));
      V.position = {er.uniform(-2, 2), er.uniform(-2, 2), er.uniform(-0.5, 0.5)};
    }
    Vector9d clean = toVector9(V * e.X_WO);
    clean.head<3>() /= scale;
    const int t = 1 + static_cast<int>(er.below(static_cast<std::uint64_t>(T)));
    const double ab = m.schedule.alphaBar(t);
    Vector9d noisy;
    for (int k = 0; k < 9; ++k) noisy[k] = std::sqrt(ab) * clean[k] + std::sqrt(1 - ab) * er.normal();
    // observe in the nominal scene frame, then turn the centred result by V's rotation
    const Pose X_nominal = Pose::fromIsometry(V.isometry().inverse() * toPose(noisy, scale).isometry());
    Observation obs = processors.at(e.scenePoints)->observe(X_nominal);
    const Eigen::Matrix3d R = V.orientation.toRotationMatrix();
    for (auto& p : obs.context_C) p = R * p;
    for (auto& p : obs.object_C) p = R * p;
    const Eigen::Vector3d centroid = V * obs.centroid_W;
    Vector9d inCentred = noisy, outCentred = clean;
    inCentred.head<3>() -= centroid / scale;
    outCentred.head<3>() -= centroid / scale;
    for (int k = 0; k < 9; ++k) {
      xa[i][k] = static_cast<float>(inCentred[k]);
      x0a[i][k] = static_cast<float>(outCentred[k]);
    }
    ta[i] = static_cast<float>(t);
    if (options.minSnrGamma > 0) {
      wa[i] = static_cast<float>(std::min(ab / (1 - ab), options.minSnrGamma) / options.minSnrGamma);
    }
    points[static_cast<std::size_t>(i)] = m.pointsFor(obs, er, e.sceneRobustness);
  });
  return {xt, x0, tt, wt, torch::stack(points)};
}

// one optimiser step on a batch of `global` examples, of which this process holds `batch`; returns the
// batch's summed loss (a distributed run: this process's share of it)
double optimiserStep(ModelCore& m, torch::optim::AdamW& optimizer, const NoisyBatch& batch, ProcessGroup* group,
                     long global, long B, bool minSnr) {
  const auto pred = m.net->forward(batch.xt.to(m.device), batch.t.to(m.device), batch.points.to(m.device));
  const auto x0 = batch.x0.to(m.device);
  if (!group) {
    const auto loss = minSnr ? ((pred - x0).pow(2).mean(1) * batch.weight.to(m.device)).mean() : F::mse_loss(pred, x0);
    loss.backward();
    optimizer.step();
    return loss.item<double>() * static_cast<double>(B);
  }
  // this part's share of the batch mean; summed over the processes it is the one-process loss
  const auto perExample = (pred - x0).pow(2).mean(1) * batch.weight.to(m.device);
  const auto share = perExample.sum() / static_cast<double>(global);
  share.backward();
  sumGradients(*group, m.net->parameters());
  optimizer.step();
  return share.item<double>() * static_cast<double>(global);
}

// one pass over the examples in a fresh shuffled order; returns the summed loss of this process's shares
double runEpoch(ModelCore& m, torch::optim::AdamW& optimizer, Rng& rng, const std::vector<TrainingExample>& examples,
                const TrainOptions& options, const Processors& processors, ProcessGroup* group, int epoch,
                Progress& progress) {
  const std::size_t n = examples.size();
  const std::size_t batch = static_cast<std::size_t>(std::max(1, options.batch));
  const int batches = static_cast<int>((n + batch - 1) / batch);
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  double epochLoss = 0;
  for (int b = 0; b < batches; ++b) {
    const std::size_t begin0 = static_cast<std::size_t>(b) * batch;
    const std::size_t end0 = std::min(n, begin0 + batch);
    const long global = static_cast<long>(end0 - begin0);
    // every example draws from its own stream, seeded in order: the batch does not depend on threads, nor
    // on how a distributed run shares it out (each process takes its contiguous part)
    std::vector<std::uint64_t> seeds(static_cast<std::size_t>(global));
    for (auto& sd : seeds) sd = rng.next();
    const long lo = group ? global * group->rank() / group->size() : 0;
    const long hi = group ? global * (group->rank() + 1) / group->size() : global;
    const long B = hi - lo;
    optimizer.zero_grad();
    if (B == 0) {  // more processes than examples in this batch: this one adds no gradient, but steps
      sumGradients(*group, m.net->parameters());
      optimizer.step();
    } else {
      const std::vector<std::uint64_t> mine(seeds.begin() + lo, seeds.begin() + hi);
      const NoisyBatch noisy =
          noisyBatch(m, examples, order, begin0 + static_cast<std::size_t>(lo), B, mine, options, processors);
      epochLoss += optimiserStep(m, optimizer, noisy, group, global, B, options.minSnrGamma > 0);
    }
    progress.report((epoch + (b + 1.0) / batches) / options.epochs, "training");
  }
  return epochLoss;
}

// the metadata of the model after `epochs` epochs
ModelMetadata finishedMetadata(ModelMetadata md, int epochs, const std::vector<EpochLog>& log, std::uint64_t seed) {
  md.epochs = epochs;
  md.finalLoss = log.empty() ? 0.0 : log.back().loss;
  md.trainingSeed = seed;
  if (md.gitRevision.empty()) md.gitRevision = kGitRevision;
  return md;
}

}  // namespace

std::vector<EpochLog> DiffusionModel::train(const std::vector<TrainingExample>& examples, const TrainOptions& options,
                                            Progress& progress, ModelMetadata metadata) {
  if (examples.empty()) throw std::invalid_argument("train: no examples");
  Impl& m = *impl_;
  torch::set_num_threads(std::max(1, options.threads));
  torch::manual_seed(options.seed);
  Rng rng(options.seed);
  // one observation processor (k-d tree) per distinct scene cloud; augmentation is applied by rotating
  // the centred observation, since the processing is translation-equivariant
  Processors processors;
  for (const auto& e : examples) {
    auto& p = processors[e.scenePoints];
    if (!p) p = std::make_unique<ObservationProcessor>(*e.scenePoints, *e.objectPoints, m.observationOptions());
    m.requireRobustness(e.sceneRobustness, e.scenePoints->size(), "training");
  }
  torch::optim::AdamW optimizer(m.net->parameters(),
                                torch::optim::AdamWOptions(options.learningRate).weight_decay(options.weightDecay));
  std::vector<EpochLog> log;
  const nlohmann::json optionsJson = trainOptionsJson(options);
  const int firstEpoch = options.resumeFrom.empty()
                             ? 0
                             : resumeCheckpoint(options.resumeFrom, m, optimizer, rng, optionsJson, metadata, log);
  // a distributed run: every process computes its share of each batch, the gradients are summed; rank 0
  // alone writes (checkpoints, snapshots, the log through onEpoch)
  std::unique_ptr<ProcessGroup> group;
  if (options.distributed.worldSize > 1) {
    group = std::make_unique<ProcessGroup>(options.distributed);
    requireAgreement(*group, {{"examples", static_cast<double>(examples.size())},
                              {"epochs done (the checkpoint resumed)", static_cast<double>(firstEpoch)},
                              {"batch", static_cast<double>(options.batch)},
                              {"epochs", static_cast<double>(options.epochs)},
                              {"parameters", static_cast<double>(parameterCount())}});
  }
  const bool writer = !group || group->rank() == 0;
  const auto finished = [&](int epochs) { return finishedMetadata(metadata, epochs, log, options.seed); };
  if (options.onStart) options.onStart(firstEpoch);
  auto lastCheckpoint = std::chrono::steady_clock::now();
  for (int epoch = firstEpoch; epoch < options.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    const double lr = cosineRate(options, epoch);
    for (auto& g : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(g.options()).lr(lr);
    double epochLoss = runEpoch(m, optimizer, rng, examples, options, processors, group.get(), epoch, progress);
    // a distributed run: the epoch's loss and whether any process was asked to stop, from all of them
    bool stop = progress.cancelled();
    if (group) {
      std::vector<double> totals{epochLoss, stop ? 1.0 : 0.0};
      group->sum(totals);
      epochLoss = totals[0];
      stop = totals[1] > 0;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log.push_back({epoch, epochLoss / static_cast<double>(examples.size()), lr, seconds});
    if (options.onEpoch && writer) options.onEpoch(log);
    if (writer && !options.snapshotStem.empty() &&
        std::find(options.snapshotEpochs.begin(), options.snapshotEpochs.end(), epoch + 1) !=
            options.snapshotEpochs.end()) {
      m.metadata = finished(epoch + 1);
      save(options.snapshotStem + ".epoch" + std::to_string(epoch + 1) + ".pt");
    }
    const bool due = options.checkpointMinutes >= 0 &&
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - lastCheckpoint).count() >=
                         60 * options.checkpointMinutes;
    if (stop || due || (options.checkpointEvery > 0 && (epoch + 1) % options.checkpointEvery == 0) ||
        epoch + 1 == options.epochs) {
      if (writer && !options.checkpointPath.empty()) {
        writeCheckpoint(options.checkpointPath, m, optimizer, rng, optionsJson, metadata, epoch + 1, log);
      }
      lastCheckpoint = std::chrono::steady_clock::now();
    }
    if (stop) throw Cancelled();
  }
  m.metadata = finished(options.epochs);
  return log;
}

}  // namespace poise::ml
