#pragma once
// Charts of the reproduction report rendered to PNG with Qt Charts, off screen. Plain std types in, so
// that the command that writes the report needs no Qt Widgets header.
#include <string>
#include <vector>

namespace poise::charts {

/// grouped bars: one group per category, one bar per series
struct BarChart {
  std::string title, axisTitle;
  std::vector<std::string> categories;
  struct Series {
    std::string name;
    std::vector<double> values;  ///< one per category; NaN draws no bar
    std::string color;           ///< "#rrggbb"; empty: the theme's next colour
  };
  std::vector<Series> series;
  double axisMax = 100;
};

/// lines through (x, y) points
struct LineChart {
  std::string title, xTitle, yTitle;
  struct Series {
    std::string name;
    std::vector<double> x, y;
    bool dashed = false;
    std::string color;  ///< "#rrggbb"; empty: the theme's next colour
  };
  std::vector<Series> series;
  double xMin = 0, xMax = 1, yMin = 0, yMax = 100;
};

/// box plots (quartiles, whiskers at the extremes): one group per category, one box per series
struct BoxChart {
  std::string title, axisTitle;
  std::vector<std::string> categories;
  struct Series {
    std::string name;
    std::vector<std::vector<double>> values;  ///< per category: the samples (non-finite ones are left out)
    std::string color;                        ///< "#rrggbb"; empty: the theme's next colour
  };
  std::vector<Series> series;
};

/// Each writes a PNG of width × height pixels atomically; throws std::runtime_error naming the file.
void renderPng(const BarChart& chart, const std::string& path, int width = 1100, int height = 600);
void renderPng(const LineChart& chart, const std::string& path, int width = 1100, int height = 600);
void renderPng(const BoxChart& chart, const std::string& path, int width = 1100, int height = 600);

}  // namespace poise::charts
