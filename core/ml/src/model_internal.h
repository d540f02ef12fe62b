#pragma once
// The diffusion model's internals, shared by its translation units: the networks (the modules here, their
// helpers in networks.cpp), DiffusionModel::Impl, and the model file's helpers (model_file.cpp). Training is in
// training.cpp, sampling in sampling.cpp, the facade in diffusion_model.cpp. Includes <torch/torch.h>: only the
// model's own sources include this header.
#include <torch/torch.h>

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cpu_kernels.h"
#include "guidance_geometry.h"
#include "poise/base/random.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/observation.h"
#include "poise/ml/pose_representation.h"

namespace poise::ml {
namespace internal {

using torch::Tensor;
namespace nn = torch::nn;
namespace F = torch::nn::functional;

// x (9-D, normalised world position) -> pose in metres
inline Pose toPose(const Vector9d& x, double scale) { return fromVector9(inMetres(x, scale)); }

/// OpenBLAS at one thread and large blocks kept in the heap (networks.cpp says why); once per process
void limitBlasThreads();

// Sampling's copy of the layers' weight matrices, each transposed and contiguous ([in, out]), keyed by
// its module: the layout the CPU kernels stream (cpu_kernels.h), and on other devices, or for more rows,
// what OpenBLAS multiplies fastest (far faster than the module's transposed view). Built once per sample
// call; training uses the modules as they are.
struct PackedWeights {
  std::map<const nn::Module*, Tensor> matrix;
  const Tensor* find(const nn::Module* m) const {
    const auto it = matrix.find(m);
    return it == matrix.end() ? nullptr : &it->second;
  }
};

Tensor mishAct(const Tensor& x);
bool onCpuKernels(const Tensor& x);
Tensor affine(const Tensor& x, const Tensor& wt, const Tensor& bias);
Tensor linear(nn::Linear& l, const Tensor& x, const PackedWeights* packed);
Tensor conv1d(const nn::Conv1d& conv, const Tensor& x, std::int64_t stride, std::int64_t padding,
              const PackedWeights* packed);
Tensor timeEmbedding(const Tensor& t, int dim);

// PointNet: narrow shared per-point layers, max-pool, wide layers after pooling
struct EncoderImpl : nn::Module {
  nn::Linear l1{nullptr}, l2{nullptr}, p1{nullptr}, p2{nullptr};
  int channels;
  EncoderImpl(int latent, int inputChannels) : channels(inputChannels) {
    l1 = register_module("l1", nn::Linear(channels, 64));
    l2 = register_module("l2", nn::Linear(64, 128));
    p1 = register_module("p1", nn::Linear(128, 512));
    p2 = register_module("p2", nn::Linear(512, latent));
  }
  Tensor forward(const Tensor& points, const PackedWeights* packed = nullptr) {  // [B, P, channels]
    const auto B = points.size(0), P = points.size(1);
    // one 2-D GEMM per layer over all points (faster than batched 3-D matmuls on the CPU)
    const auto h1 = linear(l1, points.reshape({B * P, channels}), packed).relu_();
    // max over the points of relu(z + b) = relu(max z + b): l2's bias and ReLU after the pooling, on B rows
    // instead of B·P (the bias copy into the [B·P, 128] product had been a third of the layer's time)
    const Tensor* w2 = packed ? packed->find(l2.get()) : nullptr;
    Tensor h;
    if (w2 && onCpuKernels(h1) && P > 0 && w2->size(1) % 64 == 0 && h1.size(1) == w2->size(0)) {
      // sampling on the CPU: the product and its pooling fused
      const auto h1c = h1.contiguous();
      h = torch::empty({B, w2->size(1)}, h1.options());
      maxPooledGemm(h1c.data_ptr<float>(), B, P, h1.size(1), w2->data_ptr<float>(), w2->size(1), h.data_ptr<float>());
    } else {
      h = (w2 ? torch::mm(h1, *w2) : torch::mm(h1, l2->weight.t())).reshape({B, P, -1}).amax(1);
    }
    h = (h + l2->bias).relu_();
    return linear(p2, torch::relu(linear(p1, h, packed)), packed);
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
  Tensor forward(const Tensor& x, const Tensor& cond, const PackedWeights* packed = nullptr) {
    const auto ss = linear(film, cond, packed);  // [B, 2C]
    if (packed && onCpuKernels(x)) {             // sampling on the CPU: norm, Mish and FiLM in one pass
      const auto s = ss.contiguous();
      auto h = groupNormMish(g1, conv1d(c1, x, 1, 1, packed), s.slice(1, 0, out), s.slice(1, out, 2 * out));
      h = groupNormMish(g2, conv1d(c2, h, 1, 1, packed), {}, {});
      return h.add_(conv1d(skip, x, 1, 0, packed));
    }
    auto h = mishAct(g1(conv1d(c1, x, 1, 1, packed)));
    const auto film2 = ss.unsqueeze(2);  // [B, 2C, 1]
    h = h * (1 + film2.slice(1, 0, out)) + film2.slice(1, out, 2 * out);
    h = mishAct(g2(conv1d(c2, h, 1, 1, packed)));
    return h + conv1d(skip, x, 1, 0, packed);
  }
  // Mish(GroupNorm(x)) [· (1 + scale) + shift] by the CPU kernel
  static Tensor groupNormMish(const nn::GroupNorm& norm, const Tensor& x, const Tensor& scale, const Tensor& shift) {
    const auto xc = x.contiguous();
    auto y = torch::empty_like(xc);
    const auto sc = scale.defined() ? scale.contiguous() : scale, sh = shift.defined() ? shift.contiguous() : shift;
    poise::ml::groupNormMish(xc.data_ptr<float>(), xc.size(0), xc.size(1), xc.size(2), norm->options.num_groups(),
                             norm->weight.data_ptr<float>(), norm->bias.data_ptr<float>(), norm->options.eps(),
                             sc.defined() ? sc.data_ptr<float>() : nullptr,
                             sh.defined() ? sh.data_ptr<float>() : nullptr, y.data_ptr<float>());
    return y;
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
    up = register_module(
        "up", nn::ConvTranspose1d(nn::ConvTranspose1dOptions(2 * channels, channels, 4).stride(2).padding(1)));
    u1 = register_module("u1", ResBlock(2 * channels, channels, cond));
    outConv = register_module("out", nn::Conv1d(nn::Conv1dOptions(channels, 1, 1)));
  }
  Tensor forward(const Tensor& x9, const Tensor& cond, const PackedWeights* packed = nullptr) {
    const auto x = x9.unsqueeze(1);                                                // [B, 1, 9]
    const auto h1 = d1(x, cond, packed);                                           // [B, C, 9]
    auto h = mid(d2(conv1d(down, h1, 2, 1, packed), cond, packed), cond, packed);  // [B, 2C, 5]
    h = up(h).slice(2, 0, 9);                                                      // [B, C, 9]
    h = u1(torch::cat({h, h1}, 1), cond, packed);                                  // [B, C, 9]
    return conv1d(outConv, h, 1, 0, packed).squeeze(1) + x9;                       // predict x0 as a correction of x_t
  }
};
TORCH_MODULE(UNet);

struct MlpDenoiserImpl : nn::Module {
  nn::Linear in{nullptr}, out{nullptr};
  std::vector<nn::Linear> blocks;
  MlpDenoiserImpl(int width, int cond) {
    in = register_module("input", nn::Linear(9 + cond, width));  // not "in": a TorchScript keyword
    for (int i = 0; i < 6; ++i) blocks.push_back(register_module("b" + std::to_string(i), nn::Linear(width, width)));
    out = register_module("out", nn::Linear(width, 9));
  }
  Tensor forward(const Tensor& x9, const Tensor& cond, const PackedWeights* packed = nullptr) {
    auto h = mishAct(linear(in, torch::cat({x9, cond}, 1), packed));
    for (std::size_t i = 0; i < blocks.size(); i += 2) {
      h = h + linear(blocks[i + 1], mishAct(linear(blocks[i], h, packed)), packed);
    }
    return linear(out, mishAct(h), packed) + x9;
  }
};
TORCH_MODULE(MlpDenoiser);

// xyz, the scene/object one-hot and, for a robustness-feature model, the robustness (docs/model.md + beyond)
inline int encoderChannels(const ModelConfig& c) { return c.robustnessFeatureCap > 0 ? 6 : 5; }

struct NetImpl : nn::Module {
  Encoder encoder{nullptr};
  nn::Linear cond1{nullptr}, cond2{nullptr};
  UNet unet{nullptr};
  MlpDenoiser mlp{nullptr};
  int timeDim;
  explicit NetImpl(const ModelConfig& c) : timeDim(c.timeEmbedding) {
    encoder = register_module("encoder", Encoder(c.latent, encoderChannels(c)));
    const int cond = 256;
    cond1 = register_module("cond1", nn::Linear(c.latent + c.timeEmbedding, cond));
    cond2 = register_module("cond2", nn::Linear(cond, cond));
    if (c.denoiser == "mlp")
      mlp = register_module("mlp", MlpDenoiser(c.width, cond));
    else
      unet = register_module("unet", UNet(std::max(8, c.width / 4), cond));
  }
  // x_t centred and normalised [B, 9], t [B] (float), points [B, P, 5] -> x̂0 [B, 9]
  Tensor forward(const Tensor& xt, const Tensor& t, const Tensor& points, const PackedWeights* packed = nullptr) {
    const auto latent = torch::cat({encoder(points, packed), timeEmbedding(t, timeDim)}, 1);
    const auto cond = linear(cond2, mishAct(linear(cond1, latent, packed)), packed);
    return unet ? unet(xt, cond, packed) : mlp(xt, cond, packed);
  }
  // every Linear's and Conv1d's weight matrix, transposed and contiguous (PackedWeights)
  PackedWeights packed() {
    PackedWeights p;
    for (const auto& m : modules(/*include_self=*/false)) {
      if (const auto* l = m->as<nn::Linear>()) p.matrix[m.get()] = l->weight.t().contiguous();
      if (const auto* c = m->as<nn::Conv1d>()) {
        p.matrix[m.get()] = c->weight.reshape({c->weight.size(0), -1}).t().contiguous();
      }
    }
    return p;
  }
};
TORCH_MODULE(Net);

// ---- the model file (model_file.cpp) ----

constexpr const char* kCheckpointFormat = "poise-training-checkpoint";
// checkpoints gained their weights checksum without a version change: one without it still resumes
constexpr int kCheckpointFormatVersion = 2;
nlohmann::json configJson(const ModelConfig& c);
void requireRange(const std::string& path, const char* field, double value, double lo, double hi);
ModelConfig configFrom(const nlohmann::json& j, const std::string& path);
std::string weightsChecksum(const Net& net);
std::vector<std::pair<std::string, std::vector<std::int64_t>>> tensorShapes(const Net& net);
std::string shapeText(const std::vector<std::int64_t>& s);
void loadWeights(Net& net, torch::serialize::InputArchive& archive, const std::string& path,
                 const std::string& checksum);
nlohmann::json readHeader(torch::serialize::InputArchive& archive, const std::string& path, const std::string& key,
                          const std::string& bytes);
nlohmann::json metadataJson(const ModelMetadata& md);
ModelMetadata metadataFrom(const nlohmann::json& md);

// the model's state: what training, sampling and the file format work on
struct ModelCore {
  ModelConfig config;
  ModelMetadata metadata;
  CosineSchedule schedule;
  Net net{nullptr};
  torch::Device device{torch::kCPU};

  explicit ModelCore(const ModelConfig& c) : config(c), schedule(c.timeSteps) {
    limitBlasThreads();
    if (c.denoiser != "unet" && c.denoiser != "mlp") {
      throw std::invalid_argument("denoiser must be \"unet\" or \"mlp\", got \"" + c.denoiser + "\"");
    }
    if (c.context != "knn" && c.context != "global") {
      throw std::invalid_argument("context must be \"knn\" or \"global\", got \"" + c.context + "\"");
    }
    torch::manual_seed(c.seed);
    net = Net(c);
  }

  ObservationOptions observationOptions() const {
    ObservationOptions oo;
    oo.k = config.k;
    oo.queryPoints = static_cast<std::size_t>(std::max(0, config.queryPoints));
    oo.global = config.context == "global";
    oo.maxContext = static_cast<std::size_t>(config.maxContext);
    oo.seed = config.seed;  // the same subsets in training and sampling
    return oo;
  }

  // the network input for one candidate: context + object points (centred), one-hot, subsampled to the
  // configured counts; also returns the centroid c̄ (world) used for the pose
  // `robustness`: per scene point (indexed by obs.contextIndices), read only by a robustness-feature model
  internal::Tensor pointsFor(const Observation& obs, Rng& rng, const std::vector<double>* robustness) const {
    const int ns = config.sceneNetworkPoints, no = config.objectNetworkPoints;
    const double cap = config.robustnessFeatureCap;
    auto t = torch::zeros({ns + no, internal::encoderChannels(config)}, torch::kFloat32);
    auto a = t.accessor<float, 2>();
    auto fill = [&](const std::vector<Eigen::Vector3d>& src, int offset, int count, int hot) {
      for (int i = 0; i < count; ++i) {
        const std::size_t j = src.empty() ? 0 : static_cast<std::size_t>(rng.below(src.size()));
        const auto& p = src.empty() ? Eigen::Vector3d::Zero().eval() : src[j];
        for (int k = 0; k < 3; ++k) a[offset + i][k] = static_cast<float>(p[k] / config.positionScale);
        a[offset + i][3 + hot] = 1.0f;
        if (cap > 0 && hot == 0 && !src.empty()) {
          const double r = (*robustness)[static_cast<std::size_t>(obs.contextIndices[j])];
          a[offset + i][5] = static_cast<float>(normalisedRobustness(r, cap));
        }
      }
    };
    fill(obs.context_C, 0, ns, 0);
    fill(obs.object_C, ns, no, 1);
    return t;
  }

  // a robustness-feature model needs one robustness value per scene point
  void requireRobustness(const std::vector<double>* robustness, std::size_t scenePoints, const char* where) const {
    if (config.robustnessFeatureCap > 0 && (!robustness || robustness->size() != scenePoints)) {
      std::ostringstream text;
      text << where << ": this model takes the scene's robustness as input (robustness_feature_cap "
           << config.robustnessFeatureCap << " N): one value per scene point is needed";
      throw std::invalid_argument(text.str());
    }
  }
};

}  // namespace internal

struct DiffusionModel::Impl : internal::ModelCore {
  using ModelCore::ModelCore;
};

}  // namespace poise::ml
