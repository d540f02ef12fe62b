#include "poise/ml/diffusion_schedule.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace poise::ml {

CosineSchedule::CosineSchedule(int steps, double offset, double maxBeta) : steps_(steps) {
  if (steps < 1) throw std::invalid_argument("diffusion schedule needs at least 1 step, got " + std::to_string(steps));
  auto f = [&](int t) {
    const double x = (static_cast<double>(t) / steps + offset) / (1 + offset) * M_PI / 2;
    return std::cos(x) * std::cos(x);
  };
  alphaBar_.resize(static_cast<std::size_t>(steps) + 1);
  alphaBar_[0] = 1.0;
  for (int t = 1; t <= steps; ++t) {
    // ᾱ_t = f(t)/f(0), with each β_t clipped so that the end stays a proper (non-zero) variance
    const double ratio = std::max(1.0 - maxBeta, (f(t) / f(0)) / (f(t - 1) / f(0)));
    alphaBar_[static_cast<std::size_t>(t)] = alphaBar_[static_cast<std::size_t>(t) - 1] * ratio;
  }
}

CosineSchedule::Posterior CosineSchedule::posterior(int t, int prev) const {
  if (!(0 <= prev && prev < t && t <= steps_)) {
    throw std::invalid_argument("posterior needs 0 <= prev < t <= T, got t = " + std::to_string(t) +
                                ", prev = " + std::to_string(prev));
  }
  const double abT = alphaBar(t), abPrev = alphaBar(prev);
  const double alpha = abT / abPrev;  // the effective α of the stride prev → t
  const double beta = 1 - alpha;
  Posterior p;
  p.coefX0 = std::sqrt(abPrev) * beta / (1 - abT);
  p.coefXt = std::sqrt(alpha) * (1 - abPrev) / (1 - abT);
  p.variance = beta * (1 - abPrev) / (1 - abT);
  return p;
}

CosineSchedule::Posterior CosineSchedule::ddimPosterior(int t, int prev, double eta) const {
  const Posterior ddpm = posterior(t, prev);  // checks the range
  const double abT = alphaBar(t), abPrev = alphaBar(prev);
  Posterior p;
  p.variance = eta * eta * ddpm.variance;
  // x_prev = √ᾱ_prev x̂0 + √(1 − ᾱ_prev − σ²) ε̂ + σ z, with ε̂ = (x_t − √ᾱ_t x̂0) / √(1 − ᾱ_t)
  const double toNoise = std::sqrt(std::max(0.0, 1 - abPrev - p.variance)) / std::sqrt(1 - abT);
  p.coefX0 = std::sqrt(abPrev) - toNoise * std::sqrt(abT);
  p.coefXt = toNoise;
  return p;
}

std::vector<int> CosineSchedule::stridedSteps(int count) const {
  count = std::clamp(count, 1, steps_);
  std::vector<int> out;
  for (int i = count; i >= 1; --i) {
    out.push_back(static_cast<int>(std::lround(static_cast<double>(i) * steps_ / count)));
  }
  return out;
}

}  // namespace poise::ml
