#pragma once
// HeatmapScale: robustness values (N) to colours with the perceptual "viridis" map (dark blue = weak,
// yellow = strong), linear or log10, and +∞ in a colour outside the map (magenta), named in the legend.
#include <QColor>
#include <QString>
#include <vector>

namespace poise::gui {

class HeatmapScale {
 public:
  HeatmapScale() = default;
  /// Range from the finite values (ignores +inf); `log` maps log10 of the values.
  HeatmapScale(const std::vector<double>& values, bool log);
  /// A fixed range [min, max] (N); on a log scale min must be > 0 (a smaller one is raised to max / 1e6).
  HeatmapScale(double min, double max, bool log);

  double min() const { return min_; }
  double max() const { return max_; }
  bool isLog() const { return log_; }
  /// position of `value` in [0, 1] along the map (values outside are clamped)
  double position(double value) const;
  QColor color(double value) const;
  /// the value at position t in [0, 1]
  double valueAt(double t) const;

  /// viridis at t in [0, 1]
  static QColor viridis(double t);
  static QColor infinityColor() { return QColor(0xe0, 0x1b, 0x84); }
  static QString infinityColorName() { return QStringLiteral("magenta"); }

 private:
  double min_ = 0, max_ = 1;
  bool log_ = false;
};

}  // namespace poise::gui
