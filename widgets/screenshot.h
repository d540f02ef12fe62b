#pragma once
// Batch screenshot (f3d style): open a scene in the real main window, render, write the 3D view to PNG.
#include <QSize>
#include <QString>

class QTextStream;

namespace poise::gui {

struct ScreenshotRequest {
  QString scene;          ///< scene file to open
  QString output;         ///< PNG file to write (through a temporary file, then renamed)
  QSize size{1280, 800};  ///< size of the 3D view, i.e. of the image, in device-independent pixels
  bool cloud = false;     ///< show the surface cloud (View > Show Surface Cloud)
  /// compute the robustness heatmap first (1,024 points, seed 0, engine lp, the panel's other defaults) and
  /// colour the view as the GUI does (the legend is in the heatmap panel, not in the 3D view, so not in the image)
  bool heatmap = false;
};

/// Needs a QApplication on a real display (xcb, e.g. under xvfb-run). Returns 0 when the image was written,
/// 2 when the scene cannot be loaded (its diagnostics go to `errors`), 1 when rendering or writing failed.
int takeScreenshot(const ScreenshotRequest& request, QTextStream& errors);

/// "1280x800" → QSize; invalid (empty) QSize unless both sides are in [16, 16384].
QSize parseSize(const QString& text);

}  // namespace poise::gui
