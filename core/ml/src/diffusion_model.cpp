// The diffusion model's networks, training, sampling and file format. The only translation unit of the
// model that includes <torch/torch.h> besides guidance.cpp.
#include "poise/ml/diffusion_model.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "poise/diagnostics.h"
#include "poise/file_io.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/observation.h"
#include "poise/random.h"
#include "poise/version.h"

namespace poise::ml {
namespace {

using torch::Tensor;
namespace nn = torch::nn;
namespace F = torch::nn::functional;

Tensor mishAct(const Tensor& x) { return x * torch::tanh(F::softplus(x)); }

// sinusoidal embedding of the (float) timestep: [B] -> [B, dim]
Tensor timeEmbedding(const Tensor& t, int dim) {
  const int half = dim / 2;
  const auto freqs = torch::exp(-std::log(10000.0) * torch::arange(half, torch::kFloat32) / half).to(t.device());
  const auto args = t.unsqueeze(1) * freqs.unsqueeze(0);
  return torch::cat({torch::sin(args), torch::cos(args)}, 1);
}

// PointNet: narrow shared per-point layers, max-pool, wide layers after pooling
struct EncoderImpl : nn::Module {
  nn::Linear l1{nullptr}, l2{nullptr}, p1{nullptr}, p2{nullptr};
  explicit EncoderImpl(int latent) {
    l1 = register_module("l1", nn::Linear(5, 64));
    l2 = register_module("l2", nn::Linear(64, 128));
    p1 = register_module("p1", nn::Linear(128, 512));
    p2 = register_module("p2", nn::Linear(512, latent));
  }
  Tensor forward(const Tensor& points) {  // [B, P, 5]
    auto h = torch::relu(l2(torch::relu(l1(points))));
    h = std::get<0>(h.max(1));
    return p2(torch::relu(p1(h)));
  }
};
TORCH_MODULE(Encoder);

// residual Conv1d → GroupNorm → Mish block with FiLM from the condition (Janner et al. 2022)
struct ResBlockImpl : nn::Module {
  nn::Conv1d c1{nullptr}, c2{nullptr}, skip{nullptr};
  nn::GroupNorm g1{nullptr}, g2{nullptr};
  nn::Linear film{nullptr};
  int out;
  ResBlockImpl(int in, int outChannels, int cond) : out(outChannels) {
    c1 = register_module("c1", nn::Conv1d(nn::Conv1dOptions(in, out, 3).padding(1)));
    c2 = register_module("c2", nn::Conv1d(nn::Conv1dOptions(out, out, 3).padding(1)));
    g1 = register_module("g1", nn::GroupNorm(8, out));
    g2 = register_module("g2", nn::GroupNorm(8, out));
    film = register_module("film", nn::Linear(cond, 2 * out));
    skip = register_module("skip", nn::Conv1d(nn::Conv1dOptions(in, out, 1)));
  }
  Tensor forward(const Tensor& x, const Tensor& cond) {
    auto h = mishAct(g1(c1(x)));
    const auto ss = film(cond).unsqueeze(2);  // [B, 2C, 1]
    h = h * (1 + ss.slice(1, 0, out)) + ss.slice(1, out, 2 * out);
    h = mishAct(g2(c2(h)));
    return h + skip(x);
  }
};
TORCH_MODULE(ResBlock);

// two-level 1-D U-Net over the pose as a signal of length 9
struct UNetImpl : nn::Module {
  ResBlock d1{nullptr}, d2{nullptr}, mid{nullptr}, u1{nullptr};
  nn::Conv1d down{nullptr}, outConv{nullptr};
  nn::ConvTranspose1d up{nullptr};
  UNetImpl(int channels, int cond) {
    d1 = register_module("d1", ResBlock(1, channels, cond));
    down = register_module("down", nn::Conv1d(nn::Conv1dOptions(channels, 2 * channels, 3).stride(2).padding(1)));
    d2 = register_module("d2", ResBlock(2 * channels, 2 * channels, cond));
    mid = register_module("mid", ResBlock(2 * channels, 2 * channels, cond));
    up = register_module("up", nn::ConvTranspose1d(nn::ConvTranspose1dOptions(2 * channels, channels, 4).stride(2).padding(1)));
    u1 = register_module("u1", ResBlock(2 * channels, channels, cond));
    outConv = register_module("out", nn::Conv1d(nn::Conv1dOptions(channels, 1, 1)));
  }
  Tensor forward(const Tensor& x9, const Tensor& cond) {
    const auto x = x9.unsqueeze(1);                      // [B, 1, 9]
    const auto h1 = d1(x, cond);                         // [B, C, 9]
    auto h = mid(d2(down(h1), cond), cond);              // [B, 2C, 5]
    h = up(h).slice(2, 0, 9);                            // [B, C, 9]
    h = u1(torch::cat({h, h1}, 1), cond);                // [B, C, 9]
    return outConv(h).squeeze(1) + x9;                   // predict x0 as a correction of x_t
  }
};
TORCH_MODULE(UNet);

struct MlpDenoiserImpl : nn::Module {
  nn::Linear in{nullptr}, out{nullptr};
  std::vector<nn::Linear> blocks;
  MlpDenoiserImpl(int width, int cond) {
    in = register_module("in", nn::Linear(9 + cond, width));
    for (int i = 0; i < 6; ++i) blocks.push_back(register_module("b" + std::to_string(i), nn::Linear(width, width)));
    out = register_module("out", nn::Linear(width, 9));
  }
  Tensor forward(const Tensor& x9, const Tensor& cond) {
    auto h = mishAct(in(torch::cat({x9, cond}, 1)));
    for (std::size_t i = 0; i < blocks.size(); i += 2) h = h + blocks[i + 1](mishAct(blocks[i](h)));
    return out(mishAct(h)) + x9;
  }
};
TORCH_MODULE(MlpDenoiser);

struct NetImpl : nn::Module {
  Encoder encoder{nullptr};
  nn::Linear cond1{nullptr}, cond2{nullptr};
  UNet unet{nullptr};
  MlpDenoiser mlp{nullptr};
  int timeDim;
  explicit NetImpl(const ModelConfig& c) : timeDim(c.timeEmbedding) {
    encoder = register_module("encoder", Encoder(c.latent));
    const int cond = 256;
    cond1 = register_module("cond1", nn::Linear(c.latent + c.timeEmbedding, cond));
    cond2 = register_module("cond2", nn::Linear(cond, cond));
    if (c.denoiser == "mlp") mlp = register_module("mlp", MlpDenoiser(c.width, cond));
    else unet = register_module("unet", UNet(std::max(8, c.width / 4), cond));
  }
  // x_t centred and normalised [B, 9], t [B] (float), points [B, P, 5] -> x̂0 [B, 9]
  Tensor forward(const Tensor& xt, const Tensor& t, const Tensor& points) {
    const auto cond = cond2(mishAct(cond1(torch::cat({encoder(points), timeEmbedding(t, timeDim)}, 1))));
    return unet ? unet(xt, cond) : mlp(xt, cond);
  }
};
TORCH_MODULE(Net);

nlohmann::json configJson(const ModelConfig& c) {
  return {{"denoiser", c.denoiser},      {"time_steps", c.timeSteps},     {"scene_network_points", c.sceneNetworkPoints},
          {"object_network_points", c.objectNetworkPoints}, {"k", c.k}, {"max_context", c.maxContext},
          {"latent", c.latent},          {"width", c.width},              {"time_embedding", c.timeEmbedding},
          {"position_scale", c.positionScale}, {"seed", c.seed}};
}

ModelConfig configFrom(const nlohmann::json& j) {
  ModelConfig c;
  c.denoiser = j.at("denoiser").get<std::string>();
  c.timeSteps = j.at("time_steps").get<int>();
  c.sceneNetworkPoints = j.at("scene_network_points").get<int>();
  c.objectNetworkPoints = j.at("object_network_points").get<int>();
  c.k = j.at("k").get<int>();
  c.maxContext = j.at("max_context").get<int>();
  c.latent = j.at("latent").get<int>();
  c.width = j.at("width").get<int>();
  c.timeEmbedding = j.at("time_embedding").get<int>();
  c.positionScale = j.at("position_scale").get<double>();
  c.seed = j.at("seed").get<std::uint64_t>();
  return c;
}

}  // namespace

struct DiffusionModel::Impl {
  ModelConfig config;
  ModelMetadata metadata;
  CosineSchedule schedule;
  Net net{nullptr};

  explicit Impl(const ModelConfig& c) : config(c), schedule(c.timeSteps) {
    if (c.denoiser != "unet" && c.denoiser != "mlp") {
      throw std::invalid_argument("denoiser must be \"unet\" or \"mlp\", got \"" + c.denoiser + "\"");
    }
    torch::manual_seed(c.seed);
    net = Net(c);
  }

  // the network input for one candidate: context + object points (centred), one-hot, subsampled to the
  // configured counts; also returns the centroid c̄ (world) used for the pose
  Tensor pointsFor(const Observation& obs, Rng& rng) const {
    const int ns = config.sceneNetworkPoints, no = config.objectNetworkPoints;
    auto t = torch::zeros({ns + no, 5}, torch::kFloat32);
    auto a = t.accessor<float, 2>();
    auto fill = [&](const std::vector<Eigen::Vector3d>& src, int offset, int count, int hot) {
      for (int i = 0; i < count; ++i) {
        const auto& p = src.empty() ? Eigen::Vector3d::Zero().eval()
                                    : src[static_cast<std::size_t>(rng.below(src.size()))];
        for (int k = 0; k < 3; ++k) a[offset + i][k] = static_cast<float>(p[k] / config.positionScale);
        a[offset + i][3 + hot] = 1.0f;
      }
    };
    fill(obs.context_C, 0, ns, 0);
    fill(obs.object_C, ns, no, 1);
    return t;
  }
};

DiffusionModel::DiffusionModel(const ModelConfig& config) : impl_(std::make_unique<Impl>(config)) {}
DiffusionModel::~DiffusionModel() = default;
DiffusionModel::DiffusionModel(DiffusionModel&&) noexcept = default;
DiffusionModel& DiffusionModel::operator=(DiffusionModel&&) noexcept = default;
const ModelConfig& DiffusionModel::config() const { return impl_->config; }
const ModelMetadata& DiffusionModel::metadata() const { return impl_->metadata; }

std::size_t DiffusionModel::parameterCount() const {
  std::size_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

namespace {

// x (9-D, normalised world position) -> pose in metres
Pose toPose(const Vector9d& x, double scale) {
  Vector9d m = x;
  m.head<3>() *= scale;
  return fromVector9(m);
}

Vector9d rowOf(const Tensor& t, long i) {
  Vector9d v;
  for (int k = 0; k < 9; ++k) v[k] = t[i][k].item<double>();
  return v;
}

}  // namespace

std::vector<EpochLog> DiffusionModel::train(const std::vector<TrainingExample>& examples, const TrainOptions& options,
                                            Progress& progress, ModelMetadata metadata) {
  if (examples.empty()) throw std::invalid_argument("train: no examples");
  Impl& m = *impl_;
  torch::set_num_threads(2);
  torch::manual_seed(options.seed);
  Rng rng(options.seed);
  // one observation processor (k-d tree) per distinct scene cloud; augmentation is applied by rotating
  // the centred observation, since the processing is translation-equivariant
  std::map<const void*, std::unique_ptr<ObservationProcessor>> processors;
  ObservationOptions oo;
  oo.k = m.config.k;
  oo.maxContext = static_cast<std::size_t>(m.config.maxContext);
  for (const auto& e : examples) {
    auto& p = processors[e.scenePoints];
    if (!p) p = std::make_unique<ObservationProcessor>(*e.scenePoints, *e.objectPoints, oo);
  }
  torch::optim::AdamW optimizer(m.net->parameters(),
                                torch::optim::AdamWOptions(options.learningRate).weight_decay(options.weightDecay));
  const double scale = m.config.positionScale;
  std::vector<EpochLog> log;
  const int T = m.config.timeSteps;
  const std::size_t n = examples.size();
  const int batches = static_cast<int>((n + static_cast<std::size_t>(options.batch) - 1) / static_cast<std::size_t>(options.batch));
  for (int epoch = 0; epoch < options.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    // cosine learning rate with linear warm-up
    const double lr = epoch < options.warmupEpochs
                          ? options.learningRate * (epoch + 1) / options.warmupEpochs
                          : options.learningRate * 0.5 *
                                (1 + std::cos(M_PI * (epoch - options.warmupEpochs) /
                                              std::max(1, options.epochs - options.warmupEpochs)));
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    double epochLoss = 0;
    for (int b = 0; b < batches; ++b) {
      const std::size_t begin = static_cast<std::size_t>(b) * static_cast<std::size_t>(options.batch);
      const std::size_t end = std::min(n, begin + static_cast<std::size_t>(options.batch));
      const long B = static_cast<long>(end - begin);
      auto xt = torch::zeros({B, 9}, torch::kFloat32), x0 = torch::zeros({B, 9}, torch::kFloat32);
      auto tt = torch::zeros({B}, torch::kFloat32);
      std::vector<Tensor> points;
      for (long i = 0; i < B; ++i) {
        const TrainingExample& e = examples[order[begin + static_cast<std::size_t>(i)]];
        // augmentation V: yaw about z and a translation (the scene moves with the pose)
        Pose V;
        if (options.augment) {
          V.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(rng.uniform(0, 2 * M_PI), Eigen::Vector3d::UnitZ()));
          V.position = {rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-0.5, 0.5)};
        }
        Vector9d clean = toVector9(V * e.X_WO);
        clean.head<3>() /= scale;
        const int t = 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(T)));
        const double ab = m.schedule.alphaBar(t);
        Vector9d noisy;
        for (int k = 0; k < 9; ++k) noisy[k] = std::sqrt(ab) * clean[k] + std::sqrt(1 - ab) * rng.normal();
        // observe in the nominal scene frame, then turn the centred result by V's rotation
        const Pose X_nominal = Pose::fromIsometry(V.isometry().inverse() * toPose(noisy, scale).isometry());
        Observation obs = processors[e.scenePoints]->observe(X_nominal);
        const Eigen::Matrix3d R = V.orientation.toRotationMatrix();
        for (auto& p : obs.context_C) p = R * p;
        for (auto& p : obs.object_C) p = R * p;
        const Eigen::Vector3d centroid = V * obs.centroid_W;
        Vector9d inCentred = noisy, outCentred = clean;
        inCentred.head<3>() -= centroid / scale;
        outCentred.head<3>() -= centroid / scale;
        for (int k = 0; k < 9; ++k) {
          xt[i][k] = static_cast<float>(inCentred[k]);
          x0[i][k] = static_cast<float>(outCentred[k]);
        }
        tt[i] = static_cast<float>(t);
        points.push_back(m.pointsFor(obs, rng));
      }
      optimizer.zero_grad();
      const auto pred = m.net->forward(xt, tt, torch::stack(points));
      const auto loss = F::mse_loss(pred, x0);
      loss.backward();
      optimizer.step();
      epochLoss += loss.item<double>() * static_cast<double>(B);
      progress.report((epoch + (b + 1.0) / batches) / options.epochs, "training");
      if (progress.cancelled()) throw Cancelled();
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log.push_back({epoch, epochLoss / static_cast<double>(n), lr, seconds});
  }
  metadata.epochs = options.epochs;
  metadata.finalLoss = log.back().loss;
  metadata.trainingSeed = options.seed;
  if (metadata.gitRevision.empty()) metadata.gitRevision = kGitRevision;
  m.metadata = metadata;
  return log;
}

std::vector<Pose> DiffusionModel::sample(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                                         const std::vector<Eigen::Vector3d>& objectNormals,
                                         const SampleOptions& options) const {
  const Impl& m = *impl_;
  torch::NoGradGuard noGrad;
  torch::set_num_threads(2);
  Rng rng(options.seed);
  ObservationOptions oo;
  oo.k = m.config.k;
  oo.maxContext = static_cast<std::size_t>(m.config.maxContext);
  oo.seed = options.seed;
  const ObservationProcessor processor(scene.points, objectPoints, oo);
  std::unique_ptr<GuidanceLoss> guidance;
  if (options.guidance > 0) {
    if (scene.robustness.size() != scene.points.size() || scene.normals.size() != scene.points.size()) {
      throw std::invalid_argument("guided sampling needs a normal and a robustness value per scene point");
    }
    guidance = std::make_unique<GuidanceLoss>(scene.points, scene.normals, scene.robustness, objectPoints,
                                              objectNormals, options.guidanceOptions);
  }
  const double scale = m.config.positionScale;
  const int K = options.count;
  std::vector<Vector9d> x(static_cast<std::size_t>(K));
  for (auto& v : x) {
    for (int k = 0; k < 9; ++k) v[k] = rng.normal();
  }
  const std::vector<int> steps = m.schedule.stridedSteps(options.steps);
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const int t = steps[s];
    const int prev = s + 1 < steps.size() ? steps[s + 1] : 0;
    auto xt = torch::zeros({K, 9}, torch::kFloat32);
    auto tt = torch::full({K}, static_cast<float>(t));
    std::vector<Tensor> points;
    std::vector<Eigen::Vector3d> centroids;
    for (int i = 0; i < K; ++i) {
      const Observation obs = processor.observe(toPose(x[static_cast<std::size_t>(i)], scale));
      Vector9d centred = x[static_cast<std::size_t>(i)];
      centred.head<3>() -= obs.centroid_W / scale;
      for (int k = 0; k < 9; ++k) xt[i][k] = static_cast<float>(centred[k]);
      points.push_back(m.pointsFor(obs, rng));
      centroids.push_back(obs.centroid_W);
    }
    Net net = m.net;  // the holder shares the module; sampling does not change it
    const auto pred = net->forward(xt, tt, torch::stack(points));
    const auto post = m.schedule.posterior(t, prev);
    const bool guide = guidance && s % static_cast<std::size_t>(std::max(1, options.guidanceEvery)) == 0;
    for (int i = 0; i < K; ++i) {
      Vector9d x0 = rowOf(pred, i);
      x0.head<3>() += centroids[static_cast<std::size_t>(i)] / scale;
      Vector9d next = post.coefX0 * x0 + post.coefXt * x[static_cast<std::size_t>(i)];
      if (guide) {
        Vector9d metric = next;
        metric.head<3>() *= scale;
        Vector9d g = guidance->evaluate(metric).gradient;
        g.head<3>() *= scale;  // d/d(normalised position)
        next -= options.guidance * g;
      }
      if (prev > 0) {
        const double sigma = std::sqrt(post.variance);
        for (int k = 0; k < 9; ++k) next[k] += sigma * rng.normal();
      }
      // back onto the rotation manifold after every step
      const Eigen::Matrix3d R = gramSchmidt(next.segment<3>(3), next.segment<3>(6));
      next.segment<3>(3) = R.col(0);
      next.segment<3>(6) = R.col(1);
      x[static_cast<std::size_t>(i)] = next;
    }
  }
  std::vector<Pose> poses;
  for (const auto& v : x) poses.push_back(toPose(v, scale));
  return poses;
}

void DiffusionModel::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  nlohmann::json header;
  header["format"] = "poise-diffusion-model";
  header["version"] = kModelFormatVersion;
  header["config"] = configJson(impl_->config);
  const auto& md = impl_->metadata;
  header["metadata"] = {{"dataset_manifest_hash", md.datasetManifestHash}, {"excluded_scene", md.excludedScene},
                        {"git_revision", md.gitRevision}, {"training_seed", md.trainingSeed},
                        {"epochs", md.epochs}, {"final_loss", md.finalLoss}};
  archive.write("poise_header", c10::IValue(header.dump()));
  impl_->net->save(archive);
  std::ostringstream bytes;
  archive.save_to(bytes);
  writeFileAtomically(path, bytes.str());
}

DiffusionModel DiffusionModel::load(const std::string& path) {
  const std::string bytes = readFile(path);
  torch::serialize::InputArchive archive;
  nlohmann::json header;
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
    c10::IValue value;
    if (!archive.try_read("poise_header", value) || !value.isString()) {
      throw InputError(path, "is not a Poise model file (no Poise header); train one with `poise --no-gui train`");
    }
    header = nlohmann::json::parse(value.toStringRef());
  } catch (const c10::Error&) {
    throw InputError(path, "is truncated or corrupted (not a readable model archive); re-train or copy it again");
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, "has a corrupted header; re-train or copy it again");
  }
  if (header.value("format", "") != "poise-diffusion-model") {
    throw InputError(path, "is not a Poise diffusion model (format \"" + header.value("format", "") + "\")");
  }
  if (header.value("version", 0) != kModelFormatVersion) {
    throw InputError(path, "has model format version " + std::to_string(header.value("version", 0)) +
                               "; this Poise reads version " + std::to_string(kModelFormatVersion));
  }
  ModelConfig config;
  try {
    config = configFrom(header.at("config"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("has an incomplete model configuration: ") + e.what());
  }
  DiffusionModel model(config);
  try {
    model.impl_->net->load(archive);
  } catch (const c10::Error&) {
    throw InputError(path, "weights do not match its configuration (a different network layout)");
  }
  const auto& md = header.value("metadata", nlohmann::json::object());
  ModelMetadata& out = model.impl_->metadata;
  out.datasetManifestHash = md.value("dataset_manifest_hash", "");
  out.excludedScene = md.value("excluded_scene", "");
  out.gitRevision = md.value("git_revision", "");
  out.trainingSeed = md.value("training_seed", std::uint64_t{0});
  out.epochs = md.value("epochs", 0);
  out.finalLoss = md.value("final_loss", 0.0);
  return model;
}

}  // namespace poise::ml
