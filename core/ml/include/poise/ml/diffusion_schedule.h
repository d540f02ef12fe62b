#pragma once
// The squared-cosine noise schedule (Nichol & Dhariwal 2021) and DDPM posteriors over strided steps
// (docs/model.md: T = 100 for training, 50 strided steps for sampling).
#include <vector>

namespace poise::ml {

class CosineSchedule {
 public:
  /// T steps; `offset` s of the cosine (0.008 in the original); betas clipped to maxBeta
  explicit CosineSchedule(int steps = 100, double offset = 0.008, double maxBeta = 0.999);

  int steps() const { return steps_; }
  /// ᾱ_t for t = 0 … T (ᾱ_0 = 1)
  double alphaBar(int t) const { return alphaBar_.at(static_cast<std::size_t>(t)); }
  /// β_t = 1 − ᾱ_t / ᾱ_{t−1} for t = 1 … T
  double beta(int t) const { return 1.0 - alphaBar(t) / alphaBar(t - 1); }

  /// q(x_prev | x_t, x0) for prev < t: mean = coefX0 · x0 + coefXt · x_t, variance
  struct Posterior {
    double coefX0, coefXt, variance;
  };
  Posterior posterior(int t, int prev) const;
  /// DDIM's step t → prev (Song et al. 2021) as x_prev = coefX0 x̂0 + coefXt x_t + N(0, variance): its noise
  /// is η² times the DDPM posterior's; η = 1 is the DDPM posterior above, η = 0 a deterministic step
  Posterior ddimPosterior(int t, int prev, double eta) const;

  /// the sampling timesteps, descending: `count` of the T steps, evenly strided (T, T − T/count, …, T/count)
  std::vector<int> stridedSteps(int count) const;

 private:
  int steps_;
  std::vector<double> alphaBar_;
};

}  // namespace poise::ml
