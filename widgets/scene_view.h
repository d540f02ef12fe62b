#pragma once
// SceneView: the 3D view of a scene — bodies in their colours (fixed ones darker), sharp edges, a ground
// grid, corner axes, and on demand the scene's surface cloud (CloudOptions defaults: 1,024 points,
// seed 0, movable bodies) with its normals. Trackball camera; VTK stays inside the .cpp files.
#include <Eigen/Core>
#include <QImage>
#include <QStringList>
#include <QWidget>
#include <memory>
#include <vector>

#include "heatmap_scale.h"
#include "poise/scene/scene_spec.h"

class QMouseEvent;

namespace poise {
struct PointCloud;
}

namespace poise::gui {

class VtkRenderWidget;

/// What the denoising panel draws over the scene: copies of the object at other poses (the other candidates,
/// translucent, each in its verdict's colour), a path through world points (a candidate's trajectory over the
/// steps), arrows and arcs (the step and its guidance part) and markers (the scene points guidance pulls
/// towards). Plain data; the view only draws it.
struct ViewOverlay {
  struct Ghost {
    Pose X_WO;
    QColor color;
    double opacity = 0.3;
  };
  struct Arrow {
    Eigen::Vector3d from_W, to_W;
    QColor color;
  };
  std::vector<Ghost> ghosts;
  std::vector<Eigen::Vector3d> path_W;
  QColor pathColor;
  std::vector<Arrow> arrows;
  /// further lines (the guidance step's rotation as an arc about its axis)
  struct Line {
    std::vector<Eigen::Vector3d> p_W;
    QColor color;
  };
  std::vector<Line> lines;
  /// enlarged points (the scene points that dominate the guidance objective, in their robustness colour)
  struct Marker {
    Eigen::Vector3d p_W;
    QColor color;
  };
  std::vector<Marker> markers;
  bool empty() const {
    return ghosts.empty() && path_W.size() < 2 && arrows.empty() && lines.empty() && markers.empty();
  }
};

/// Where the camera looks from: the default (front right, above), or straight down / from the front (−y) /
/// from the right (+x).
enum class ViewPreset { Default, Top, Front, Side };

class SceneView : public QWidget {
  Q_OBJECT

 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;

  /// Show `scene` (geometry rebuilt, cloud dropped, camera framed on the movable bodies).
  /// If its geometry cannot be built the view is emptied and problem() tells why.
  void setScene(const SceneSpec& scene);
  /// Show an edited version of the scene: as setScene(), but the camera and the heatmap stay.
  void updateScene(const SceneSpec& scene);

  /// Index that drag signals use for the scene's object to place (SceneSpec::object).
  static constexpr int kObjectIndex = -2;
  /// Degrees of yaw per pixel of horizontal Alt+drag (bodyRotated).
  static constexpr double kRotateDegreesPerPixel = 0.5;

  /// Draw the bodies at other poses than the scene's (simulation playback): one pose per scene body, in
  /// scene order, then the object's when it is drawn. An empty list puts every body back at its pose.
  void showPoses(const std::vector<Pose>& X_WB);

  /// Draw `overlay` over the scene (replacing the last one; an empty one removes it). Ghosts need the
  /// scene's object: without one none is drawn.
  void setOverlay(const ViewOverlay& overlay);
  const ViewOverlay& overlay() const;
  /// How many ghosts, path segments and arrows are drawn now.
  int ghostsDrawn() const;
  int arrowsDrawn() const;
  int markersDrawn() const;
  bool isPathDrawn() const;

  /// Draw the heatmap: one point per cloud point in the given colour (nullptr or empty: none), and its
  /// colour bar in the view's right margin (the scale's range and map; "+∞" in its colour when `infinite`
  /// points have no finite value), so that the view and its screenshots carry their own legend.
  void setField(const PointCloud* field, const std::vector<QColor>& colors, const HeatmapScale& scale = {},
                std::size_t infinite = 0);
  /// Is the colour bar drawn?
  bool isColorBarVisible() const;
  /// The visible heatmap point drawn nearest to `pos` (widget pixels) within `radius` pixels, or -1: points on
  /// faces turned away from the camera, and points behind the body surface under `pos`, are not visible.
  int fieldPointAt(const QPoint& pos, int radius = 8) const;
  /// Labels pinned at world points (the heatmap's pinned values), each with a dot; empty: none.
  void setPinnedLabels(const std::vector<std::pair<Eigen::Vector3d, QString>>& labels);
  int pinnedLabelCount() const;
  /// The heatmap point drawn enlarged (the one under the mouse or last clicked), or -1.
  int highlightedFieldPoint() const;
  /// Where a world point appears in the view (widget pixels).
  QPointF project(const Eigen::Vector3d& p_W) const;
  /// The body under `pos` (scene index, kObjectIndex, or -1 for none).
  int bodyAt(const QPoint& pos) const;
  /// Is the object to place drawn (and its colour)?
  bool hasObject() const;
  /// The drop line drawn under a floating object (or under the body being dragged): on the vertical through its centre,
  /// from the height of its lowest point down to the first scene surface below; false when there is no object, nothing
  /// below it, or it rests within a millimetre.
  bool dropLine(Eigen::Vector3d& from_W, Eigen::Vector3d& to_W) const;
  /// The height the drop line shows beside it ("12.5 cm above top"; "" without a drop line). While a body
  /// is Shift/Ctrl-dragged the line and the height are that body's.
  QString dropHeightText() const;

  bool isOrthographic() const;
  /// unit vector from the camera's focal point towards the camera, and that focal point
  Eigen::Vector3d cameraDirection() const;
  Eigen::Vector3d cameraFocus() const;

  /// The body the gizmo is on (scene index or kObjectIndex), or -1 when it is off or has nothing to act on.
  int gizmoBody() const;
  /// Move the gizmo to put its body at X_WB, as dragging it there does (tests and scripting): bodyPosed
  /// is emitted with finished = true.
  void moveGizmo(const Pose& X_WB);
  /// The gizmo's box centre in the world (its translation handle), when it is shown.
  Eigen::Vector3d gizmoCenter() const;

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
  /// Frame the movable bodies from a preset direction.
  void setViewPreset(ViewPreset preset);
  /// Parallel projection (true) or perspective; switching keeps what the focal plane shows.
  void setOrthographic(bool on);
  /// Frame the highlighted body (else the object to place, else the movable bodies) from the current preset.
  void fitToSelection();
  /// The transform gizmo (VTK's box widget: its centre handle, or the middle button, moves; a face turns; no
  /// scaling) on the highlighted movable body, else on the object to place: dragging it emits bodyPosed.
  void setGizmoEnabled(bool on);
  /// Outline one body (index into the scene's bodies) or none (-1).
  void setHighlightedBody(int body);

 Q_SIGNALS:
  /// Something could not be shown (geometry or cloud); the message teaches.
  void problem(const QString& message);
  /// The mouse is over heatmap point `index` (-1: none); clicked: the user clicked it.
  void fieldPointHovered(int index);
  void fieldPointClicked(int index);
  /// A click picked a body (scene index, kObjectIndex or -1).
  void bodyClicked(int index);
  /// Shift+drag moves a body on its horizontal plane, Ctrl+drag along z: the proposed new position of
  /// the body's origin; `finished` on release. The receiver snaps and applies it.
  void bodyDragged(int index, const Eigen::Vector3d& position, bool finished);
  /// Alt+drag turns a body (the one under the mouse, else the highlighted one) about the vertical axis
  /// through `pivot_W` (its bounding-box centre when the drag began): `yawDegrees` is the proposed turn since
  /// the drag began (0.5° per pixel, dragging right turns counter-clockwise seen from above); `finished` on
  /// release. The receiver snaps and applies it.
  void bodyRotated(int index, const Eigen::Vector3d& pivot_W, double yawDegrees, bool finished);
  /// The gizmo moved a body (scene index or kObjectIndex) to X_WB; `finished` when the drag ends.
  void bodyPosed(int index, const poise::Pose& X_WB, bool finished);
  /// Files dropped onto the view.
  void filesDropped(const QStringList& paths);

 protected:
  void resizeEvent(QResizeEvent* event) override;
  bool eventFilter(QObject* watched, QEvent* event) override;
  void dragEnterEvent(QDragEnterEvent* event) override;
  void dropEvent(QDropEvent* event) override;

 private:
  // the mouse on the view: each returns true when it took the event (a drag, so the camera stays)
  bool mousePressed(const QMouseEvent& e);
  bool mouseMoved(const QMouseEvent& e);
  bool mouseReleased(const QMouseEvent& e);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise::gui
