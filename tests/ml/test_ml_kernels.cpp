// The sampler's machinery: the parallel loops on their threads, the few-row CPU kernels against plain loops.
#include <QtTest>
#include <array>
#include <cmath>
#include "cpu_kernels.h"  // core/ml's private few-row kernels (plain floats)
#include "ml_fixtures.h"
#include "poise/base/random.h"
#include "poise/ml/corrections.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/diffusion_schedule.h"
#include "poise/ml/guidance.h"
#include "poise/ml/observation.h"
#include "poise/ml/parallel.h"
#include "poise/ml/pose_representation.h"
#include "poise/ml/sampler_config.h"
#include "poise/placement/planner.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"
using namespace poise;
using namespace poise::ml;
using namespace poise::ml::test_fixtures;

class TestMlKernels : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  // the loops really run on the threads asked for (they had silently run on one while poise_ml was not
  // compiled with OpenMP), and the guidance of a batch does not depend on how many there are
  void parallelLoopsUseTheirThreads() {
    QCOMPARE(parallelLoopThreads(1, 10), 1);
    QCOMPARE(parallelLoopThreads(2, 10), 2);
    QCOMPARE(parallelLoopThreads(2, 1), 1);
    const TableAndCube f;
    const GuidanceLoss loss = f.loss();
    std::vector<Vector9d> xs;
    for (int i = 0; i < 6; ++i) xs.push_back(toVector9(cubeOnTop(-0.6 + 0.2 * i, 0.01 * i)));
    const auto one = loss.evaluate(xs, 1);
    const auto two = loss.evaluate(xs, 2);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      QCOMPARE(two[i].J, one[i].J);
      QVERIFY(two[i].gradient == one[i].gradient);
    }
    QVERIFY(one[0].J < 0);  // flush on the table: pairs counted
  }

  // the sampler's few-row kernels against plain double loops (every instruction-set clone computes the same
  // sums in another order: agreement to float rounding, never a layout slip)
  void smallKernelsMatchPlainLoops() {
    // by hand: [1 2; 3 4] · [5 6; 7 8] + [1, −1] = [20 21; 44 49], exact in floats
    const std::vector<float> a{1, 2, 3, 4}, w{5, 6, 7, 8}, b{1, -1};
    std::vector<float> y(4);
    smallGemm(a.data(), 2, 2, w.data(), b.data(), 2, y.data());
    QCOMPARE(y, (std::vector<float>{20, 21, 44, 49}));
    Rng rng(11);
    auto randoms = [&](std::size_t n) {
      std::vector<float> v(n);
      for (auto& x : v) x = static_cast<float>(rng.uniform(-1, 1));
      return v;
    };
    for (const auto& [M, K, N] :
         std::vector<std::array<long, 3>>{{1, 3, 1}, {4, 8, 64}, {5, 70, 64}, {7, 64, 100}, {13, 9, 130}, {3, 0, 5}}) {
      const auto x = randoms(static_cast<std::size_t>(M * K)), wt = randoms(static_cast<std::size_t>(K * N)),
                 bias = randoms(static_cast<std::size_t>(N));
      std::vector<float> got(static_cast<std::size_t>(M * N));
      smallGemm(x.data(), M, K, wt.data(), bias.data(), N, got.data());
      for (long m = 0; m < M; ++m) {
        for (long n = 0; n < N; ++n) {
          double ref = bias[static_cast<std::size_t>(n)];
          for (long k = 0; k < K; ++k)
            ref += double(x[static_cast<std::size_t>(m * K + k)]) * wt[static_cast<std::size_t>(k * N + n)];
          QVERIFY2(std::abs(got[static_cast<std::size_t>(m * N + n)] - ref) <= 1e-5 * K,
                   qPrintable(QString("M %1 K %2 N %3").arg(M).arg(K).arg(N)));
        }
      }
    }
    // Conv1d [B, C, L] -> [B, O, Lout] as the U-Net uses it: k 3 padding 1, k 3 stride 2 padding 1, k 1
    for (const auto& [k, stride, padding] : std::vector<std::array<long, 3>>{{3, 1, 1}, {3, 2, 1}, {1, 1, 0}}) {
      const long B = 3, C = 5, L = 9, O = 7, Lout = (L + 2 * padding - k) / stride + 1;
      const auto x = randoms(static_cast<std::size_t>(B * C * L)),
                 weight = randoms(static_cast<std::size_t>(O * C * k)), bias = randoms(static_cast<std::size_t>(O));
      std::vector<float> wt(static_cast<std::size_t>(C * k * O));  // [C·k, O] from torch's [O, C, k]
      for (long o = 0; o < O; ++o) {
        for (long i = 0; i < C * k; ++i)
          wt[static_cast<std::size_t>(i * O + o)] = weight[static_cast<std::size_t>(o * C * k + i)];
      }
      std::vector<float> got(static_cast<std::size_t>(B * O * Lout));
      conv1dRows(x.data(), B, C, L, k, stride, padding, wt.data(), bias.data(), O, got.data());
      for (long bb = 0; bb < B; ++bb) {
        for (long o = 0; o < O; ++o) {
          for (long l = 0; l < Lout; ++l) {
            double ref = bias[static_cast<std::size_t>(o)];
            for (long c = 0; c < C; ++c) {
              for (long j = 0; j < k; ++j) {
                const long at = l * stride + j - padding;
                if (at >= 0 && at < L) {
                  ref += double(weight[static_cast<std::size_t>((o * C + c) * k + j)]) *
                         x[static_cast<std::size_t>((bb * C + c) * L + at)];
                }
              }
            }
            QVERIFY(std::abs(got[static_cast<std::size_t>((bb * O + o) * Lout + l)] - ref) < 1e-5);
          }
        }
      }
    }
    // Mish(GroupNorm) with and without FiLM, against torch's definitions in double (softplus: log(1 + e^v))
    for (bool film : {false, true}) {
      const long B = 2, C = 16, L = 5, G = 8;
      const auto x = randoms(static_cast<std::size_t>(B * C * L));
      auto gamma = randoms(static_cast<std::size_t>(C)), beta = randoms(static_cast<std::size_t>(C));
      const auto scale = randoms(static_cast<std::size_t>(B * C)), shift = randoms(static_cast<std::size_t>(B * C));
      for (auto& g : gamma) g *= 30;  // normalised values ±~2 → ±~60 with offsets of ±25: both of Mish's tails
      for (auto& b : beta) b *= 25;
      std::vector<float> got(x.size());
      groupNormMish(x.data(), B, C, L, G, gamma.data(), beta.data(), 1e-5, film ? scale.data() : nullptr,
                    film ? shift.data() : nullptr, got.data());
      for (long bb = 0; bb < B; ++bb) {
        for (long g = 0; g < G; ++g) {
          const long per = C / G;
          double mean = 0, var = 0;
          for (long i = 0; i < per * L; ++i) mean += x[static_cast<std::size_t>((bb * C + g * per) * L + i)];
          mean /= double(per * L);
          for (long i = 0; i < per * L; ++i)
            var += std::pow(x[static_cast<std::size_t>((bb * C + g * per) * L + i)] - mean, 2);
          var /= double(per * L);
          for (long c = g * per; c < (g + 1) * per; ++c) {
            for (long l = 0; l < L; ++l) {
              const auto at = static_cast<std::size_t>((bb * C + c) * L + l);
              const double v = (x[at] - mean) / std::sqrt(var + 1e-5) * gamma[static_cast<std::size_t>(c)] +
                               beta[static_cast<std::size_t>(c)];
              double ref = v * std::tanh(std::log1p(std::exp(v)));
              if (film)
                ref = ref * (1 + scale[static_cast<std::size_t>(bb * C + c)]) +
                      shift[static_cast<std::size_t>(bb * C + c)];
              QVERIFY(std::abs(got[at] - ref) < 1e-5 * (1 + std::abs(ref)));
            }
          }
        }
      }
    }
    // a PointNet layer and its max-pool in one pass
    const long B = 2, P = 13, K = 6, N = 128;
    const auto x = randoms(static_cast<std::size_t>(B * P * K)), wt = randoms(static_cast<std::size_t>(K * N));
    std::vector<float> got(static_cast<std::size_t>(B * N));
    maxPooledGemm(x.data(), B, P, K, wt.data(), N, got.data());
    for (long bb = 0; bb < B; ++bb) {
      for (long n = 0; n < N; ++n) {
        double best = -1e300;
        for (long p = 0; p < P; ++p) {
          double z = 0;
          for (long k = 0; k < K; ++k)
            z += double(x[static_cast<std::size_t>((bb * P + p) * K + k)]) * wt[static_cast<std::size_t>(k * N + n)];
          best = std::max(best, z);
        }
        QVERIFY(std::abs(got[static_cast<std::size_t>(bb * N + n)] - best) < 1e-5);
      }
    }
  }
};

QTEST_GUILESS_MAIN(TestMlKernels)
#include "test_ml_kernels.moc"
