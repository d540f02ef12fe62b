#pragma once
// SceneView: the 3D view of a scene — bodies in their colours (fixed ones darker), sharp edges, a ground
// grid, corner axes, and on demand the scene's surface cloud (CloudOptions defaults: 1,024 points,
// seed 0, movable bodies) with its normals. Trackball camera; VTK stays inside the .cpp files.
#include <QImage>
#include <QWidget>
#include <memory>

#include "poise/scene_spec.h"

namespace poise {
struct PointCloud;
}

namespace poise::gui {

class VtkRenderWidget;

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  /// Show `scene` (geometry rebuilt, cloud dropped, camera framed on the movable bodies).
  /// If its geometry cannot be built the view is emptied and problem() tells why.
  void setScene(const SceneSpec& scene);

  /// Number of bodies drawn.
  int bodyCount() const;
  /// Colour a body is drawn with before lighting (fixed bodies are darkened).
  QColor bodyColor(int body) const;
  /// The cloud on display, or nullptr when it is hidden or could not be sampled.
  const PointCloud* cloud() const;
  bool isCloudVisible() const;
  bool areCloudNormalsVisible() const;
  /// Colour the cloud points are drawn with before lighting.
  static QColor cloudColor();

  /// Render now and return the view's image (device pixels).
  QImage grabImage();
  /// The GL widget hosting VTK (for event-level tests).
  VtkRenderWidget* renderWidget() const;

 public Q_SLOTS:
  void setCloudVisible(bool visible);
  void setCloudNormalsVisible(bool visible);
  /// Frame the movable bodies from the default direction (front right, above).
  void resetCamera();
  /// Outline one body (index into the scene's bodies) or none (-1).
  void setHighlightedBody(int body);

 Q_SIGNALS:
  /// Something could not be shown (geometry or cloud); the message teaches.
  void problem(const QString& message);

 protected:
  void resizeEvent(QResizeEvent* event) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::gui
