// The networks' helpers: the CPU kernels' fast paths for Linear and Conv1d, the timestep embedding, and the
// process settings for OpenBLAS and the allocator.
#include <dlfcn.h>
#include <malloc.h>

#include <cmath>

#include "model_internal.h"

namespace poise::ml::internal {

// OpenBLAS's own threads on top of torch's intra-op threads oversubscribe the cores: OpenBLAS runs at one.
// The per-point activations of a training batch are above glibc's default mmap threshold, so every step
// would map fresh pages and fault them in; keeping such blocks in the heap lets the allocator reuse them.
// (The measurements: docs/performance.md.)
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

// whether x may go to the CPU kernels (raw float pointers, no autograd): sampling on the CPU
bool onCpuKernels(const Tensor& x) { return x.is_cpu() && x.scalar_type() == torch::kFloat32 && !x.requires_grad(); }

// x · wt + bias with a packed matrix: a few rows on the CPU by smallGemm, otherwise by torch
Tensor affine(const Tensor& x, const Tensor& wt, const Tensor& bias) {
  if (onCpuKernels(x) && x.dim() == 2 && x.size(0) <= kSmallGemmRows && x.size(1) == wt.size(0) && wt.is_contiguous() &&
      bias.is_contiguous() && bias.numel() == wt.size(1)) {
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
// mostly per-call set-up (14 calls per denoising step; docs/performance.md). Equal to the convolution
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

}  // namespace poise::ml::internal
