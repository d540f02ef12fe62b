#pragma once
// Rendered images in the GL suites: screenshots for docs/ (saveShot) and baselines — an image "matches" its stored PNG
// when at most 2% of its pixels differ by more than 48 in some channel and the mean absolute difference (over all
// pixels and channels) is at most 4. POISE_UPDATE_BASELINES=1 writes the image as the new baseline instead.
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QImage>
#include <QString>
#include <QWidget>
#include <algorithm>
#include <cstdlib>

#include "test_support.h"

namespace poise::test {

/// With POISE_SCREENSHOT_DIR set, `window` saved there as `name` (PNG); nothing otherwise.
inline void saveShot(QWidget& window, const char* name) {
  const QString dir = qEnvironmentVariable("POISE_SCREENSHOT_DIR");
  if (dir.isEmpty()) return;
  QCoreApplication::processEvents();
  window.grab().save(QDir(dir).filePath(QString::fromLatin1(name)), "PNG");
}

inline QString baselineFile(const QString& name) {
  return QString::fromStdString(sourcePath("tests/widgets/baselines/")) + name + ".png";
}

/// Compares `image` with baselines/<name>.png; false and `report` (with the numbers, and where the actual
/// image was saved) when it does not match; true and the numbers when it does or when it was written.
inline bool matchesBaseline(const QImage& rendered, const QString& name, QString& report) {
  constexpr int kChannelTolerance = 48;
  constexpr double kMaxDifferingFraction = 0.02, kMaxMeanAbsDifference = 4.0;
  const QImage image = rendered.convertToFormat(QImage::Format_RGB32);
  if (qEnvironmentVariable("POISE_UPDATE_BASELINES") == QLatin1String("1")) {
    QDir().mkpath(QFileInfo(baselineFile(name)).absolutePath());
    report = QStringLiteral("wrote ") + baselineFile(name);
    return image.save(baselineFile(name), "PNG");
  }
  const QImage baseline = QImage(baselineFile(name)).convertToFormat(QImage::Format_RGB32);
  if (baseline.isNull()) {
    report = "no baseline " + baselineFile(name) + " (generate it with POISE_UPDATE_BASELINES=1)";
    return false;
  }
  if (baseline.size() != image.size()) {
    report = QStringLiteral("%1: %2×%3 rendered, the baseline is %4×%5")
                 .arg(name)
                 .arg(image.width())
                 .arg(image.height())
                 .arg(baseline.width())
                 .arg(baseline.height());
    return false;
  }
  long long differing = 0;
  double sumAbs = 0;
  for (int y = 0; y < image.height(); ++y) {
    const auto* a = reinterpret_cast<const QRgb*>(image.constScanLine(y));
    const auto* b = reinterpret_cast<const QRgb*>(baseline.constScanLine(y));
    for (int x = 0; x < image.width(); ++x) {
      const int dr = std::abs(qRed(a[x]) - qRed(b[x])), dg = std::abs(qGreen(a[x]) - qGreen(b[x])),
                db = std::abs(qBlue(a[x]) - qBlue(b[x]));
      sumAbs += dr + dg + db;
      if (std::max({dr, dg, db}) > kChannelTolerance) ++differing;
    }
  }
  const double pixels = double(image.width()) * image.height();
  const double fraction = differing / pixels, mean = sumAbs / (3 * pixels);
  report =
      QStringLiteral("%1: %2% of pixels differ by more than %3 (limit %4%), mean absolute difference %5 (limit %6)")
          .arg(name)
          .arg(100 * fraction, 0, 'f', 3)
          .arg(kChannelTolerance)
          .arg(100 * kMaxDifferingFraction)
          .arg(mean, 0, 'f', 3)
          .arg(kMaxMeanAbsDifference);
  if (fraction > kMaxDifferingFraction || mean > kMaxMeanAbsDifference) {
    const QString actual = QDir::temp().filePath(name + "-actual.png");
    image.save(actual, "PNG");
    report += "; the rendering is in " + actual;
    return false;
  }
  return true;
}

}  // namespace poise::test
