#pragma once
// The sampler's network operations on the CPU as plain loops over floats, where a pass holds only a few
// candidates and torch's per-operation overhead or OpenBLAS's packing outweighs the arithmetic.
// y = x · Wt + b for a few rows of x: the per-candidate layers (5–90 rows per pass) against weight matrices
// of up to 512 × 1,024 and 1,088 × 256. OpenBLAS packs the whole weight matrix on every such call; this
// streams it once, the rows' sums kept in registers. Results match torch's to float rounding (the AVX
// clones fuse multiply-adds, so they differ between instruction sets in the last bits). Private to core/ml.
#include <cstdint>

namespace poise::ml {

/// the most rows for which smallGemm beats OpenBLAS (docs/performance.md)
inline constexpr std::int64_t kSmallGemmRows = 128;

/// y[M×N] = x[M×K] · Wt[K×N] + bias[N], all row-major and contiguous; y may not alias the inputs
void smallGemm(const float* x, std::int64_t M, std::int64_t K, const float* Wt, const float* bias, std::int64_t N,
               float* y);

/// A Conv1d [B, C, L] -> [B, O, Lout] with its weight as an im2col matrix Wt [C·k, O] (column c·k + j: input
/// channel c, tap j): the columns built and the result laid out in plain loops around one smallGemm (per
/// call instead of the eight tensor operations of pad, unfold, permute and copy); B·Lout ≤ kSmallGemmRows
/// is where it pays
void conv1dRows(const float* x, std::int64_t B, std::int64_t C, std::int64_t L, std::int64_t k, std::int64_t stride,
                std::int64_t padding, const float* Wt, const float* bias, std::int64_t O, float* out);

/// out[b][n] = max over p < P of (x[b·P + p] · Wt)[n] for b < B: a PointNet layer and its max-pool in one
/// pass, the [B·P × N] product never stored; N a multiple of 64
void maxPooledGemm(const float* x, std::int64_t B, std::int64_t P, std::int64_t K, const float* Wt, std::int64_t N,
                   float* out);

/// y = Mish(GroupNorm(x)) [· (1 + scale) + shift] over x [B, C, L]: G groups of C/G channels normalised
/// over their C/G · L values (population variance + eps, as torch), then per channel gamma, beta; Mish
/// x·tanh(softplus x); then, when `scale` and `shift` ([B, C]) are given, the FiLM modulation. One pass
/// instead of the nine tensor operations it replaces.
void groupNormMish(const float* x, std::int64_t B, std::int64_t C, std::int64_t L, std::int64_t G, const float* gamma,
                   const float* beta, double eps, const float* scale, const float* shift, float* y);

}  // namespace poise::ml
