#include "scene_view.h"

#include <vtkActor.h>
#include <vtkBoxRepresentation.h>
#include <vtkBoxWidget2.h>
#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkCommand.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkInteractorObserver.h>
#include <vtkLightKit.h>
#include <vtkLookupTable.h>
#include <vtkMapper.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkProp.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkTransform.h>

#include <QColor>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QMimeData>
#include <QMouseEvent>
#include <QUrl>
#include <QVBoxLayout>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "heatmap_scale.h"
#include "poise/base/diagnostics.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/body_geometry.h"
#include "vtk/scene_props.h"
#include "vtk/vtk_render_widget.h"

namespace poise::gui {

namespace {

constexpr double kFixedShade = 0.8;  // fixed bodies (the ground) are drawn darker
const Eigen::Vector3d kCloudColor(0.1, 0.36, 0.86);
const Eigen::Vector3d kNormalColor(0.05, 0.2, 0.55);

QColor toQColor(const Eigen::Vector3d& rgb) {
  auto c = [](double v) { return static_cast<float>(std::clamp(v, 0.0, 1.0)); };
  return QColor::fromRgbF(c(rgb.x()), c(rgb.y()), c(rgb.z()));
}

// frame `box` seen from `azimuth` (degrees right of the −y axis) and `elevation` (above the horizon), filling
// ~85% of the view; a perspective camera moves back, a parallel one sets its scale
void frameBox(vtkCamera* camera, const Aabb& box, double aspect, double azimuthDeg = 25, double elevationDeg = 22) {
  constexpr double kPi = 3.14159265358979323846;
  const double azimuth = azimuthDeg * kPi / 180, elevation = elevationDeg * kPi / 180, viewAngle = 30;
  const Eigen::Vector3d back(std::sin(azimuth) * std::cos(elevation), -std::cos(azimuth) * std::cos(elevation),
                             std::sin(elevation));  // from the focal point towards the camera
  const Eigen::Vector3d forward = -back;
  // looking straight down the screen's up is +y (north), otherwise the world's z
  const Eigen::Vector3d right = std::abs(forward.z()) > 0.999
                                    ? Eigen::Vector3d::UnitX()
                                    : Eigen::Vector3d(forward.cross(Eigen::Vector3d::UnitZ()).normalized());
  const Eigen::Vector3d up = right.cross(forward);
  const double tanV = std::tan(viewAngle / 2 * kPi / 180), tanH = tanV * aspect, fill = 0.85;
  const Eigen::Vector3d center = box.center();
  double distance = 1e-3, halfHeight = 1e-3;
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d p((corner & 1) ? box.max.x() : box.min.x(), (corner & 2) ? box.max.y() : box.min.y(),
                            (corner & 4) ? box.max.z() : box.min.z());
    const Eigen::Vector3d d = p - center;
    const double depth = d.dot(forward);
    distance = std::max(
        {distance, std::abs(d.dot(right)) / (tanH * fill) - depth, std::abs(d.dot(up)) / (tanV * fill) - depth});
    halfHeight = std::max({halfHeight, std::abs(d.dot(up)) / fill, std::abs(d.dot(right)) / (fill * aspect)});
  }
  const Eigen::Vector3d eye = center + distance * back;
  camera->SetViewAngle(viewAngle);
  camera->SetFocalPoint(center.data());
  camera->SetPosition(eye.data());
  camera->SetViewUp(up.data());
  camera->SetParallelScale(halfHeight);
}

}  // namespace

struct SceneView::Impl {
  VtkRenderWidget* widget = nullptr;
  vtkNew<vtkRenderer> renderer;
  vtkSmartPointer<vtkRenderer> axes;
  vtkNew<vtkTextActor> title;

  std::vector<BodyGeometry> geometry;
  std::vector<Eigen::Vector3d> colors;
  std::vector<BodyProps> bodies;
  vtkSmartPointer<vtkActor> grid;
  Aabb focus;  // what the camera frames: the movable bodies (all bodies if none is movable)

  SceneSpec scene;  // what is drawn (poses for dragging)
  std::optional<BodyGeometry> objectGeometry;
  BodyProps objectProps;
  vtkSmartPointer<vtkActor> dropLine, dropMark;  // from a floating object (or a dragged body) down to the surface below
  vtkSmartPointer<vtkTextActor> dropLabel;       // and its height above that surface
  QString dropText;
  Eigen::Vector3d dropFrom_W = Eigen::Vector3d::Zero(), dropTo_W = Eigen::Vector3d::Zero();
  void buildDropLine();
  void refreshDropLine() {
    if (dropLine) renderer->RemoveActor(dropLine);
    if (dropMark) renderer->RemoveActor(dropMark);
    if (dropLabel) renderer->RemoveViewProp(dropLabel);
    dropLine = dropMark = nullptr;
    dropLabel = nullptr;
    dropText.clear();
    buildDropLine();
    widget->update();
  }
  // the transform gizmo
  SceneView* self = nullptr;
  vtkSmartPointer<vtkBoxWidget2> gizmo;
  vtkSmartPointer<vtkBoxRepresentation> gizmoRep;
  bool gizmoEnabled = false, gizmoActive = false;
  int gizmoTarget = -1;
  Eigen::Vector3d gizmoLocalCenter = Eigen::Vector3d::Zero();  // its box's centre in the body frame
  void placeGizmo();
  Pose gizmoPose() const;
  void gizmoInteraction(vtkObject*, unsigned long event, void*);
  ViewPreset preset = ViewPreset::Default;
  void frame(int w, int h, const Aabb& box);       // the camera on `box` from the preset's direction
  std::vector<vtkSmartPointer<vtkProp>> pinProps;  // pinned heatmap labels and their dots
  ViewOverlay overlay;                             // the denoising panel's ghosts, path and arrows
  std::vector<vtkSmartPointer<vtkActor>> overlayActors;
  int ghostsDrawn = 0, arrowsDrawn = 0, markersDrawn = 0;
  bool pathDrawn = false;
  void buildOverlay();
  std::optional<PointCloud> field;  // heatmap points (positions only)
  vtkSmartPointer<vtkActor> fieldActor;
  vtkNew<vtkScalarBarActor> colorBar;  // the heatmap's legend, shown with a field
  vtkNew<vtkLookupTable> colorMap;
  int hoveredPoint = -1;
  std::vector<QColor> fieldColors;
  vtkSmartPointer<vtkActor> hoverMarker;  // the hovered field point, drawn enlarged in its colour
  void showHover(int index);
  // mouse: press position, drag state
  QPoint pressPos;
  bool pressed = false, dragging = false, vertical = false, rotating = false;
  Eigen::Vector3d pivot_W = Eigen::Vector3d::Zero();
  double lastYaw = 0;
  int dragBody = -1;
  Eigen::Vector3d dragStart_W = Eigen::Vector3d::Zero(), grab_W = Eigen::Vector3d::Zero(),
                  lastDrag_W = Eigen::Vector3d::Zero();

  std::optional<PointCloud> cloud;
  vtkSmartPointer<vtkActor> cloudPoints, cloudNormals;
  bool cloudVisible = false, normalsVisible = false;
  int highlighted = -1;
  bool cameraMovedByUser = false;

  void userMovedCamera(vtkObject*, unsigned long, void*) { cameraMovedByUser = true; }
  void clearScene();
  void build(SceneView* self, const SceneSpec& scene);
  // the ray under widget position `pos`: origin and unit direction (world)
  void ray(const QPoint& pos, double dpr, Eigen::Vector3d& origin, Eigen::Vector3d& direction) const;
  bool pick(const QPoint& pos, double dpr, int& body, Eigen::Vector3d& p_W) const;
  void buildGrid();
  bool ensureCloud(SceneView* self);
  void showCloud(SceneView* self);
};

SceneView::SceneView(QWidget* parent) : QWidget(parent), impl_(std::make_unique<Impl>()) {
  impl_->self = this;
  impl_->widget = new VtkRenderWidget(this);
  impl_->widget->setObjectName(QStringLiteral("vtkRenderWidget"));
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(impl_->widget);

  // lines (edges, grid) drawn on faces must win the depth test
  vtkMapper::SetResolveCoincidentTopologyToPolygonOffset();
  vtkMapper::SetResolveCoincidentTopologyPolygonOffsetParameters(0, 0);
  vtkMapper::SetResolveCoincidentTopologyLineOffsetParameters(0, -1);  // more shows hidden edges at corners

  vtkRenderer* renderer = impl_->renderer;
  renderer->GradientBackgroundOn();
  renderer->SetBackground(0.93, 0.94, 0.96);  // bottom
  renderer->SetBackground2(0.62, 0.7, 0.8);   // top
  renderer->SetLayer(0);
  renderer->AutomaticLightCreationOff();
  vtkNew<vtkLightKit> lights;  // neutral white key, fill, back and head lights
  lights->SetKeyLightWarmth(0.5);
  lights->SetFillLightWarmth(0.5);
  lights->SetBackLightWarmth(0.5);
  lights->SetHeadLightWarmth(0.5);
  lights->SetKeyLightIntensity(0.85);
  lights->AddLightsToRenderer(renderer);

  vtkTextProperty* text = impl_->title->GetTextProperty();
  text->SetFontSize(18);
  text->BoldOn();
  text->ShadowOff();
  text->SetColor(0.12, 0.14, 0.18);
  text->SetJustificationToLeft();
  text->SetVerticalJustificationToTop();
  impl_->title->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  impl_->title->GetPositionCoordinate()->SetValue(0.012, 0.985);
  impl_->title->PickableOff();
  renderer->AddViewProp(impl_->title);

  // the heatmap's colour bar: right margin, vertical, dark labels like the title's
  vtkScalarBarActor* bar = impl_->colorBar;
  bar->SetLookupTable(impl_->colorMap);
  bar->SetOrientationToVertical();
  bar->SetTitle("R (N)");
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.3g");
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.83, 0.12);  // room on the right for labels like 1.03e+03
  bar->SetWidth(0.15);
  bar->SetHeight(0.72);
  bar->SetBarRatio(0.2);
  bar->UnconstrainedFontSizeOn();  // the text properties' sizes, not scaled down to the bar's width
  bar->SetNanAnnotation("+inf");
  for (vtkTextProperty* t :
       {bar->GetTitleTextProperty(), bar->GetLabelTextProperty(), bar->GetAnnotationTextProperty()}) {
    t->SetColor(0.12, 0.14, 0.18);
    t->ShadowOff();
    t->ItalicOff();
    t->SetFontSize(12);
  }
  bar->PickableOff();
  bar->VisibilityOff();
  renderer->AddViewProp(bar);

  vtkGenericOpenGLRenderWindow* window = impl_->widget->renderWindow();
  window->SetNumberOfLayers(2);
  window->AddRenderer(renderer);
  impl_->axes = makeAxesRenderer(renderer);
  window->AddRenderer(impl_->axes);

  if (vtkInteractorObserver* style = impl_->widget->interactor()->GetInteractorStyle())
    style->AddObserver(vtkCommand::StartInteractionEvent, impl_.get(), &Impl::userMovedCamera);
  impl_->widget->installEventFilter(this);
  setAcceptDrops(true);
  setScene(SceneSpec{});
}

SceneView::~SceneView() {
  if (impl_->gizmo) {
    impl_->gizmo->RemoveAllObservers();
    impl_->gizmo->Off();
    impl_->gizmo->SetInteractor(nullptr);
  }
  if (vtkInteractorObserver* style = impl_->widget->interactor()->GetInteractorStyle())
    style->RemoveObservers(vtkCommand::StartInteractionEvent);
}

void SceneView::Impl::clearScene() {
  for (const BodyProps& props : bodies) {
    renderer->RemoveActor(props.surface);
    renderer->RemoveActor(props.edges);
  }
  bodies.clear();
  geometry.clear();
  if (objectProps.surface) renderer->RemoveActor(objectProps.surface);
  if (objectProps.edges) renderer->RemoveActor(objectProps.edges);
  if (dropLine) renderer->RemoveActor(dropLine);
  if (dropMark) renderer->RemoveActor(dropMark);
  dropLine = dropMark = nullptr;
  if (dropLabel) renderer->RemoveViewProp(dropLabel);
  dropLabel = nullptr;
  dropText.clear();
  for (const auto& a : overlayActors) renderer->RemoveActor(a);
  overlayActors.clear();
  ghostsDrawn = arrowsDrawn = markersDrawn = 0;
  pathDrawn = false;
  objectProps = {};
  objectGeometry.reset();
  colors.clear();
  if (grid) renderer->RemoveActor(grid);
  grid = nullptr;
  if (cloudPoints) renderer->RemoveActor(cloudPoints);
  if (cloudNormals) renderer->RemoveActor(cloudNormals);
  cloudPoints = cloudNormals = nullptr;
  cloud.reset();
  highlighted = -1;
}

void SceneView::setScene(const SceneSpec& scene) {
  setField(nullptr, {});
  impl_->overlay = {};
  impl_->build(this, scene);
  impl_->cameraMovedByUser = false;
  resetCamera();
}

void SceneView::showPoses(const std::vector<Pose>& X_WB) {
  Impl& d = *impl_;
  const auto place = [](BodyProps& props, const Pose& X) {
    if (!props.surface) return;
    props.surface->SetUserMatrix(toMatrix(X));
    props.edges->SetUserMatrix(toMatrix(X));
  };
  for (std::size_t i = 0; i < d.bodies.size() && i < d.geometry.size(); ++i) {
    place(d.bodies[i], i < X_WB.size() ? X_WB[i] : d.geometry[i].X_WB);
  }
  if (d.objectGeometry)
    place(d.objectProps, d.bodies.size() < X_WB.size() ? X_WB[d.bodies.size()] : d.objectGeometry->X_WB);
  for (vtkActor* a : {d.dropLine.Get(), d.dropMark.Get()}) {
    if (a) a->SetVisibility(X_WB.empty());  // they belong to the poses of the scene
  }
  if (d.dropLabel) d.dropLabel->SetVisibility(X_WB.empty());
  d.renderer->ResetCameraClippingRange();
  d.widget->update();
}

void SceneView::updateScene(const SceneSpec& scene) {
  impl_->build(this, scene);
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

void SceneView::Impl::build(SceneView* self, const SceneSpec& scene) {
  Impl& d = *this;
  const int keepHighlight = d.highlighted;
  d.clearScene();
  d.scene = scene;
  d.title->SetInput(scene.name.c_str());
  QString failure;
  try {
    d.geometry = makeSceneGeometry(scene);
  } catch (const InputError& e) {
    failure = QString::fromStdString(e.diagnostics().format());
  } catch (const std::exception& e) {
    failure = QString::fromStdString(e.what());
  }

  Aabb movable, all;
  for (std::size_t i = 0; i < d.geometry.size(); ++i) {
    const BodyGeometry& body = d.geometry[i];
    Eigen::Vector3d rgb = i < scene.bodies.size() ? scene.bodies[i].color : Eigen::Vector3d::Constant(0.7);
    if (body.fixed) rgb *= kFixedShade;
    d.colors.push_back(rgb);
    d.bodies.push_back(makeBodyProps(body, rgb));
    d.renderer->AddActor(d.bodies.back().surface);
    d.renderer->AddActor(d.bodies.back().edges);
    const Aabb box = worldBoundingBox(body);
    all.extend(box);
    if (!body.fixed) movable.extend(box);
  }
  d.focus = movable.valid() ? movable : all;
  if (!d.focus.valid()) {
    d.focus = Aabb{};
    d.focus.extend(Eigen::Vector3d(-1, -1, 0));
    d.focus.extend(Eigen::Vector3d(1, 1, 1));
  }
  if (scene.object && failure.isEmpty()) {
    Diagnostics diag;
    d.objectGeometry = makeBodyGeometry(*scene.object, scene.baseDirectory, diag, "object", "/object");
    if (d.objectGeometry) {
      d.objectProps = makeBodyProps(*d.objectGeometry, scene.object->color);
      d.objectProps.surface->GetProperty()->SetOpacity(0.85);
      d.renderer->AddActor(d.objectProps.surface);
      d.renderer->AddActor(d.objectProps.edges);
    } else {
      failure = QString::fromStdString(diag.format());
    }
  }
  d.buildGrid();
  if (failure.isEmpty()) d.buildDropLine();
  d.buildOverlay();
  if (d.cloudVisible) d.showCloud(self);
  if (keepHighlight >= 0 && keepHighlight < static_cast<int>(d.bodies.size())) {
    d.highlighted = keepHighlight;
    setEdgeHighlight(d.bodies[static_cast<std::size_t>(keepHighlight)].edges, true);
  }
  if (!d.gizmoActive) d.placeGizmo();  // on the highlighted body, restored above
  if (!failure.isEmpty()) Q_EMIT self->problem(SceneView::tr("Cannot show the scene's geometry:\n%1").arg(failure));
}

void SceneView::Impl::ray(const QPoint& pos, double dpr, Eigen::Vector3d& origin, Eigen::Vector3d& direction) const {
  const int* size = renderer->GetRenderWindow()->GetSize();
  const double x = pos.x() * dpr, y = size[1] - 1 - pos.y() * dpr;
  double world[2][4];
  for (int k = 0; k < 2; ++k) {
    renderer->SetDisplayPoint(x, y, k);
    renderer->DisplayToWorld();
    renderer->GetWorldPoint(world[k]);
    for (int i = 0; i < 3; ++i) world[k][i] /= (world[k][3] != 0 ? world[k][3] : 1);
  }
  origin = Eigen::Vector3d(world[0][0], world[0][1], world[0][2]);
  direction = (Eigen::Vector3d(world[1][0], world[1][1], world[1][2]) - origin).normalized();
}

bool SceneView::Impl::pick(const QPoint& pos, double dpr, int& body, Eigen::Vector3d& p_W) const {
  vtkNew<vtkCellPicker> picker;
  picker->SetTolerance(0.0005);
  picker->PickFromListOn();
  for (const BodyProps& b : bodies) picker->AddPickList(b.surface);
  if (objectProps.surface) picker->AddPickList(objectProps.surface);
  const int* size = renderer->GetRenderWindow()->GetSize();
  body = -1;
  if (!picker->Pick(pos.x() * dpr, size[1] - 1 - pos.y() * dpr, 0, renderer)) return false;
  vtkActor* actor = picker->GetActor();
  if (actor && actor == objectProps.surface.Get()) body = kObjectIndex;
  for (std::size_t i = 0; i < bodies.size(); ++i)
    if (actor == bodies[i].surface.Get()) body = static_cast<int>(i);
  double p[3];
  picker->GetPickPosition(p);
  p_W = Eigen::Vector3d(p[0], p[1], p[2]);
  return body != -1;
}

void SceneView::Impl::buildGrid() {
  // the grid lies where the movable bodies stand, over the fixed bodies' top faces at that height
  const Eigen::Vector3d size = focus.size();
  const double diagonal = size.norm();
  const double z = focus.min.z();
  const double margin = std::max(1.0, 0.6 * std::max(size.x(), size.y()));
  Eigen::Vector2d lo = focus.min.head<2>() - Eigen::Vector2d::Constant(margin);
  Eigen::Vector2d hi = focus.max.head<2>() + Eigen::Vector2d::Constant(margin);
  const double spacing = niceStep((hi - lo).maxCoeff() / 16);
  lo = (lo / spacing).array().floor().matrix() * spacing;
  hi = (hi / spacing).array().ceil().matrix() * spacing;
  Aabb floor;
  for (const BodyGeometry& body : geometry) {
    const Aabb box = worldBoundingBox(body);
    if (body.fixed && std::abs(box.max.z() - z) <= 1e-3 * std::max(diagonal, 1.0)) floor.extend(box);
  }
  if (floor.valid()) {
    lo = lo.cwiseMax(floor.min.head<2>());
    hi = hi.cwiseMin(floor.max.head<2>());
  }
  if ((hi.array() <= lo.array()).any()) return;
  grid = makeGroundGrid(lo, hi, z + 1e-4 * std::max(diagonal, 1.0), spacing);
  renderer->AddActor(grid);
}

bool SceneView::Impl::ensureCloud(SceneView* self) {
  if (cloud) return true;
  if (geometry.empty()) return false;
  try {
    CloudOptions options;  // the scene cloud: 1,024 points on the movable bodies, seed 0
    options.points = 1024;
    options.seed = 0;
    options.movableOnly = true;
    cloud = sampleSurfaceCloud(geometry, options);
  } catch (const std::exception& e) {
    Q_EMIT self->problem(tr("Cannot sample the surface cloud: %1").arg(QString::fromStdString(e.what())));
    return false;
  }
  const double length = 0.04 * std::max(focus.size().norm(), 0.1);
  cloudPoints = makeCloudPoints(*cloud, kCloudColor);
  cloudNormals = makeCloudNormals(*cloud, length, kNormalColor);
  renderer->AddActor(cloudPoints);
  renderer->AddActor(cloudNormals);
  return true;
}

void SceneView::Impl::showCloud(SceneView* self) {
  const bool have = cloudVisible && ensureCloud(self);
  if (cloudPoints) cloudPoints->SetVisibility(have);
  if (cloudNormals) cloudNormals->SetVisibility(have && normalsVisible);
}

int SceneView::bodyCount() const { return static_cast<int>(impl_->bodies.size()); }

QColor SceneView::bodyColor(int body) const {
  if (body < 0 || body >= bodyCount()) return {};
  return toQColor(impl_->colors[static_cast<std::size_t>(body)]);
}

const PointCloud* SceneView::cloud() const { return impl_->cloudVisible && impl_->cloud ? &*impl_->cloud : nullptr; }

bool SceneView::isCloudVisible() const { return impl_->cloudVisible; }

bool SceneView::areCloudNormalsVisible() const { return impl_->normalsVisible; }

QColor SceneView::cloudColor() { return toQColor(kCloudColor); }

QImage SceneView::grabImage() { return impl_->widget->grabFramebuffer(); }

bool SceneView::isColorBarVisible() const { return impl_->colorBar->GetVisibility() != 0; }

VtkRenderWidget* SceneView::renderWidget() const { return impl_->widget; }

void SceneView::setCloudVisible(bool visible) {
  impl_->cloudVisible = visible;
  impl_->showCloud(this);
  impl_->widget->update();
}

void SceneView::setCloudNormalsVisible(bool visible) {
  impl_->normalsVisible = visible;
  impl_->showCloud(this);
  impl_->widget->update();
}

void SceneView::resetCamera() {
  impl_->preset = ViewPreset::Default;
  impl_->frame(width(), height(), impl_->focus);
  impl_->cameraMovedByUser = false;
}

void SceneView::Impl::frame(int w, int h, const Aabb& box) {
  vtkCamera* camera = renderer->GetActiveCamera();
  const double aspect = w > 0 && h > 0 ? double(w) / h : 1.6;
  switch (preset) {
    case ViewPreset::Default:
      frameBox(camera, box, aspect);
      break;
    case ViewPreset::Top:
      frameBox(camera, box, aspect, 0, 90);
      break;
    case ViewPreset::Front:
      frameBox(camera, box, aspect, 0, 0);
      break;
    case ViewPreset::Side:
      frameBox(camera, box, aspect, 90, 0);
      break;
  }
  renderer->ResetCameraClippingRange();
  widget->update();
}

void SceneView::setViewPreset(ViewPreset preset) {
  impl_->preset = preset;
  impl_->frame(width(), height(), impl_->focus);
}

void SceneView::setOrthographic(bool on) {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  if (on && !camera->GetParallelProjection()) {
    // the parallel view shows at the focal point what the perspective one showed there
    const double distance = camera->GetDistance();
    camera->SetParallelScale(distance * std::tan(camera->GetViewAngle() / 2 * 3.14159265358979323846 / 180));
  }
  camera->SetParallelProjection(on);
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

bool SceneView::isOrthographic() const { return impl_->renderer->GetActiveCamera()->GetParallelProjection() != 0; }

void SceneView::fitToSelection() {
  Impl& d = *impl_;
  Aabb box;
  if (d.highlighted >= 0 && d.highlighted < static_cast<int>(d.geometry.size())) {
    box = worldBoundingBox(d.geometry[static_cast<std::size_t>(d.highlighted)]);
  } else if (d.objectGeometry) {
    box = worldBoundingBox(*d.objectGeometry);
  } else {
    box = d.focus;
  }
  d.frame(width(), height(), box);
}

Eigen::Vector3d SceneView::cameraDirection() const {
  vtkCamera* camera = impl_->renderer->GetActiveCamera();
  double p[3], f[3];
  camera->GetPosition(p);
  camera->GetFocalPoint(f);
  return (Eigen::Vector3d(p[0], p[1], p[2]) - Eigen::Vector3d(f[0], f[1], f[2])).normalized();
}

Eigen::Vector3d SceneView::cameraFocus() const {
  double f[3];
  impl_->renderer->GetActiveCamera()->GetFocalPoint(f);
  return {f[0], f[1], f[2]};
}

void SceneView::setHighlightedBody(int body) {
  Impl& d = *impl_;
  if (d.highlighted >= 0 && d.highlighted < bodyCount())
    setEdgeHighlight(d.bodies[static_cast<std::size_t>(d.highlighted)].edges, false);
  d.highlighted = body >= 0 && body < bodyCount() ? body : -1;
  if (d.highlighted >= 0) setEdgeHighlight(d.bodies[static_cast<std::size_t>(d.highlighted)].edges, true);
  if (!d.gizmoActive) d.placeGizmo();
  d.widget->update();
}

void SceneView::setGizmoEnabled(bool on) {
  Impl& d = *impl_;
  d.gizmoEnabled = on;
  if (on && !d.gizmo) {
    d.gizmoRep = vtkSmartPointer<vtkBoxRepresentation>::New();
    d.gizmoRep->SetPlaceFactor(1.0);
    d.gizmoRep->GetOutlineProperty()->SetColor(0.95, 0.55, 0.05);
    d.gizmoRep->GetOutlineProperty()->SetLineWidth(2);
    d.gizmo = vtkSmartPointer<vtkBoxWidget2>::New();
    d.gizmo->SetInteractor(d.widget->interactor());
    d.gizmo->SetRepresentation(d.gizmoRep);
    d.gizmo->SetScalingEnabled(false);
    d.gizmo->SetMoveFacesEnabled(false);
    d.gizmo->SetRotationEnabled(true);
    d.gizmo->SetTranslationEnabled(true);
    d.gizmo->SetPriority(1.0);  // before the camera's trackball
    d.gizmo->AddObserver(vtkCommand::InteractionEvent, impl_.get(), &Impl::gizmoInteraction);
    d.gizmo->AddObserver(vtkCommand::EndInteractionEvent, impl_.get(), &Impl::gizmoInteraction);
    d.gizmo->AddObserver(vtkCommand::StartInteractionEvent, impl_.get(), &Impl::gizmoInteraction);
  }
  d.placeGizmo();
  d.widget->update();
}

int SceneView::gizmoBody() const { return impl_->gizmoTarget; }

void SceneView::Impl::placeGizmo() {
  gizmoTarget = -1;
  if (!gizmo) return;
  const BodyGeometry* body = nullptr;
  if (gizmoEnabled && highlighted >= 0 && highlighted < static_cast<int>(geometry.size()) &&
      !geometry[static_cast<std::size_t>(highlighted)].fixed) {
    gizmoTarget = highlighted;
    body = &geometry[static_cast<std::size_t>(highlighted)];
  } else if (gizmoEnabled && objectGeometry) {
    gizmoTarget = kObjectIndex;
    body = &*objectGeometry;
  }
  if (!body) {
    gizmo->Off();
    return;
  }
  // the body's box in its own frame, turned and moved to its pose
  Aabb local;
  for (const auto& v : body->hull_B.vertices) local.extend(v);
  gizmoLocalCenter = local.center();
  double bounds[6] = {local.min.x(), local.max.x(), local.min.y(), local.max.y(), local.min.z(), local.max.z()};
  gizmoRep->PlaceWidget(bounds);
  vtkNew<vtkTransform> X;
  X->SetMatrix(toMatrix(body->X_WB));
  gizmoRep->SetTransform(X);
  gizmo->On();
}

Pose SceneView::Impl::gizmoPose() const {
  vtkNew<vtkTransform> t;
  gizmoRep->GetTransform(t);
  vtkMatrix4x4* m = t->GetMatrix();
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = m->GetElement(r, c);
  Pose X;
  X.position = Eigen::Vector3d(m->GetElement(0, 3), m->GetElement(1, 3), m->GetElement(2, 3));
  X.orientation = Eigen::Quaterniond(R).normalized();  // a rotation: the gizmo does not scale
  return X;
}

void SceneView::Impl::gizmoInteraction(vtkObject*, unsigned long event, void*) {
  if (gizmoTarget == -1) return;
  if (event == vtkCommand::StartInteractionEvent) {
    gizmoActive = true;
    return;
  }
  const bool finished = event == vtkCommand::EndInteractionEvent;
  const int target = gizmoTarget;
  const Pose X = gizmoPose();
  if (finished) gizmoActive = false;
  Q_EMIT self->bodyPosed(target, X, finished);
  if (finished) placeGizmo();  // on the pose the edit gave (snapping may have moved it)
}

void SceneView::moveGizmo(const Pose& X_WB) {
  Impl& d = *impl_;
  if (d.gizmoTarget == -1) return;
  vtkNew<vtkTransform> X;
  X->SetMatrix(toMatrix(X_WB));
  d.gizmoRep->SetTransform(X);
  d.gizmoInteraction(nullptr, vtkCommand::EndInteractionEvent, nullptr);
}

Eigen::Vector3d SceneView::gizmoCenter() const {
  if (impl_->gizmoTarget == -1) return Eigen::Vector3d::Zero();
  return impl_->gizmoPose().isometry() * impl_->gizmoLocalCenter;
}

void SceneView::setField(const PointCloud* field, const std::vector<QColor>& colors, const HeatmapScale& scale,
                         std::size_t infinite) {
  Impl& d = *impl_;
  if (d.fieldActor) d.renderer->RemoveActor(d.fieldActor);
  d.fieldActor = nullptr;
  d.field.reset();
  d.hoveredPoint = -1;
  d.colorBar->SetVisibility(field && field->size() > 0);
  d.fieldColors = colors;
  d.showHover(-1);
  if (field && field->size() > 0) {
    // the bar samples the scale's own map: the same colours as the points at the same values
    constexpr int kColors = 256;
    d.colorMap->SetNumberOfTableValues(kColors);
    if (scale.isLog()) {
      d.colorMap->SetScaleToLog10();
    } else {
      d.colorMap->SetScaleToLinear();
    }
    d.colorMap->SetRange(scale.min(), scale.max());  // min < max, and min > 0 on a log scale
    for (int i = 0; i < kColors; ++i) {
      const QColor c = HeatmapScale::viridis(static_cast<double>(i) / (kColors - 1));
      d.colorMap->SetTableValue(i, c.redF(), c.greenF(), c.blueF(), 1.0);
    }
    const QColor inf = HeatmapScale::infinityColor();
    d.colorMap->SetNanColor(inf.redF(), inf.greenF(), inf.blueF(), 1.0);
    d.colorMap->Build();
    d.colorBar->SetDrawNanAnnotation(infinite > 0);
    d.colorBar->SetTitle(scale.isLog() ? "R (N, log)" : "R (N)");
    d.field = *field;
    std::vector<std::array<unsigned char, 3>> rgb;
    rgb.reserve(colors.size());
    for (const QColor& c : colors)
      rgb.push_back({static_cast<unsigned char>(c.red()), static_cast<unsigned char>(c.green()),
                     static_cast<unsigned char>(c.blue())});
    d.fieldActor = makeColoredCloudPoints(*field, rgb, 8);
    d.renderer->AddActor(d.fieldActor);
  }
  d.widget->update();
}

QPointF SceneView::project(const Eigen::Vector3d& p_W) const {
  vtkRenderer* r = impl_->renderer;
  r->SetWorldPoint(p_W.x(), p_W.y(), p_W.z(), 1);
  r->WorldToDisplay();
  double display[3];
  r->GetDisplayPoint(display);
  const double dpr = impl_->widget->devicePixelRatioF();
  const int* size = r->GetRenderWindow()->GetSize();
  return {display[0] / dpr, (size[1] - 1 - display[1]) / dpr};
}

void SceneView::Impl::showHover(int index) {
  if (hoverMarker) renderer->RemoveActor(hoverMarker);
  hoverMarker = nullptr;
  hoveredPoint = index;
  if (field && index >= 0 && static_cast<std::size_t>(index) < field->size()) {
    PointCloud one;
    one.points = {field->points[static_cast<std::size_t>(index)]};
    const QColor c = static_cast<std::size_t>(index) < fieldColors.size() ? fieldColors[static_cast<std::size_t>(index)]
                                                                          : QColor(128, 128, 128);
    hoverMarker = makeColoredCloudPoints(one,
                                         {{static_cast<unsigned char>(c.red()), static_cast<unsigned char>(c.green()),
                                           static_cast<unsigned char>(c.blue())}},
                                         20);
    renderer->AddActor(hoverMarker);
  }
  widget->update();
}

// the vertical through the object's centre, from its lowest point down to the highest scene surface below
// (the scene's triangles crossed by that vertical): where a drop would land it
void SceneView::Impl::buildDropLine() {
  // the body being dragged (not turned), else the object to place
  const bool dragged = dragging && !rotating && dragBody >= 0 && dragBody < static_cast<int>(geometry.size());
  const BodyGeometry* body = dragged          ? &geometry[static_cast<std::size_t>(dragBody)]
                             : objectGeometry ? &*objectGeometry
                                              : nullptr;
  if (!body) return;
  const Eigen::Isometry3d X_WB = body->X_WB.isometry();
  double bottom = std::numeric_limits<double>::infinity();
  for (const auto& v : body->hull_B.vertices) bottom = std::min(bottom, (X_WB * v).z());
  const Eigen::Vector2d c = X_WB.translation().head<2>();
  double below = -std::numeric_limits<double>::infinity();
  std::string belowName;
  for (std::size_t i = 0; i < geometry.size(); ++i) {
    if (dragged && static_cast<int>(i) == dragBody) continue;
    const BodyGeometry& other = geometry[i];
    const TriangleMesh mesh = other.surface_B.transformed(other.X_WB.isometry());
    double lowest = std::numeric_limits<double>::infinity(), highest = -lowest;  // this body on the vertical
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d &a = mesh.vertices[static_cast<std::size_t>(t[0])],
                            &b = mesh.vertices[static_cast<std::size_t>(t[1])],
                            &p = mesh.vertices[static_cast<std::size_t>(t[2])];
      // barycentric coordinates of c in the triangle's projection onto the ground plane
      const double det = (b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y());
      if (std::abs(det) < 1e-12) continue;  // a vertical face
      const double u = ((c.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (c.y() - a.y())) / det;
      const double w = ((b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y())) / det;
      if (u < -1e-9 || w < -1e-9 || u + w > 1 + 1e-9) continue;
      const double z = a.z() + u * (b.z() - a.z()) + w * (p.z() - a.z());
      lowest = std::min(lowest, z);
      highest = std::max(highest, z);
      if (z <= bottom + 1e-6 && z > below) {
        below = z;
        belowName = i < scene.bodies.size() ? scene.bodies[i].name : std::string();
      }
    }
    if (lowest < bottom - 1e-6 && highest > bottom + 1e-6) return;  // its lowest point is inside this body
  }
  if (!std::isfinite(below) || bottom - below < 1e-3) return;
  dropFrom_W = {c.x(), c.y(), bottom};
  dropTo_W = {c.x(), c.y(), below};
  PointCloud start;
  start.points = {dropFrom_W};
  start.normals = {-Eigen::Vector3d::UnitZ()};
  dropLine = makeCloudNormals(start, bottom - below, Eigen::Vector3d(0.1, 0.1, 0.12));
  dropLine->GetProperty()->SetLineWidth(3);
  renderer->AddActor(dropLine);
  PointCloud landing;  // and where it lands, a dark dot on that surface
  landing.points = {dropTo_W};
  dropMark = makeColoredCloudPoints(landing, {{25, 25, 30}}, 12);
  renderer->AddActor(dropMark);
  // its height, beside the line's midpoint
  const double h = bottom - below;
  dropText = h < 1 ? QString::asprintf("%.1f cm above %s", h * 100, belowName.c_str())
                   : QString::asprintf("%.3f m above %s", h, belowName.c_str());
  dropLabel = vtkSmartPointer<vtkTextActor>::New();
  dropLabel->SetInput(dropText.toUtf8().constData());
  vtkTextProperty* text = dropLabel->GetTextProperty();
  text->SetFontSize(14);
  text->BoldOn();
  text->SetColor(0.1, 0.1, 0.12);
  text->SetBackgroundColor(1, 1, 1);
  text->SetBackgroundOpacity(0.7);
  dropLabel->GetPositionCoordinate()->SetCoordinateSystemToWorld();
  const Eigen::Vector3d mid = 0.5 * (dropFrom_W + dropTo_W);
  dropLabel->GetPositionCoordinate()->SetValue(mid.x(), mid.y(), mid.z());
  dropLabel->PickableOff();
  renderer->AddViewProp(dropLabel);
}

void SceneView::Impl::buildOverlay() {
  for (const auto& a : overlayActors) renderer->RemoveActor(a);
  overlayActors.clear();
  ghostsDrawn = arrowsDrawn = markersDrawn = 0;
  pathDrawn = false;
  const auto rgb = [](const QColor& c) { return Eigen::Vector3d(c.redF(), c.greenF(), c.blueF()); };
  if (objectGeometry) {
    for (const ViewOverlay::Ghost& g : overlay.ghosts) {
      BodyGeometry placed = *objectGeometry;
      placed.X_WB = g.X_WO;
      BodyProps props = makeBodyProps(placed, rgb(g.color));
      props.surface->GetProperty()->SetOpacity(g.opacity);
      props.surface->PickableOff();
      props.edges->GetProperty()->SetOpacity(std::min(1.0, 2 * g.opacity));
      for (vtkActor* a : {props.surface.Get(), props.edges.Get()}) {
        renderer->AddActor(a);
        overlayActors.emplace_back(a);
      }
      ++ghostsDrawn;
    }
  }
  if (auto path = makePolyline(overlay.path_W, rgb(overlay.pathColor), 1.5)) {
    renderer->AddActor(path);
    overlayActors.push_back(path);
    pathDrawn = true;
  }
  for (const ViewOverlay::Arrow& a : overlay.arrows) {
    if (auto arrow = makeArrow(a.from_W, a.to_W, rgb(a.color))) {
      renderer->AddActor(arrow);
      overlayActors.push_back(arrow);
      ++arrowsDrawn;
    }
  }
  for (const ViewOverlay::Line& l : overlay.lines) {
    if (auto line = makePolyline(l.p_W, rgb(l.color), 3)) {
      renderer->AddActor(line);
      overlayActors.push_back(line);
    }
  }
  markersDrawn = static_cast<int>(overlay.markers.size());
  if (!overlay.markers.empty()) {
    PointCloud points;
    std::vector<std::array<unsigned char, 3>> colors;
    for (const ViewOverlay::Marker& m : overlay.markers) {
      points.points.push_back(m.p_W);
      colors.push_back({static_cast<unsigned char>(m.color.red()), static_cast<unsigned char>(m.color.green()),
                        static_cast<unsigned char>(m.color.blue())});
    }
    auto actor = makeColoredCloudPoints(points, colors, 11);
    renderer->AddActor(actor);
    overlayActors.push_back(actor);
  }
}

void SceneView::setOverlay(const ViewOverlay& overlay) {
  impl_->overlay = overlay;
  impl_->buildOverlay();
  impl_->renderer->ResetCameraClippingRange();
  impl_->widget->update();
}

const ViewOverlay& SceneView::overlay() const { return impl_->overlay; }
int SceneView::ghostsDrawn() const { return impl_->ghostsDrawn; }
int SceneView::arrowsDrawn() const { return impl_->arrowsDrawn; }
int SceneView::markersDrawn() const { return impl_->markersDrawn; }
bool SceneView::isPathDrawn() const { return impl_->pathDrawn; }

void SceneView::setPinnedLabels(const std::vector<std::pair<Eigen::Vector3d, QString>>& labels) {
  Impl& d = *impl_;
  for (const auto& p : d.pinProps) d.renderer->RemoveViewProp(p);
  d.pinProps.clear();
  for (const auto& [p_W, text] : labels) {
    auto label = vtkSmartPointer<vtkTextActor>::New();
    label->SetInput(text.toUtf8().constData());
    vtkTextProperty* t = label->GetTextProperty();
    t->SetFontSize(13);
    t->SetColor(0.08, 0.08, 0.1);
    t->SetBackgroundColor(1, 1, 0.85);
    t->SetBackgroundOpacity(0.85);
    t->SetFrame(true);
    t->SetFrameColor(0.2, 0.2, 0.2);
    label->GetPositionCoordinate()->SetCoordinateSystemToWorld();
    label->GetPositionCoordinate()->SetValue(p_W.x(), p_W.y(), p_W.z());
    label->PickableOff();
    d.renderer->AddViewProp(label);
    d.pinProps.emplace_back(label);
    PointCloud dot;
    dot.points = {p_W};
    auto marker = makeColoredCloudPoints(dot, {{20, 20, 25}}, 9);
    d.renderer->AddActor(marker);
    d.pinProps.emplace_back(marker);
  }
  d.widget->update();
}

int SceneView::pinnedLabelCount() const { return static_cast<int>(impl_->pinProps.size() / 2); }

QString SceneView::dropHeightText() const { return impl_->dropText; }

bool SceneView::dropLine(Eigen::Vector3d& from_W, Eigen::Vector3d& to_W) const {
  if (!impl_->dropLine) return false;
  from_W = impl_->dropFrom_W;
  to_W = impl_->dropTo_W;
  return true;
}

int SceneView::highlightedFieldPoint() const { return impl_->hoverMarker ? impl_->hoveredPoint : -1; }

int SceneView::fieldPointAt(const QPoint& pos, int radius) const {
  const Impl& d = *impl_;
  if (!d.field) return -1;
  vtkCamera* camera = d.renderer->GetActiveCamera();
  double eye[3];
  camera->GetPosition(eye);
  const Eigen::Vector3d eye_W(eye[0], eye[1], eye[2]);
  // the body surface under the cursor hides what lies behind it (a small slack for points on that face
  // around the hit); a point on a face turned away from the camera is hidden by its own body (convex)
  int hitBody = -1;
  Eigen::Vector3d hit_W;
  const bool hit = d.pick(pos, d.widget->devicePixelRatioF(), hitBody, hit_W);
  const double hiddenBeyond = hit ? (hit_W - eye_W).norm() + 0.1 : std::numeric_limits<double>::infinity();
  const bool haveNormals = d.field->normals.size() == d.field->size();
  vtkMatrix4x4* m = camera->GetCompositeProjectionTransformMatrix(d.renderer->GetTiledAspectRatio(), -1, 1);
  const int* size = d.renderer->GetRenderWindow()->GetSize();
  const double dpr = d.widget->devicePixelRatioF();
  double* vp = d.renderer->GetViewport();
  const double vx = vp[0] * size[0], vy = vp[1] * size[1], vw = (vp[2] - vp[0]) * size[0],
               vh = (vp[3] - vp[1]) * size[1];
  int best = -1;
  double bestD2 = radius * radius, bestDepth = 2;
  for (std::size_t i = 0; i < d.field->size(); ++i) {
    const Eigen::Vector3d& p = d.field->points[i];
    if (haveNormals && d.field->normals[i].dot(eye_W - p) <= 0) continue;
    if ((p - eye_W).norm() > hiddenBeyond) continue;
    double h[4] = {p.x(), p.y(), p.z(), 1}, out[4];
    m->MultiplyPoint(h, out);
    if (out[3] <= 0) continue;
    const double nx = out[0] / out[3], ny = out[1] / out[3], nz = out[2] / out[3];
    const double sx = (vx + (nx + 1) / 2 * vw) / dpr, sy = (size[1] - 1 - (vy + (ny + 1) / 2 * vh)) / dpr;
    const double d2 = (sx - pos.x()) * (sx - pos.x()) + (sy - pos.y()) * (sy - pos.y());
    // nearest on screen; among points within a pixel of each other, the one in front
    if (d2 < bestD2 - 1 || (d2 <= bestD2 + 1 && nz < bestDepth)) {
      best = static_cast<int>(i);
      bestD2 = std::min(bestD2, d2);
      bestDepth = nz;
    }
  }
  return best;
}

int SceneView::bodyAt(const QPoint& pos) const {
  int body = -1;
  Eigen::Vector3d p;
  impl_->pick(pos, impl_->widget->devicePixelRatioF(), body, p);
  return body;
}

bool SceneView::hasObject() const { return impl_->objectGeometry.has_value(); }

bool SceneView::eventFilter(QObject* watched, QEvent* event) {
  if (watched != impl_->widget) return QWidget::eventFilter(watched, event);
  bool taken = false;
  switch (event->type()) {
    case QEvent::MouseButtonPress:
      taken = mousePressed(*static_cast<QMouseEvent*>(event));
      break;
    case QEvent::MouseMove:
      taken = mouseMoved(*static_cast<QMouseEvent*>(event));
      break;
    case QEvent::MouseButtonRelease:
      taken = mouseReleased(*static_cast<QMouseEvent*>(event));
      break;
    default:
      break;
  }
  return taken || QWidget::eventFilter(watched, event);
}

bool SceneView::mousePressed(const QMouseEvent& e) {
  Impl& d = *impl_;
  if (e.button() != Qt::LeftButton) return false;
  const double dpr = d.widget->devicePixelRatioF();
  d.pressed = true;
  d.pressPos = e.position().toPoint();
  const Qt::KeyboardModifiers mods = e.modifiers();
  if ((mods & Qt::AltModifier) && !(mods & (Qt::ShiftModifier | Qt::ControlModifier))) {
    // Alt+drag: turn the body under the mouse (else the highlighted one) about its vertical axis
    int body = -1;
    Eigen::Vector3d p;
    d.pick(d.pressPos, dpr, body, p);
    auto movable = [&d](int b) {
      return b == kObjectIndex
                 ? d.objectGeometry.has_value()
                 : b >= 0 && b < static_cast<int>(d.geometry.size()) && b < static_cast<int>(d.scene.bodies.size()) &&
                       !d.scene.bodies[static_cast<std::size_t>(b)].fixed;
    };
    if (!movable(body)) body = d.highlighted;
    if (movable(body)) {
      const Aabb box =
          worldBoundingBox(body == kObjectIndex ? *d.objectGeometry : d.geometry[static_cast<std::size_t>(body)]);
      d.dragging = d.rotating = true;
      d.vertical = false;
      d.dragBody = body;
      d.pivot_W = box.center();
      d.lastYaw = 0;
      return true;
    }
  }
  if (mods & (Qt::ShiftModifier | Qt::ControlModifier)) {
    int body = -1;
    Eigen::Vector3d p;
    const bool hit = d.pick(d.pressPos, dpr, body, p);
    const bool movable =
        hit && (body == kObjectIndex || (body >= 0 && !d.scene.bodies[static_cast<std::size_t>(body)].fixed));
    if (movable) {
      d.dragging = true;
      d.rotating = false;
      d.vertical = (mods & Qt::ControlModifier) != 0;
      d.dragBody = body;
      d.grab_W = p;
      d.dragStart_W = d.lastDrag_W = body == kObjectIndex
                                         ? d.scene.object->X_WB.position
                                         : d.scene.bodies[static_cast<std::size_t>(body)].X_WB.position;
      d.refreshDropLine();  // the dragged body's line and height
      return true;
    }
  }
  return false;
}

bool SceneView::mouseMoved(const QMouseEvent& e) {
  Impl& d = *impl_;
  const QPoint pos = e.position().toPoint();
  if (d.dragging && d.rotating) {
    const double yaw = (pos.x() - d.pressPos.x()) * kRotateDegreesPerPixel;
    if (yaw != d.lastYaw) {
      d.lastYaw = yaw;
      Q_EMIT bodyRotated(d.dragBody, d.pivot_W, yaw, false);
    }
    return true;
  }
  if (d.dragging) {
    // the grabbed point follows the mouse on a horizontal plane, or (Ctrl) a vertical one facing the camera
    Eigen::Vector3d origin, dir;
    d.ray(pos, d.widget->devicePixelRatioF(), origin, dir);
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
    if (d.vertical) {
      Eigen::Vector3d toCamera = -dir;
      toCamera.z() = 0;
      normal = toCamera.norm() > 1e-9 ? toCamera.normalized() : Eigen::Vector3d::UnitX();
    }
    const double denom = normal.dot(dir);
    if (std::abs(denom) > 1e-9) {
      const double t = normal.dot(d.grab_W - origin) / denom;
      const Eigen::Vector3d q = origin + t * dir;
      Eigen::Vector3d target = d.dragStart_W;
      if (d.vertical)
        target.z() += q.z() - d.grab_W.z();
      else
        target.head<2>() += (q - d.grab_W).head<2>();
      if (t > 0 && target.allFinite()) {
        d.lastDrag_W = target;
        Q_EMIT bodyDragged(d.dragBody, target, false);
      }
    }
    return true;
  }
  if (!d.pressed && d.field) {
    const int index = fieldPointAt(pos);
    if (index != d.hoveredPoint) {
      d.showHover(index);
      Q_EMIT fieldPointHovered(index);
    }
  }
  return false;
}

bool SceneView::mouseReleased(const QMouseEvent& e) {
  Impl& d = *impl_;
  if (e.button() != Qt::LeftButton) return false;
  const bool wasDragging = d.dragging, wasRotating = d.rotating;
  d.pressed = d.dragging = d.rotating = false;
  if (wasRotating) {
    Q_EMIT bodyRotated(d.dragBody, d.pivot_W, d.lastYaw, true);
    return true;
  }
  if (wasDragging) {
    d.refreshDropLine();  // back to the object's
    Q_EMIT bodyDragged(d.dragBody, d.lastDrag_W, true);
    return true;
  }
  const QPoint pos = e.position().toPoint();
  if ((pos - d.pressPos).manhattanLength() <= 3) {
    if (d.field) {
      const int index = fieldPointAt(pos);
      if (index >= 0) {
        d.showHover(index);
        Q_EMIT fieldPointClicked(index);
      }
    }
    Q_EMIT bodyClicked(bodyAt(pos));
  }
  return false;
}

void SceneView::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls()) {
    for (const QUrl& url : event->mimeData()->urls())
      if (url.isLocalFile()) {
        event->acceptProposedAction();
        return;
      }
  }
  event->ignore();
}

void SceneView::dropEvent(QDropEvent* event) {
  QStringList paths;
  for (const QUrl& url : event->mimeData()->urls())
    if (url.isLocalFile()) paths << url.toLocalFile();
  if (paths.isEmpty()) return event->ignore();
  event->acceptProposedAction();
  Q_EMIT filesDropped(paths);
}

void SceneView::resizeEvent(QResizeEvent* event) {
  QWidget::resizeEvent(event);
  // the corner axes keep a square of about a fifth of the short side
  if (width() > 0 && height() > 0) {
    const double side = std::clamp(0.22 * std::min(width(), height()), 110.0, 170.0);
    impl_->axes->SetViewport(0, 0, std::min(1.0, side / width()), std::min(1.0, side / height()));
  }
  if (!impl_->cameraMovedByUser)
    impl_->frame(width(), height(), impl_->focus);  // keep the framing until the user takes the camera
}

}  // namespace poise::gui
