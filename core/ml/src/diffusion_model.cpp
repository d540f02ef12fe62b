// The diffusion model's networks, training, sampling and file format. The only translation unit of the
// model that includes <torch/torch.h> besides guidance.cpp.
#include "poise/ml/diffusion_model.h"

#include <torch/torch.h>

#include <dlfcn.h>
#include <malloc.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>

#include "poise/diagnostics.h"
#include "poise/file_io.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/distributed.h"
#include "poise/ml/observation.h"
#include "parallel_for.h"
#include "cpu_kernels.h"
#include "poise/random.h"
#include "poise/version.h"

namespace poise::ml {
namespace {

using torch::Tensor;
namespace nn = torch::nn;
namespace F = torch::nn::functional;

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
    const Tensor summed = torch::from_blob(flat.data() + at, p.sizes(), torch::kFloat32).to(p.device(), p.scalar_type());
    if (p.grad().defined()) p.mutable_grad().copy_(summed);
    else p.mutable_grad() = summed.clone();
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

// OpenBLAS's own threads on top of torch's intra-op threads oversubscribe the two cores (measured: a
// sampling batch 1.3 s -> 0.5 s with OpenBLAS at one thread, docs/building.md)
// The per-point activations of a training batch (~8 MB tensors) are above glibc's default mmap threshold,
// so every step mapped fresh pages and faulted them in (measured: 17 % of a training step in the kernel);
// keeping such blocks in the heap lets the allocator reuse them.
void limitBlasThreads() {
  static const bool done = [] {
    using SetThreads = void (*)(int);
    if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    return true;
  }();
  (void)done;
}

Tensor mishAct(const Tensor& x) { return x * torch::tanh(F::softplus(x)); }

// Sampling's copy of the layers' weight matrices, each transposed and contiguous ([in, out]), keyed by
// its module: the layout the CPU kernels stream (cpu_kernels.h), and on other devices, or for more rows,
// what OpenBLAS multiplies fastest (5 rows: 256 → 256 32.5 → 7.4 µs against the module's transposed view).
// Built once per sample call (~1.45 M floats for the default U-Net); training uses the modules as they are.
struct PackedWeights {
  std::map<const nn::Module*, Tensor> matrix;
  const Tensor* find(const nn::Module* m) const {
    const auto it = matrix.find(m);
    return it == matrix.end() ? nullptr : &it->second;
  }
};

// whether x may go to the CPU kernels (raw float pointers, no autograd): sampling on the CPU
bool onCpuKernels(const Tensor& x) {
  return x.is_cpu() && x.scalar_type() == torch::kFloat32 && !x.requires_grad();
}

// x · wt + bias with a packed matrix: a few rows on the CPU by smallGemm, otherwise by torch
Tensor affine(const Tensor& x, const Tensor& wt, const Tensor& bias) {
  if (onCpuKernels(x) && x.dim() == 2 && x.size(0) <= kSmallGemmRows && x.size(1) == wt.size(0) &&
      wt.is_contiguous() && bias.is_contiguous() && bias.numel() == wt.size(1)) {
    const auto xc = x.contiguous();
    auto y = torch::empty({x.size(0), wt.size(1)}, x.options());
    smallGemm(xc.data_ptr<float>(), x.size(0), x.size(1), wt.data_ptr<float>(), bias.data_ptr<float>(), wt.size(1),
              y.data_ptr<float>());
    return y;
  }
  return torch::addmm(bias, x, wt);
}

Tensor linear(nn::Linear& l, const Tensor& x, const PackedWeights* packed) {
  if (const Tensor* w = packed ? packed->find(l.get()) : nullptr) return affine(x, *w, l->bias);
  return l->forward(x);
}

// A Conv1d as one matrix product over its im2col columns (the packed matrix when sampling, else the
// module's weight reshaped). The U-Net's signals are only 9 and 5 long, where oneDNN's convolution is
// mostly per-call set-up (14 calls per denoising step). Measured in interleaved runs of bench_ml: the
// sampling batch's network time 272–284 → 236–260 ms; a training epoch unchanged. Equal to the convolution
// up to float rounding (stride and padding as given; the U-Net's convolutions have no dilation or groups).
Tensor conv1d(const nn::Conv1d& conv, const Tensor& x, std::int64_t stride, std::int64_t padding,
              const PackedWeights* packed) {
  const Tensor& w = conv->weight;  // [O, C, k]
  const auto B = x.size(0), O = w.size(0), C = w.size(1), k = w.size(2);
  const Tensor* wt = packed ? packed->find(conv.get()) : nullptr;
  const auto Lout = (x.size(2) + 2 * padding - k) / stride + 1;
  if (wt && onCpuKernels(x) && B * Lout <= kSmallGemmRows) {
    const auto xc = x.contiguous();
    auto out = torch::empty({B, O, Lout}, x.options());
    conv1dRows(xc.data_ptr<float>(), B, C, x.size(2), k, stride, padding, wt->data_ptr<float>(),
               conv->bias.data_ptr<float>(), O, out.data_ptr<float>());
    return out;
  }
  const auto padded = padding > 0 ? F::pad(x, F::PadFuncOptions({padding, padding})) : x;
  const auto cols = padded.unfold(2, k, stride);  // [B, C, L, k]
  const auto L = cols.size(2);
  const auto a = cols.permute({0, 2, 1, 3}).reshape({B * L, C * k});
  const auto y = wt ? affine(a, *wt, conv->bias) : torch::addmm(conv->bias, a, w.reshape({O, C * k}).t());
  return y.reshape({B, L, O}).permute({0, 2, 1}).contiguous();
}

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
    if (packed && onCpuKernels(x)) {  // sampling on the CPU: norm, Mish and FiLM in one pass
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
                             sc.defined() ? sc.data_ptr<float>() : nullptr, sh.defined() ? sh.data_ptr<float>() : nullptr,
                             y.data_ptr<float>());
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
    up = register_module("up", nn::ConvTranspose1d(nn::ConvTranspose1dOptions(2 * channels, channels, 4).stride(2).padding(1)));
    u1 = register_module("u1", ResBlock(2 * channels, channels, cond));
    outConv = register_module("out", nn::Conv1d(nn::Conv1dOptions(channels, 1, 1)));
  }
  Tensor forward(const Tensor& x9, const Tensor& cond, const PackedWeights* packed = nullptr) {
    const auto x = x9.unsqueeze(1);                               // [B, 1, 9]
    const auto h1 = d1(x, cond, packed);                          // [B, C, 9]
    auto h = mid(d2(conv1d(down, h1, 2, 1, packed), cond, packed), cond, packed);  // [B, 2C, 5]
    h = up(h).slice(2, 0, 9);                                     // [B, C, 9]
    h = u1(torch::cat({h, h1}, 1), cond, packed);                 // [B, C, 9]
    return conv1d(outConv, h, 1, 0, packed).squeeze(1) + x9;      // predict x0 as a correction of x_t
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
int encoderChannels(const ModelConfig& c) { return c.robustnessFeatureCap > 0 ? 6 : 5; }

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
    if (c.denoiser == "mlp") mlp = register_module("mlp", MlpDenoiser(c.width, cond));
    else unet = register_module("unet", UNet(std::max(8, c.width / 4), cond));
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

nlohmann::json configJson(const ModelConfig& c) {
  nlohmann::json j = {{"denoiser", c.denoiser},      {"time_steps", c.timeSteps},     {"scene_network_points", c.sceneNetworkPoints},
          {"object_network_points", c.objectNetworkPoints}, {"context", c.context}, {"k", c.k},
          {"query_points", c.queryPoints}, {"max_context", c.maxContext},
          {"latent", c.latent},          {"width", c.width},              {"time_embedding", c.timeEmbedding},
          {"position_scale", c.positionScale}, {"seed", c.seed}};
  // only when used: files (and checkpoints) of the paper's input stay as they were
  if (c.robustnessFeatureCap > 0) j["robustness_feature_cap"] = c.robustnessFeatureCap;
  return j;
}

// a config field out of its range names the field: a damaged header must not build a giant network
void requireRange(const std::string& path, const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    std::ostringstream v;
    v.precision(17);
    v << value;
    std::ostringstream range;
    range << lo << " to " << hi;
    throw InputError(path, "/config/" + std::string(field) + ": " + v.str() + " is out of range (" + range.str() +
                               "); the header is damaged: re-train or copy the file again");
  }
}

ModelConfig configFrom(const nlohmann::json& j, const std::string& path) {
  ModelConfig c;
  try {
  c.denoiser = j.at("denoiser").get<std::string>();
  c.timeSteps = j.at("time_steps").get<int>();
  c.sceneNetworkPoints = j.at("scene_network_points").get<int>();
  c.objectNetworkPoints = j.at("object_network_points").get<int>();
  c.context = j.at("context").get<std::string>();
  c.k = j.at("k").get<int>();
  c.queryPoints = j.at("query_points").get<int>();
  c.maxContext = j.at("max_context").get<int>();
  c.latent = j.at("latent").get<int>();
  c.width = j.at("width").get<int>();
  c.timeEmbedding = j.at("time_embedding").get<int>();
  c.positionScale = j.at("position_scale").get<double>();
  c.seed = j.at("seed").get<std::uint64_t>();
  c.robustnessFeatureCap = j.value("robustness_feature_cap", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("has an incomplete model configuration: ") + e.what());
  }
  for (const auto& [field, value, allowed] :
       {std::tuple<const char*, std::string, const char*>{"denoiser", c.denoiser, "\"unet\" or \"mlp\""},
        {"context", c.context, "\"knn\" or \"global\""}}) {
    if (std::string(allowed).find("\"" + value + "\"") == std::string::npos) {
      throw InputError(path, "/config/" + std::string(field) + ": \"" + value + "\" is not " + allowed +
                                 "; the header is damaged: re-train or copy the file again");
    }
  }
  requireRange(path, "time_steps", c.timeSteps, 1, 10000);
  requireRange(path, "scene_network_points", c.sceneNetworkPoints, 1, 1 << 16);
  requireRange(path, "object_network_points", c.objectNetworkPoints, 1, 1 << 16);
  requireRange(path, "k", c.k, 1, 1024);
  requireRange(path, "query_points", c.queryPoints, 0, 1 << 16);  // 0 = every object point
  requireRange(path, "max_context", c.maxContext, 1, 1 << 16);
  requireRange(path, "latent", c.latent, 1, 4096);
  requireRange(path, "width", c.width, 1, 2048);
  requireRange(path, "time_embedding", c.timeEmbedding, 2, 1024);
  requireRange(path, "position_scale", c.positionScale, 1e-6, 1e4);
  requireRange(path, "robustness_feature_cap", c.robustnessFeatureCap, 0, 1e9);
  return c;
}

// FNV-1a 64 over the bytes of every parameter and buffer, in registration order: the weights' identity,
// stored in the header so that a flipped byte is found on loading
std::string weightsChecksum(const Net& net) {
  std::uint64_t h = 14695981039346656037ull;
  auto mix = [&h](const Tensor& t) {
    const Tensor c = t.detach().to(torch::kCPU).contiguous();
    const auto* p = static_cast<const unsigned char*>(c.data_ptr());
    const auto n = static_cast<std::size_t>(c.numel()) * c.element_size();
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  };
  for (const auto& p : net->named_parameters()) mix(p.value());
  for (const auto& b : net->named_buffers()) mix(b.value());
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

// every parameter's and buffer's name and shape: a loaded archive replaces tensors whatever their shape
std::vector<std::pair<std::string, std::vector<std::int64_t>>> tensorShapes(const Net& net) {
  std::vector<std::pair<std::string, std::vector<std::int64_t>>> shapes;
  for (const auto& p : net->named_parameters()) shapes.emplace_back(p.key(), p.value().sizes().vec());
  for (const auto& b : net->named_buffers()) shapes.emplace_back(b.key(), b.value().sizes().vec());
  return shapes;
}

std::string shapeText(const std::vector<std::int64_t>& s) {
  std::string t = "[";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "]";
}

// loads the weights into net and checks them against the header's configuration and checksum
void loadWeights(Net& net, torch::serialize::InputArchive& archive, const std::string& path, const std::string& checksum) {
  const auto expected = tensorShapes(net);
  try {
    net->load(archive);
  } catch (const std::exception&) {
    throw InputError(path, "weights do not match its configuration (a different network layout)");
  }
  const auto loaded = tensorShapes(net);
  for (std::size_t i = 0; i < expected.size() && i < loaded.size(); ++i) {
    if (expected[i] != loaded[i]) {
      throw InputError(path, "weights do not match its configuration: /config gives " + expected[i].first + " the shape " +
                                 shapeText(expected[i].second) + ", the file holds " + shapeText(loaded[i].second) +
                                 "; the header is damaged: re-train or copy the file again");
    }
  }
  if (checksum.empty()) return;
  const std::string actual = weightsChecksum(net);
  if (actual != checksum) {
    throw InputError(path, "weights are corrupted (checksum " + actual + ", the header says " + checksum +
                               "); re-train or copy the file again");
  }
}

}  // namespace

struct DiffusionModel::Impl {
  ModelConfig config;
  ModelMetadata metadata;
  CosineSchedule schedule;
  Net net{nullptr};
  torch::Device device{torch::kCPU};

  explicit Impl(const ModelConfig& c) : config(c), schedule(c.timeSteps) {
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
  Tensor pointsFor(const Observation& obs, Rng& rng, const std::vector<double>* robustness) const {
    const int ns = config.sceneNetworkPoints, no = config.objectNetworkPoints;
    const double cap = config.robustnessFeatureCap;
    auto t = torch::zeros({ns + no, encoderChannels(config)}, torch::kFloat32);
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


}  // namespace

namespace {

double cosineRate(const TrainOptions& o, int epoch) {
  if (epoch < o.warmupEpochs) return o.learningRate * (epoch + 1) / o.warmupEpochs;
  return o.learningRate * 0.5 *
         (1 + std::cos(M_PI * (epoch - o.warmupEpochs) / std::max(1, o.epochs - o.warmupEpochs)));
}

nlohmann::json trainOptionsJson(const TrainOptions& o) {
  return {{"epochs", o.epochs},           {"batch", o.batch},   {"learning_rate", o.learningRate},
          {"weight_decay", o.weightDecay}, {"warmup_epochs", o.warmupEpochs}, {"augment", o.augment},
          {"seed", o.seed}, {"min_snr_gamma", o.minSnrGamma}};
}

constexpr const char* kCheckpointFormat = "poise-training-checkpoint";
// checkpoints gained their weights checksum without a version change: one without it still resumes
constexpr int kCheckpointFormatVersion = 2;

nlohmann::json readHeader(torch::serialize::InputArchive& archive, const std::string& path, const std::string& key,
                          const std::string& bytes) {
  try {
    std::istringstream in(bytes);
    archive.load_from(in);
    c10::IValue value;
    if (!archive.try_read(key, value) || !value.isString()) {
      throw InputError(path, key == "poise_header"
                                 ? "is not a Poise model file (no Poise header); train one with `poise --no-gui train`"
                                 : "is not a Poise training checkpoint (no checkpoint header)");
    }
    return nlohmann::json::parse(value.toStringRef());
  } catch (const c10::Error&) {
    throw InputError(path, "is truncated or corrupted (not a readable model archive); re-train or copy it again");
  } catch (const nlohmann::json::exception&) {
    throw InputError(path, "has a corrupted header; re-train or copy it again");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {  // TorchScript's reader reports some damage as other errors
    throw InputError(path, "is truncated or corrupted (not a readable model archive); re-train or copy it again");
  }
}

nlohmann::json metadataJson(const ModelMetadata& md) {
  return {{"dataset_manifest_hash", md.datasetManifestHash}, {"excluded_scene", md.excludedScene},
          {"git_revision", md.gitRevision}, {"training_seed", md.trainingSeed},
          {"epochs", md.epochs}, {"final_loss", md.finalLoss}};
}

ModelMetadata metadataFrom(const nlohmann::json& md) {
  ModelMetadata out;
  out.datasetManifestHash = md.value("dataset_manifest_hash", "");
  out.excludedScene = md.value("excluded_scene", "");
  out.gitRevision = md.value("git_revision", "");
  out.trainingSeed = md.value("training_seed", std::uint64_t{0});
  out.epochs = md.value("epochs", 0);
  out.finalLoss = md.value("final_loss", 0.0);
  return out;
}

}  // namespace

void DiffusionModel::setDevice(const std::string& device) {
  if (device == "cpu") {
    impl_->device = torch::Device(torch::kCPU);
  } else if (device == "cuda") {
    if (!torch::cuda::is_available()) {
      throw std::invalid_argument("device \"cuda\" is not available: this Poise's LibTorch has no CUDA support or "
                                  "no GPU is visible; use --device cpu");
    }
    impl_->device = torch::Device(torch::kCUDA);
  } else {
    throw std::invalid_argument("unknown device \"" + device + "\"; expected cpu or cuda");
  }
  impl_->net->to(impl_->device);
}

std::string DiffusionModel::device() const { return impl_->device.is_cuda() ? "cuda" : "cpu"; }
bool DiffusionModel::cudaAvailable() { return torch::cuda::is_available(); }

std::vector<EpochLog> DiffusionModel::train(const std::vector<TrainingExample>& examples, const TrainOptions& options,
                                            Progress& progress, ModelMetadata metadata) {
  if (examples.empty()) throw std::invalid_argument("train: no examples");
  Impl& m = *impl_;
  torch::set_num_threads(std::max(1, options.threads));
  torch::manual_seed(options.seed);
  Rng rng(options.seed);
  // one observation processor (k-d tree) per distinct scene cloud; augmentation is applied by rotating
  // the centred observation, since the processing is translation-equivariant
  std::map<const void*, std::unique_ptr<ObservationProcessor>> processors;
  for (const auto& e : examples) {
    auto& p = processors[e.scenePoints];
    if (!p) p = std::make_unique<ObservationProcessor>(*e.scenePoints, *e.objectPoints, m.observationOptions());
    m.requireRobustness(e.sceneRobustness, e.scenePoints->size(), "training");
  }
  torch::optim::AdamW optimizer(m.net->parameters(),
                                torch::optim::AdamWOptions(options.learningRate).weight_decay(options.weightDecay));
  std::vector<EpochLog> log;
  int firstEpoch = 0;
  const nlohmann::json optionsJson = trainOptionsJson(options);
  if (!options.resumeFrom.empty()) {
    const std::string& path = options.resumeFrom;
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
        throw InputError(path, "was trained with " + key + " = " + header.at("options").value(key, nlohmann::json()).dump() +
                                   ", this run asks for " + value.dump() + "; resume with the same training options");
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
    firstEpoch = header.at("epochs_done").get<int>();
    for (const auto& row : header.at("log")) {
      log.push_back({row.at(0).get<int>(), row.at(1).get<double>(), row.at(2).get<double>(), row.at(3).get<double>()});
    }
  }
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
  auto writeCheckpoint = [&](int epochsDone) {
    if (options.checkpointPath.empty() || !writer) return;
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
    writeFileAtomically(options.checkpointPath, bytes.str());
  };

  // the metadata of the model after `epochs` epochs
  const auto finished = [&](int epochs) {
    ModelMetadata md = metadata;
    md.epochs = epochs;
    md.finalLoss = log.empty() ? 0.0 : log.back().loss;
    md.trainingSeed = options.seed;
    if (md.gitRevision.empty()) md.gitRevision = kGitRevision;
    return md;
  };

  const double scale = m.config.positionScale;
  const int T = m.config.timeSteps;
  const std::size_t n = examples.size();
  const std::size_t batch = static_cast<std::size_t>(std::max(1, options.batch));
  const int batches = static_cast<int>((n + batch - 1) / batch);
  if (options.onStart) options.onStart(firstEpoch);
  auto lastCheckpoint = std::chrono::steady_clock::now();
  for (int epoch = firstEpoch; epoch < options.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    const double lr = cosineRate(options, epoch);
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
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
      const std::size_t begin = begin0 + static_cast<std::size_t>(lo);
      const long B = hi - lo;
      optimizer.zero_grad();
      if (B == 0) {  // more processes than examples in this batch: this one adds no gradient, but steps
        sumGradients(*group, m.net->parameters());
        optimizer.step();
        progress.report((epoch + (b + 1.0) / batches) / options.epochs, "training");
        continue;
      }
      auto xt = torch::zeros({B, 9}, torch::kFloat32), x0 = torch::zeros({B, 9}, torch::kFloat32);
      auto tt = torch::zeros({B}, torch::kFloat32), wt = torch::ones({B}, torch::kFloat32);
      std::vector<Tensor> points(static_cast<std::size_t>(B));
      auto xa = xt.accessor<float, 2>(), x0a = x0.accessor<float, 2>();
      auto ta = tt.accessor<float, 1>(), wa = wt.accessor<float, 1>();
      parallelFor(B, options.threads, [&](long i) {
        Rng er(seeds[static_cast<std::size_t>(lo + i)]);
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
      const auto pred = m.net->forward(xt.to(m.device), tt.to(m.device), torch::stack(points).to(m.device));
      if (!group) {
        const auto loss = options.minSnrGamma > 0
                              ? ((pred - x0.to(m.device)).pow(2).mean(1) * wt.to(m.device)).mean()
                              : F::mse_loss(pred, x0.to(m.device));
        loss.backward();
        optimizer.step();
        epochLoss += loss.item<double>() * static_cast<double>(B);
      } else {
        // this part's share of the batch mean; summed over the processes it is the one-process loss
        const auto perExample = (pred - x0.to(m.device)).pow(2).mean(1) * wt.to(m.device);
        const auto share = perExample.sum() / static_cast<double>(global);
        share.backward();
        sumGradients(*group, m.net->parameters());
        optimizer.step();
        epochLoss += share.item<double>() * static_cast<double>(global);
      }
      progress.report((epoch + (b + 1.0) / batches) / options.epochs, "training");
    }
    // a distributed run: the epoch's loss and whether any process was asked to stop, from all of them
    bool stop = progress.cancelled();
    if (group) {
      std::vector<double> totals{epochLoss, stop ? 1.0 : 0.0};
      group->sum(totals);
      epochLoss = totals[0];
      stop = totals[1] > 0;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log.push_back({epoch, epochLoss / static_cast<double>(n), lr, seconds});
    if (options.onEpoch && writer) options.onEpoch(log);
    if (writer && !options.snapshotStem.empty() &&
        std::find(options.snapshotEpochs.begin(), options.snapshotEpochs.end(), epoch + 1) != options.snapshotEpochs.end()) {
      m.metadata = finished(epoch + 1);
      save(options.snapshotStem + ".epoch" + std::to_string(epoch + 1) + ".pt");
    }
    const bool due = options.checkpointMinutes >= 0 &&
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - lastCheckpoint).count() >=
                         60 * options.checkpointMinutes;
    if (stop || due || (options.checkpointEvery > 0 && (epoch + 1) % options.checkpointEvery == 0) ||
        epoch + 1 == options.epochs) {
      writeCheckpoint(epoch + 1);
      lastCheckpoint = std::chrono::steady_clock::now();
    }
    if (stop) throw Cancelled();
  }
  m.metadata = finished(options.epochs);
  return log;
}

std::vector<Pose> DiffusionModel::sample(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                                         const std::vector<Eigen::Vector3d>& objectNormals,
                                         const SampleOptions& options, SampleTrace* trace,
                                         SampleTiming* timing) const {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  const auto t0 = Clock::now();
  SampleTiming time;
  const Impl& m = *impl_;
  torch::NoGradGuard noGrad;
  torch::set_num_threads(std::max(1, options.threads));
  Rng rng(options.seed);
  // the observation's seeded choices (query points, context cap) belong to the model: the same as in
  // training, whatever the sampling seed (a different subset shifts the centroid the network was trained on)
  const ObservationProcessor processor(scene.points, objectPoints, m.observationOptions());
  m.requireRobustness(&scene.robustness, scene.points.size(), "sampling");
  std::unique_ptr<GuidanceLoss> guidance;
  if (options.guidance > 0) {
    if (scene.robustness.size() != scene.points.size() || scene.normals.size() != scene.points.size()) {
      throw std::invalid_argument("guided sampling needs a normal and a robustness value per scene point");
    }
    guidance = std::make_unique<GuidanceLoss>(scene.points, scene.normals, scene.robustness, objectPoints,
                                              objectNormals, options.guidanceOptions, scene.bodies);
  }
  const double scale = m.config.positionScale;
  const long K = options.count;
  std::vector<Vector9d> x(static_cast<std::size_t>(K));
  for (auto& v : x) {
    for (int k = 0; k < 9; ++k) v[k] = rng.normal();
  }
  auto metric = [scale](Vector9d v) {
    v.head<3>() *= scale;
    return v;
  };
  if (trace) {
    *trace = SampleTrace{};
    for (const auto& v : x) trace->start.push_back(metric(v));
  }
  const std::vector<int> steps = m.schedule.stridedSteps(options.steps);
  PackedWeights packed;  // built at the first step, on the network's device
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const int t = steps[s];
    const int prev = s + 1 < steps.size() ? steps[s + 1] : 0;
    auto tObs = Clock::now();
    auto xt = torch::zeros({K, 9}, torch::kFloat32);
    auto xa = xt.accessor<float, 2>();
    std::vector<Tensor> points(static_cast<std::size_t>(K));
    std::vector<Eigen::Vector3d> centroids(static_cast<std::size_t>(K));
    std::vector<std::uint64_t> seeds(static_cast<std::size_t>(K));
    for (auto& sd : seeds) sd = rng.next();
    parallelFor(K, options.threads, [&](long i) {
      const auto iu = static_cast<std::size_t>(i);
      Rng cr(seeds[iu]);
      const Observation obs = processor.observe(toPose(x[iu], scale));
      Vector9d centred = x[iu];
      centred.head<3>() -= obs.centroid_W / scale;
      for (int k = 0; k < 9; ++k) xa[i][k] = static_cast<float>(centred[k]);
      points[iu] = m.pointsFor(obs, cr, &scene.robustness);
      centroids[iu] = obs.centroid_W;
    });
    time.observation += since(tObs);
    const auto tNet = Clock::now();
    Net net = m.net;  // the holder shares the module; sampling does not change it
    if (s == 0 && options.cpuKernels) packed = net->packed();
    const PackedWeights* kernels = options.cpuKernels ? &packed : nullptr;  // none: every layer on its module
    Tensor pred;
    {
      c10::InferenceMode inference;  // no autograd bookkeeping at all for the network
      const auto xIn = xt.to(m.device), tIn = torch::full({K}, static_cast<float>(t)).to(m.device);
      const auto pIn = torch::stack(points).to(m.device);
      const int threads = std::max(1, options.threads);
      if (m.device.is_cpu() && threads > 1 && K > 1) {
        // on the CPU one forward pass keeps one core busy (OpenBLAS at one thread, small operators):
        // the candidates are split between the threads, a pass each
        pred = torch::empty({K, 9}, torch::kFloat32);
        at::parallel_for(0, K, (K + threads - 1) / threads, [&](std::int64_t begin, std::int64_t end) {
          c10::InferenceMode worker;  // thread-local: the worker's own
          pred.slice(0, begin, end)
              .copy_(net->forward(xIn.slice(0, begin, end), tIn.slice(0, begin, end), pIn.slice(0, begin, end), kernels));
        });
      } else {
        pred = net->forward(xIn, tIn, pIn, kernels);
      }
      pred = pred.to(torch::kCPU, torch::kFloat64).contiguous();
    }
    const auto pa = pred.accessor<double, 2>();
    time.network += since(tNet);
    const auto post = options.eta == 1 ? m.schedule.posterior(t, prev) : m.schedule.ddimPosterior(t, prev, options.eta);
    // every n-th step: from the first (the paper's), or on the estimate from the last, whose estimate is the output
    const std::size_t every = static_cast<std::size_t>(std::max(1, options.guidanceEvery));
    const bool guide = guidance && (options.guideCleanEstimate ? (steps.size() - 1 - s) % every : s % every) == 0;
    std::vector<Vector9d> x0(static_cast<std::size_t>(K)), next(static_cast<std::size_t>(K));
    std::vector<double> denoiseMoves(static_cast<std::size_t>(K)), guidanceMoves(static_cast<std::size_t>(K), 0.0);
    std::vector<Vector9d> guidanceChange(static_cast<std::size_t>(K), Vector9d::Zero());
    for (long i = 0; i < K; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      for (int k = 0; k < 9; ++k) x0[iu][k] = pa[i][k];
      x0[iu].head<3>() += centroids[iu] / scale;
    }
    std::vector<GuidanceLoss::Value> values;
    // `steps` guidance steps on `target` (normalised units); records how far they move the sample, the
    // target's move scaled by `weight` (the posterior's coefficient of x̂0 when the target is the estimate)
    const auto guideSteps = [&](std::vector<Vector9d>& target, int steps, double weight) {
      const auto tGuide = Clock::now();
      const std::vector<Vector9d> before = target;
      for (int k = 0; k < steps; ++k) {
        std::vector<Vector9d> at;
        for (const auto& v : target) at.push_back(metric(v));
        values = guidance->evaluate(at, options.threads);
        for (std::size_t i = 0; i < target.size(); ++i) {
          Vector9d g = values[i].gradient;
          g.head<3>() *= scale;  // d/d(normalised position)
          target[i] -= options.guidance * g;
        }
      }
      if (options.guideCleanEstimate && options.guidanceOptions.contactStep > 0) {
        for (auto& v : target) v.head<3>() += guidance->contactMove(metric(v)) / scale;
      }
      for (std::size_t i = 0; i < target.size(); ++i) {
        guidanceChange[i] = weight * (target[i] - before[i]);
        guidanceChange[i].head<3>() *= scale;
        guidanceMoves[i] = guidanceChange[i].head<3>().norm();
      }
      time.guidance += since(tGuide);
    };
    if (guide && options.guideCleanEstimate) guideSteps(x0, std::max(1, options.guidanceIterations), post.coefX0);
    for (long i = 0; i < K; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      next[iu] = post.coefX0 * x0[iu] + post.coefXt * x[iu];
      denoiseMoves[iu] = (next[iu] - x[iu]).head<3>().norm() * scale;  // with the guided x̂0, if so guided
    }
    if (guide && !options.guideCleanEstimate) guideSteps(next, 1, 1.0);
    for (long i = 0; i < K; ++i) {
      auto& v = next[static_cast<std::size_t>(i)];
      if (prev > 0) {
        const double sigma = std::sqrt(post.variance);
        for (int k = 0; k < 9; ++k) v[k] += sigma * rng.normal();
      }
      // back onto the rotation manifold after every step
      const Eigen::Matrix3d R = gramSchmidt(v.segment<3>(3), v.segment<3>(6));
      v.segment<3>(3) = R.col(0);
      v.segment<3>(6) = R.col(1);
    }
    x = std::move(next);
    if (trace) {
      trace->timesteps.push_back(t);
      trace->guided.push_back(guide ? 1 : 0);
      std::vector<Vector9d> poses;
      std::vector<double> J;
      std::vector<Vector9d> grads;
      for (long i = 0; i < K; ++i) {
        poses.push_back(metric(x[static_cast<std::size_t>(i)]));
        J.push_back(guide ? values[static_cast<std::size_t>(i)].J : std::nan(""));
        grads.push_back(guide ? values[static_cast<std::size_t>(i)].gradient : Vector9d::Zero());
      }
      trace->poses.push_back(std::move(poses));
      trace->J.push_back(std::move(J));
      trace->gradients.push_back(std::move(grads));
      trace->denoiseMoves.push_back(denoiseMoves);
      trace->guidanceMoves.push_back(guidanceMoves);
      trace->guidanceSteps.push_back(guidanceChange);
      trace->noiseSigma.push_back(prev > 0 ? std::sqrt(post.variance) * scale : 0.0);
    }
  }
  std::vector<Pose> poses;
  for (const auto& v : x) poses.push_back(toPose(v, scale));
  time.total = since(t0);
  if (timing) *timing = time;
  return poses;
}

void DiffusionModel::save(const std::string& path) const {
  torch::serialize::OutputArchive archive;
  // float32 weights on the CPU, whatever device the model runs on
  Net cpu = impl_->net;
  if (impl_->device.is_cuda()) cpu->to(torch::kCPU);
  nlohmann::json header;
  header["format"] = "poise-diffusion-model";
  header["version"] = kModelFormatVersion;
  header["config"] = configJson(impl_->config);
  header["metadata"] = metadataJson(impl_->metadata);
  header["weights_fnv1a64"] = weightsChecksum(cpu);
  archive.write("poise_header", c10::IValue(header.dump()));
  cpu->save(archive);
  if (impl_->device.is_cuda()) cpu->to(impl_->device);
  std::ostringstream bytes;
  archive.save_to(bytes);
  writeFileAtomically(path, bytes.str());
}

DiffusionModel DiffusionModel::load(const std::string& path, bool allowUnverified) {
  torch::serialize::InputArchive archive;
  const nlohmann::json header = readHeader(archive, path, "poise_header", readFile(path));
  if (header.value("format", "") != "poise-diffusion-model") {
    throw InputError(path, "is not a Poise diffusion model (format \"" + header.value("format", "") + "\")");
  }
  const int version = header.value("version", 0);
  const bool legacy = version == kLegacyModelFormatVersion && allowUnverified;
  if (version == kLegacyModelFormatVersion && !legacy) {
    throw InputError(path, "has model format version " + std::to_string(version) +
                               " (weights without a checksum); convert it once with `poise --no-gui model upgrade " +
                               path + " --out NEW.pt`");
  }
  if (version != kModelFormatVersion && !legacy) {
    throw InputError(path, "has model format version " + std::to_string(version) + "; this Poise reads version " +
                               std::to_string(kModelFormatVersion));
  }
  std::string checksum;
  if (!legacy) {
    const auto it = header.find("weights_fnv1a64");
    if (it == header.end() || !it->is_string() || it->get<std::string>().size() != 16) {
      throw InputError(path, "has no weights checksum in its header (weights_fnv1a64); re-train or copy the file again");
    }
    checksum = it->get<std::string>();
  }
  DiffusionModel model(configFrom(header.at("config"), path));
  loadWeights(model.impl_->net, archive, path, checksum);
  model.impl_->metadata = metadataFrom(header.value("metadata", nlohmann::json::object()));
  return model;
}

DiffusionModel DiffusionModel::fromCheckpoint(const std::string& path) {
  torch::serialize::InputArchive archive;
  const nlohmann::json header = readHeader(archive, path, "poise_checkpoint", readFile(path));
  if (header.value("format", "") != kCheckpointFormat) {
    throw InputError(path, "is not a Poise training checkpoint (format \"" + header.value("format", "") + "\")");
  }
  if (!header.contains("config")) throw InputError(path, "has an incomplete model configuration: no /config");
  return DiffusionModel(configFrom(header.at("config"), path));
}

}  // namespace poise::ml
