#include "heatmap_scale.h"

#include <algorithm>
#include <cmath>

namespace poise::gui {

namespace {

// viridis (matplotlib), 9 samples at t = 0, 1/8, ..., 1; linear in between
const float kViridis[9][3] = {{0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
                              {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
                              {0.135f, 0.659f, 0.518f}, {0.478f, 0.821f, 0.318f}, {0.993f, 0.906f, 0.144f}};

constexpr double kLogFloor = 1e-6;  // N: zero robustness shows at the bottom of a log scale

}  // namespace

HeatmapScale::HeatmapScale(const std::vector<double>& values, bool log) : log_(log) {
  bool any = false;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    if (log && v <= 0) continue;
    if (!any) min_ = max_ = v;
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
    any = true;
  }
  if (!any) {
    min_ = log ? 1 : 0;
    max_ = log ? 10 : 1;
  }
  if (!log) min_ = std::min(min_, 0.0);  // a linear scale starts at 0 N
  if (max_ <= min_) max_ = log ? min_ * 10 : min_ + 1;
}

HeatmapScale::HeatmapScale(double min, double max, bool log) : min_(min), max_(max), log_(log) {
  if (!(max_ > 0) && log) max_ = 1;
  if (log && !(min_ > 0)) min_ = max_ / 1e6;
  if (!(max_ > min_)) max_ = log ? min_ * 10 : min_ + 1;
}

double HeatmapScale::position(double value) const {
  if (std::isinf(value)) return value > 0 ? 1 : 0;
  double t;
  if (log_) {
    const double v = std::max(value, kLogFloor);
    t = (std::log10(v) - std::log10(min_)) / (std::log10(max_) - std::log10(min_));
  } else {
    t = (value - min_) / (max_ - min_);
  }
  return std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
}

QColor HeatmapScale::color(double value) const {
  if (std::isinf(value) && value > 0) return infinityColor();
  return viridis(position(value));
}

double HeatmapScale::valueAt(double t) const {
  if (log_) return std::pow(10.0, std::log10(min_) + t * (std::log10(max_) - std::log10(min_)));
  return min_ + t * (max_ - min_);
}

QColor HeatmapScale::viridis(double t) {
  t = std::clamp(t, 0.0, 1.0) * 8;
  const int i = std::min(7, static_cast<int>(t));
  const float f = static_cast<float>(t - i);
  float rgb[3];
  for (int c = 0; c < 3; ++c) rgb[c] = kViridis[i][c] + f * (kViridis[i + 1][c] - kViridis[i][c]);
  return QColor::fromRgbF(rgb[0], rgb[1], rgb[2]);
}

}  // namespace poise::gui
