#include "cpu_kernels.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

namespace poise::ml {
namespace {

// one clone of a kernel per x86-64 instruction set, picked when the program loads (GCC: clang does not clone
// templates); elsewhere one build
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define POISE_CLONES __attribute__((target_clones("avx512f", "avx2,fma", "default")))
#else
#define POISE_CLONES
#endif

constexpr int kColumns = 64;  // a block of output columns per row, accumulated in registers
constexpr int kRows = 6;      // rows per block: six rows of a 64-column block fill 24 of AVX-512's 32 registers

// acc[r][n] += Σ_k x[r][k] · Wt[k][n0 + n] for the R rows of a block and the first `columns` (Full: all
// kColumns, a fixed-length loop) columns of one column block; inlined into each clone below
template <int R, bool Full>
__attribute__((always_inline)) inline void accumulate(const float* __restrict x, std::int64_t K,
                                                      const float* __restrict Wt, std::int64_t N, std::int64_t n0,
                                                      int columns, float (&acc)[R][kColumns]) {
  for (std::int64_t k = 0; k < K; ++k) {
    const float* __restrict w = Wt + k * N + n0;
    for (int r = 0; r < R; ++r) {
      const float a = x[r * K + k];
      for (int n = 0; n < (Full ? kColumns : columns); ++n) acc[r][n] += a * w[n];
    }
  }
}

// R rows of y (holding the bias) += x · Wt, column block by column block (compiled at -O3: at -O2 GCC 12
// leaves these loops scalar, 2–3× slower)
template <int R>
POISE_CLONES void rows(const float* __restrict x, std::int64_t K, const float* __restrict Wt, std::int64_t N,
                       float* __restrict y) {
  for (std::int64_t n0 = 0; n0 < N; n0 += kColumns) {
    const int nb = static_cast<int>(std::min<std::int64_t>(kColumns, N - n0));
    float acc[R][kColumns];
    for (int r = 0; r < R; ++r) {
      for (int n = 0; n < kColumns; ++n) acc[r][n] = n < nb ? y[static_cast<std::size_t>(r * N + n0 + n)] : 0.f;
    }
    if (nb == kColumns)
      accumulate<R, true>(x, K, Wt, N, n0, nb, acc);
    else
      accumulate<R, false>(x, K, Wt, N, n0, nb, acc);
    for (int r = 0; r < R; ++r) {
      for (int n = 0; n < nb; ++n) y[static_cast<std::size_t>(r * N + n0 + n)] = acc[r][n];
    }
  }
}

// the maximum over R rows of x · Wt into best, for one 64-column block [n0, n0 + 64) of N
template <int R>
POISE_CLONES void rowsMax(const float* __restrict x, std::int64_t K, const float* __restrict Wt, std::int64_t N,
                          std::int64_t n0, float* __restrict best) {
  float acc[R][kColumns] = {};
  accumulate<R, true>(x, K, Wt, N, n0, kColumns, acc);
  for (int r = 0; r < R; ++r) {
    for (int n = 0; n < kColumns; ++n) best[n] = std::max(best[n], acc[r][n]);
  }
}

// calls f(std::integral_constant<int, R>, first row) for the blocks of up to kRows rows covering [0, rows)
template <class F>
void forRowBlocks(std::int64_t rowCount, F&& f) {
  for (std::int64_t m0 = 0; m0 < rowCount; m0 += kRows) {
    switch (std::min<std::int64_t>(kRows, rowCount - m0)) {
      case 6:
        f(std::integral_constant<int, 6>{}, m0);
        break;
      case 5:
        f(std::integral_constant<int, 5>{}, m0);
        break;
      case 4:
        f(std::integral_constant<int, 4>{}, m0);
        break;
      case 3:
        f(std::integral_constant<int, 3>{}, m0);
        break;
      case 2:
        f(std::integral_constant<int, 2>{}, m0);
        break;
      default:
        f(std::integral_constant<int, 1>{}, m0);
        break;
    }
  }
}

}  // namespace

void maxPooledGemm(const float* x, std::int64_t B, std::int64_t P, std::int64_t K, const float* Wt, std::int64_t N,
                   float* out) {
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t n0 = 0; n0 < N; n0 += kColumns) {
      float best[kColumns];
      std::fill(best, best + kColumns, -std::numeric_limits<float>::infinity());
      const float* xb = x + b * P * K;
      forRowBlocks(P, [&](auto R, std::int64_t p0) { rowsMax<decltype(R)::value>(xb + p0 * K, K, Wt, N, n0, best); });
      std::copy(best, best + kColumns, out + b * N + n0);
    }
  }
}

void conv1dRows(const float* x, std::int64_t B, std::int64_t C, std::int64_t L, std::int64_t k, std::int64_t stride,
                std::int64_t padding, const float* Wt, const float* bias, std::int64_t O, float* out) {
  const std::int64_t Lout = (L + 2 * padding - k) / stride + 1, width = C * k;
  // im2col: row (b, l) holds x[b][c][l·stride + j − padding] at c·k + j (zero outside the signal)
  std::vector<float> cols(static_cast<std::size_t>(B * Lout * width)), y(static_cast<std::size_t>(B * Lout * O));
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t l = 0; l < Lout; ++l) {
      float* row = cols.data() + (b * Lout + l) * width;
      for (std::int64_t c = 0; c < C; ++c) {
        const float* signal = x + (b * C + c) * L;
        for (std::int64_t j = 0; j < k; ++j) {
          const std::int64_t at = l * stride + j - padding;
          row[c * k + j] = at >= 0 && at < L ? signal[at] : 0.f;
        }
      }
    }
  }
  smallGemm(cols.data(), B * Lout, width, Wt, bias, O, y.data());
  for (std::int64_t b = 0; b < B; ++b) {  // [B·Lout, O] -> [B, O, Lout]
    for (std::int64_t l = 0; l < Lout; ++l) {
      const float* row = y.data() + (b * Lout + l) * O;
      for (std::int64_t o = 0; o < O; ++o) out[(b * O + o) * Lout + l] = row[o];
    }
  }
}

void groupNormMish(const float* x, std::int64_t B, std::int64_t C, std::int64_t L, std::int64_t G, const float* gamma,
                   const float* beta, double eps, const float* scale, const float* shift, float* y) {
  const std::int64_t perGroup = C / G;
  for (std::int64_t b = 0; b < B; ++b) {
    for (std::int64_t g = 0; g < G; ++g) {
      const std::int64_t begin = (b * C + g * perGroup) * L, n = perGroup * L;
      double sum = 0, sum2 = 0;
      for (std::int64_t i = 0; i < n; ++i) sum += x[begin + i];
      const double mean = sum / static_cast<double>(n);
      for (std::int64_t i = 0; i < n; ++i) sum2 += (x[begin + i] - mean) * (x[begin + i] - mean);
      const double inv = 1 / std::sqrt(sum2 / static_cast<double>(n) + eps);
      for (std::int64_t c = g * perGroup; c < (g + 1) * perGroup; ++c) {
        const float a = static_cast<float>(inv) * gamma[c],
                    offset = beta[c] - static_cast<float>(mean * inv) * gamma[c];
        const float film = scale ? 1 + scale[b * C + c] : 1.f, add = shift ? shift[b * C + c] : 0.f;
        for (std::int64_t l = 0; l < L; ++l) {
          const std::int64_t at = (b * C + c) * L + l;
          const float v = a * x[at] + offset;
          // Mish with one exponential: tanh(log(1 + e^v)) = e^v (e^v + 2) / (e^v (e^v + 2) + 2); for v > 20
          // it equals v in float
          const float e = std::exp(std::min(v, 20.f)), p = e * (e + 2);
          const float mish = v > 20 ? v : v * p / (p + 2);
          y[at] = mish * film + add;
        }
      }
    }
  }
}

void smallGemm(const float* x, std::int64_t M, std::int64_t K, const float* Wt, const float* bias, std::int64_t N,
               float* y) {
  for (std::int64_t m = 0; m < M; ++m) std::copy(bias, bias + N, y + m * N);
  // up to six rows at a time share each weight row's loads: five rows, the sampler's usual count per
  // thread, stream the weights once
  forRowBlocks(M, [&](auto R, std::int64_t m0) { rows<decltype(R)::value>(x + m0 * K, K, Wt, N, y + m0 * N); });
}

}  // namespace poise::ml
