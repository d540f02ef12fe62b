#include "vtk/scene_props.h"

#include <vtkActor.h>
#include <vtkArrowSource.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkCommand.h>
#include <vtkFeatureEdges.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <cmath>

namespace poise::gui {

vtkSmartPointer<vtkPolyData> toPolyData(const TriangleMesh& mesh) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), mesh.vertices[i].data());
  vtkNew<vtkCellArray> triangles;
  for (const auto& t : mesh.triangles) {
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    triangles->InsertNextCell(3, ids);
  }
  auto polyData = vtkSmartPointer<vtkPolyData>::New();
  polyData->SetPoints(points);
  polyData->SetPolys(triangles);
  return polyData;
}

vtkSmartPointer<vtkMatrix4x4> toMatrix(const Pose& X_WB) {
  const Eigen::Matrix4d m = X_WB.isometry().matrix();
  auto matrix = vtkSmartPointer<vtkMatrix4x4>::New();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) matrix->SetElement(r, c, m(r, c));
  return matrix;
}

BodyProps makeBodyProps(const BodyGeometry& body, const Eigen::Vector3d& rgb) {
  const vtkSmartPointer<vtkPolyData> surface = toPolyData(body.surface_B);
  const vtkSmartPointer<vtkMatrix4x4> X_WB = toMatrix(body.X_WB);

  // split normals at sharp edges: boxes shade flat, curved meshes smooth
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(surface);
  normals->SetFeatureAngle(30);
  normals->SplittingOn();
  normals->ConsistencyOff();  // the core guarantees outward winding
  normals->AutoOrientNormalsOff();
  vtkNew<vtkPolyDataMapper> surfaceMapper;
  surfaceMapper->SetInputConnection(normals->GetOutputPort());

  BodyProps props;
  props.surface = vtkSmartPointer<vtkActor>::New();
  props.surface->SetMapper(surfaceMapper);
  props.surface->SetUserMatrix(X_WB);
  vtkProperty* look = props.surface->GetProperty();
  look->SetColor(rgb.x(), rgb.y(), rgb.z());
  look->SetAmbient(0.25);
  look->SetDiffuse(0.8);
  look->SetSpecular(0.0);

  vtkNew<vtkFeatureEdges> edges;
  edges->SetInputData(surface);
  edges->SetFeatureAngle(30);
  edges->FeatureEdgesOn();
  edges->BoundaryEdgesOn();
  edges->NonManifoldEdgesOff();
  edges->ManifoldEdgesOff();
  edges->ColoringOff();
  vtkNew<vtkPolyDataMapper> edgeMapper;
  edgeMapper->SetInputConnection(edges->GetOutputPort());
  edgeMapper->ScalarVisibilityOff();
  props.edges = vtkSmartPointer<vtkActor>::New();
  props.edges->SetMapper(edgeMapper);
  props.edges->SetUserMatrix(X_WB);
  props.edges->PickableOff();
  setEdgeHighlight(props.edges, false);
  return props;
}

void setEdgeHighlight(vtkActor* edges, bool highlighted) {
  vtkProperty* look = edges->GetProperty();
  look->LightingOff();
  if (highlighted) {
    look->SetColor(1.0, 0.78, 0.0);
    look->SetLineWidth(4);
  } else {
    look->SetColor(0.12, 0.1, 0.08);
    look->SetLineWidth(1.5);
  }
}

double niceStep(double raw) {
  if (!(raw > 0) || !std::isfinite(raw)) return 1;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * decade >= raw * (1 - 1e-9)) return m * decade;
  return 10 * decade;
}

// an actor the picker ignores (overlays: lines, clouds), drawing `polyData` through its own mapper
static vtkSmartPointer<vtkActor> overlayActor(vtkPolyData* polyData) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(polyData);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->PickableOff();
  return actor;
}

// unlit, unpickable line segments of one colour
static vtkSmartPointer<vtkActor> makeLineActor(vtkPoints* points, vtkCellArray* lines, const Eigen::Vector3d& rgb,
                                               double width) {
  vtkNew<vtkPolyData> polyData;
  polyData->SetPoints(points);
  polyData->SetLines(lines);
  auto actor = overlayActor(polyData);
  vtkProperty* look = actor->GetProperty();
  look->LightingOff();
  look->SetColor(rgb.x(), rgb.y(), rgb.z());
  look->SetLineWidth(static_cast<float>(width));
  return actor;
}

vtkSmartPointer<vtkActor> makePolyline(const std::vector<Eigen::Vector3d>& p_W, const Eigen::Vector3d& rgb,
                                       double width) {
  if (p_W.size() < 2) return nullptr;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines, vertices;
  for (const auto& p : p_W) points->InsertNextPoint(p.x(), p.y(), p.z());
  for (vtkIdType i = 0; i + 1 < static_cast<vtkIdType>(p_W.size()); ++i) {
    const vtkIdType ids[2] = {i, i + 1};
    lines->InsertNextCell(2, ids);
  }
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(p_W.size()); ++i) vertices->InsertNextCell(1, &i);
  auto actor = makeLineActor(points, lines, rgb, width);
  vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput())->SetVerts(vertices);
  actor->GetProperty()->SetPointSize(static_cast<float>(width * 2));
  actor->GetProperty()->RenderPointsAsSpheresOn();
  return actor;
}

vtkSmartPointer<vtkActor> makeArrow(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                                    const Eigen::Vector3d& rgb) {
  const Eigen::Vector3d d = to_W - from_W;
  const double length = d.norm();
  if (!(length > 1e-9)) return nullptr;
  // vtkArrowSource points along +x with unit length: turn x onto d and scale by the length
  const Eigen::Vector3d x = d / length;
  const Eigen::Vector3d helper = std::abs(x.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = helper.cross(x).normalized(), z = x.cross(y);
  vtkNew<vtkMatrix4x4> m;
  for (int r = 0; r < 3; ++r) {
    m->SetElement(r, 0, x[r] * length);
    m->SetElement(r, 1, y[r] * length);
    m->SetElement(r, 2, z[r] * length);
    m->SetElement(r, 3, from_W[r]);
  }
  vtkNew<vtkArrowSource> source;
  source->SetTipLength(0.3);
  source->SetTipRadius(0.09);
  source->SetShaftRadius(0.035);
  source->SetTipResolution(24);
  source->SetShaftResolution(16);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->SetUserMatrix(m);
  actor->PickableOff();
  actor->GetProperty()->SetColor(rgb.x(), rgb.y(), rgb.z());
  actor->GetProperty()->SetAmbient(0.3);
  return actor;
}

vtkSmartPointer<vtkActor> makeGroundGrid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double z,
                                         double spacing) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  auto addLine = [&](double x0, double y0, double x1, double y1) {
    const vtkIdType a = points->InsertNextPoint(x0, y0, z);
    const vtkIdType b = points->InsertNextPoint(x1, y1, z);
    const vtkIdType ids[2] = {a, b};
    lines->InsertNextCell(2, ids);
  };
  const double eps = 1e-9 * spacing;
  for (double x = std::ceil(min.x() / spacing - eps) * spacing; x <= max.x() + eps; x += spacing)
    addLine(x, min.y(), x, max.y());
  for (double y = std::ceil(min.y() / spacing - eps) * spacing; y <= max.y() + eps; y += spacing)
    addLine(min.x(), y, max.x(), y);

  return makeLineActor(points, lines, Eigen::Vector3d(0.62, 0.64, 0.67), 1.0);
}

namespace {

vtkSmartPointer<vtkPoints> cloudPoints(const PointCloud& cloud) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(cloud.size()));
  for (std::size_t i = 0; i < cloud.size(); ++i) points->SetPoint(static_cast<vtkIdType>(i), cloud.points[i].data());
  return points;
}

}  // namespace

vtkSmartPointer<vtkActor> makeCloudPoints(const PointCloud& cloud, const Eigen::Vector3d& rgb) {
  vtkNew<vtkCellArray> vertices;
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(cloud.size()); ++i) vertices->InsertNextCell(1, &i);
  vtkNew<vtkPolyData> polyData;
  polyData->SetPoints(cloudPoints(cloud));
  polyData->SetVerts(vertices);
  auto actor = overlayActor(polyData);
  vtkProperty* look = actor->GetProperty();
  look->SetColor(rgb.x(), rgb.y(), rgb.z());
  look->SetPointSize(6);
  look->RenderPointsAsSpheresOn();
  look->SetAmbient(0.35);
  look->SetDiffuse(0.75);
  return actor;
}

vtkSmartPointer<vtkActor> makeColoredCloudPoints(const PointCloud& cloud,
                                                 const std::vector<std::array<unsigned char, 3>>& rgb,
                                                 double pointSize) {
  vtkNew<vtkCellArray> vertices;
  vtkNew<vtkUnsignedCharArray> colors;
  colors->SetNumberOfComponents(3);
  colors->SetName("colors");
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(cloud.size()); ++i) {
    vertices->InsertNextCell(1, &i);
    const auto& c = static_cast<std::size_t>(i) < rgb.size() ? rgb[static_cast<std::size_t>(i)]
                                                             : std::array<unsigned char, 3>{128, 128, 128};
    colors->InsertNextTypedTuple(c.data());
  }
  vtkNew<vtkPolyData> polyData;
  polyData->SetPoints(cloudPoints(cloud));
  polyData->SetVerts(vertices);
  polyData->GetPointData()->SetScalars(colors);
  auto actor = overlayActor(polyData);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  vtkProperty* look = actor->GetProperty();
  look->SetPointSize(pointSize);
  look->RenderPointsAsSpheresOn();
  look->SetAmbient(0.6);
  look->SetDiffuse(0.5);
  look->SetSpecular(0.0);
  return actor;
}

vtkSmartPointer<vtkActor> makeCloudNormals(const PointCloud& cloud, double length, const Eigen::Vector3d& rgb) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  for (std::size_t i = 0; i < cloud.size() && i < cloud.normals.size(); ++i) {
    const Eigen::Vector3d tip = cloud.points[i] + length * cloud.normals[i];
    const vtkIdType ids[2] = {points->InsertNextPoint(cloud.points[i].data()), points->InsertNextPoint(tip.data())};
    lines->InsertNextCell(2, ids);
  }
  return makeLineActor(points, lines, rgb, 1.5);
}

namespace {

// before each render of the main renderer, turn the axes camera the same way
class FollowCamera : public vtkCommand {
 public:
  static FollowCamera* New() { return new FollowCamera; }
  void Execute(vtkObject* caller, unsigned long, void*) override {
    auto* main = static_cast<vtkRenderer*>(caller);
    vtkCamera* from = main->GetActiveCamera();
    vtkCamera* to = axes->GetActiveCamera();
    double direction[3];
    from->GetDirectionOfProjection(direction);
    const double distance = 5.2;
    to->SetFocalPoint(0, 0, 0);
    to->SetPosition(-distance * direction[0], -distance * direction[1], -distance * direction[2]);
    to->SetViewUp(from->GetViewUp());
    to->SetViewAngle(30);
    to->OrthogonalizeViewUp();
    axes->ResetCameraClippingRange();
  }
  vtkSmartPointer<vtkRenderer> axes;
};

}  // namespace

vtkSmartPointer<vtkRenderer> makeAxesRenderer(vtkRenderer* main) {
  vtkNew<vtkAxesActor> axes;
  axes->SetTotalLength(1, 1, 1);
  axes->SetShaftTypeToCylinder();
  axes->SetCylinderRadius(0.03);
  axes->SetConeRadius(0.35);
  axes->SetNormalizedLabelPosition(1.25, 1.25, 1.25);
  for (vtkCaptionActor2D* caption :
       {axes->GetXAxisCaptionActor2D(), axes->GetYAxisCaptionActor2D(), axes->GetZAxisCaptionActor2D()}) {
    vtkTextProperty* text = caption->GetCaptionTextProperty();
    text->SetColor(0.1, 0.1, 0.12);
    text->ShadowOff();
    text->ItalicOff();
    text->BoldOn();
    caption->GetTextActor()->SetTextScaleModeToNone();
    text->SetFontSize(16);
  }
  axes->PickableOff();

  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetViewport(0.0, 0.0, 0.16, 0.22);
  renderer->SetLayer(1);
  renderer->InteractiveOff();
  renderer->AddActor(axes);

  vtkNew<FollowCamera> follow;
  follow->axes = renderer;
  main->AddObserver(vtkCommand::StartEvent, follow);
  return renderer;
}

}  // namespace poise::gui
