#include "charts/report_charts.h"

#include <QApplication>
#include <QBuffer>
#include <QColor>
#include <QGraphicsScene>
#include <QImage>
#include <QPainter>
#include <QPen>
#include <QtCharts/QBarCategoryAxis>
#include <QtCharts/QBarSeries>
#include <QtCharts/QBarSet>
#include <QtCharts/QBoxPlotSeries>
#include <QtCharts/QBoxSet>
#include <QtCharts/QChart>
#include <QtCharts/QLineSeries>
#include <QtCharts/QValueAxis>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "poise/base/file_io.h"

namespace poise::charts {
namespace {

// Qt Charts draws through QGraphicsWidget, which needs a QApplication; headless runs get the offscreen
// platform unless the user chose one
void ensureApplication() {
  if (QCoreApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  // a terminal user of a headless command has no use for Qt's notes (no XDG_RUNTIME_DIR, ...)
  qInstallMessageHandler([](QtMsgType type, const QMessageLogContext&, const QString& message) {
    if (type == QtCriticalMsg || type == QtFatalMsg) std::fprintf(stderr, "%s\n", qPrintable(message));
  });
  static int argc = 1;
  static char name[] = "poise";
  static char* argv[] = {name, nullptr};
  static QApplication app(argc, argv);
}

QString text(const std::string& s) { return QString::fromStdString(s); }

std::unique_ptr<QChart> newChart(const std::string& title) {
  auto chart = std::make_unique<QChart>();
  chart->setTitle(text(title));
  QFont font = chart->titleFont();
  font.setPointSize(13);
  font.setBold(true);
  chart->setTitleFont(font);
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setBackgroundBrush(Qt::white);
  return chart;
}

void save(QChart& chart, const std::string& path, int width, int height) {
  QGraphicsScene scene;
  scene.addItem(&chart);
  chart.setGeometry(0, 0, width, height);
  QImage image(width, height, QImage::Format_ARGB32);
  image.fill(Qt::white);
  {
    QPainter painter(&image);
    painter.setRenderHint(QPainter::Antialiasing);
    scene.render(&painter, QRectF(0, 0, width, height), QRectF(0, 0, width, height));
  }
  scene.removeItem(&chart);
  QByteArray bytes;
  QBuffer buffer(&bytes);
  buffer.open(QIODevice::WriteOnly);
  if (!image.save(&buffer, "PNG")) throw std::runtime_error(path + ": could not encode the chart as PNG");
  writeFileAtomically(path, bytes.toStdString());
}

QValueAxis* valueAxis(const std::string& title, double min, double max) {
  auto* axis = new QValueAxis;
  axis->setTitleText(text(title));
  axis->setRange(min, max);
  axis->setLabelFormat("%g");
  return axis;
}

QBarCategoryAxis* categoryAxis(const std::vector<std::string>& categories) {
  auto* axis = new QBarCategoryAxis;
  for (const auto& c : categories) axis->append(text(c));
  return axis;
}

// puts x below and y left of the plot and attaches every series to both
void addAxes(QChart& chart, QAbstractAxis* x, QAbstractAxis* y) {
  chart.addAxis(x, Qt::AlignBottom);
  chart.addAxis(y, Qt::AlignLeft);
  for (auto* s : chart.series()) {
    s->attachAxis(x);
    s->attachAxis(y);
  }
}

// quartiles by linear interpolation between order statistics
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (pos - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

}  // namespace

void renderPng(const BarChart& c, const std::string& path, int width, int height) {
  ensureApplication();
  auto chart = newChart(c.title);
  auto* series = new QBarSeries;
  for (const auto& s : c.series) {
    auto* set = new QBarSet(text(s.name));
    for (const double v : s.values) set->append(std::isfinite(v) ? v : 0.0);
    if (!s.color.empty()) set->setColor(QColor(text(s.color)));
    series->append(set);
  }
  chart->addSeries(series);
  auto* y = valueAxis(c.axisTitle, 0, c.axisMax);
  y->applyNiceNumbers();
  addAxes(*chart, categoryAxis(c.categories), y);
  save(*chart, path, width, height);
}

void renderPng(const LineChart& c, const std::string& path, int width, int height) {
  ensureApplication();
  auto chart = newChart(c.title);
  for (const auto& s : c.series) {
    auto* line = new QLineSeries;
    line->setName(text(s.name));
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (std::isfinite(s.y[i])) line->append(s.x[i], s.y[i]);
    }
    line->setPointsVisible(true);
    chart->addSeries(line);
    QPen pen = line->pen();
    pen.setWidth(2);
    if (!s.color.empty()) pen.setColor(QColor(text(s.color)));
    if (s.dashed) pen.setStyle(Qt::DashLine);
    line->setPen(pen);
  }
  auto* x = valueAxis(c.xTitle, c.xMin, c.xMax);
  x->applyNiceNumbers();
  auto* y = valueAxis(c.yTitle, c.yMin, c.yMax);
  y->applyNiceNumbers();
  addAxes(*chart, x, y);
  save(*chart, path, width, height);
}

void renderPng(const BoxChart& c, const std::string& path, int width, int height) {
  ensureApplication();
  auto chart = newChart(c.title);
  double top = 0;
  for (const auto& s : c.series) {
    auto* series = new QBoxPlotSeries;
    series->setName(text(s.name));
    for (std::size_t k = 0; k < c.categories.size(); ++k) {
      std::vector<double> v;
      if (k < s.values.size()) {
        for (const double x : s.values[k]) {
          if (std::isfinite(x)) v.push_back(x);
        }
      }
      std::sort(v.begin(), v.end());
      auto* set = new QBoxSet(text(c.categories[k]));
      if (!v.empty()) {
        set->setValue(QBoxSet::LowerExtreme, v.front());
        set->setValue(QBoxSet::LowerQuartile, quantile(v, 0.25));
        set->setValue(QBoxSet::Median, quantile(v, 0.5));
        set->setValue(QBoxSet::UpperQuartile, quantile(v, 0.75));
        set->setValue(QBoxSet::UpperExtreme, v.back());
        top = std::max(top, v.back());
      }
      if (!s.color.empty()) set->setBrush(QColor(text(s.color)));
      series->append(set);
    }
    chart->addSeries(series);
  }
  auto* y = valueAxis(c.axisTitle, 0, top > 0 ? top * 1.05 : 1.0);
  y->applyNiceNumbers();
  addAxes(*chart, categoryAxis(c.categories), y);
  save(*chart, path, width, height);
}

}  // namespace poise::charts
