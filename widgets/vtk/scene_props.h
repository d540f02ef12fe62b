#pragma once
// VTK props for a scene: body surfaces with their sharp edges, the ground grid, the corner axes and
// surface clouds. Pure builders from core types; SceneView decides what is shown.
#include <vtkSmartPointer.h>
#include <Eigen/Core>
#include <array>
#include <vector>

#include "poise/cloud/point_cloud.h"
#include "poise/geometry/geometry.h"
#include "poise/scene/body_geometry.h"

class vtkActor;
class vtkMatrix4x4;
class vtkPolyData;
class vtkRenderer;

namespace poise::gui {

/// A mesh as VTK polydata (same vertices and triangles, no normals added).
vtkSmartPointer<vtkPolyData> toPolyData(const TriangleMesh& mesh);
/// X_WB as a 4×4 matrix for vtkProp3D::SetUserMatrix.
vtkSmartPointer<vtkMatrix4x4> toMatrix(const Pose& X_WB);

/// The two actors drawing one body: its shaded surface and its sharp edges (feature angle 30°).
struct BodyProps {
  vtkSmartPointer<vtkActor> surface;
  vtkSmartPointer<vtkActor> edges;
};
/// Actors for `body` (placed by its X_WB) with display colour `rgb` in [0, 1].
BodyProps makeBodyProps(const BodyGeometry& body, const Eigen::Vector3d& rgb);
/// Edge look of a body: plain, or highlighted (selected in the scene tree).
void setEdgeHighlight(vtkActor* edges, bool highlighted);

/// Grid lines in the plane z = `z`, spaced `spacing`, covering [min, max] in x and y.
vtkSmartPointer<vtkActor> makeGroundGrid(const Eigen::Vector2d& min, const Eigen::Vector2d& max, double z,
                                         double spacing);
/// 1, 2 or 5 × 10^k, the nearest at or above `raw`.
double niceStep(double raw);

/// Cloud points drawn as small spheres of `rgb`.
vtkSmartPointer<vtkActor> makeCloudPoints(const PointCloud& cloud, const Eigen::Vector3d& rgb);
/// Cloud points drawn as spheres, each in its own colour (`rgb` per point, values in [0, 255]).
vtkSmartPointer<vtkActor> makeColoredCloudPoints(const PointCloud& cloud,
                                                 const std::vector<std::array<unsigned char, 3>>& rgb,
                                                 double pointSize);
/// One segment per point, from p to p + length · n.
vtkSmartPointer<vtkActor> makeCloudNormals(const PointCloud& cloud, double length, const Eigen::Vector3d& rgb);

/// A polyline through `p_W` (at least two points), unlit, of `rgb`, with a dot at each vertex.
vtkSmartPointer<vtkActor> makePolyline(const std::vector<Eigen::Vector3d>& p_W, const Eigen::Vector3d& rgb,
                                       double width);
/// An arrow from `from_W` to `to_W` (shaft and cone, lit) of `rgb`; nullptr when shorter than 1e-9 m.
vtkSmartPointer<vtkActor> makeArrow(const Eigen::Vector3d& from_W, const Eigen::Vector3d& to_W,
                                    const Eigen::Vector3d& rgb);

/// A small renderer in the lower-left corner showing the world axes (x red, y green, z blue); it
/// follows `main`'s camera orientation and takes no mouse input.
vtkSmartPointer<vtkRenderer> makeAxesRenderer(vtkRenderer* main);

}  // namespace poise::gui
