#include "poise/geometry/convex_hull.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <stdexcept>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace poise {

TriangleMesh convexHull(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) {
    throw std::invalid_argument("convex hull needs at least 4 points spanning a volume, got " +
                                std::to_string(points.size()));
  }
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});

  char* errText = nullptr;
  size_t errSize = 0;
  FILE* errFile = open_memstream(&errText, &errSize);
  qhT qhData;
  qhT* qh = &qhData;
  qh_zero(qh, errFile);
  char options[] = "qhull Qt";  // triangulated output
  const int code =
      qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options, nullptr, errFile);
  TriangleMesh hull;
  if (code == 0) {
    std::map<int, int> remap;  // qhull point id -> hull vertex index
    facetT* facet;
    FORALLfacets {
      std::array<int, 3> tri{};
      std::array<Eigen::Vector3d, 3> corner;
      int k = 0;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) {
        if (k >= 3) break;
        const int id = qh_pointid(qh, vertex->point);
        auto [it, inserted] = remap.emplace(id, static_cast<int>(hull.vertices.size()));
        if (inserted) hull.vertices.push_back(points[static_cast<std::size_t>(id)]);
        tri[k] = it->second;
        corner[k] = points[static_cast<std::size_t>(id)];
        ++k;
      }
      if (k != 3) continue;
      const Eigen::Vector3d n = (corner[1] - corner[0]).cross(corner[2] - corner[0]);
      const Eigen::Vector3d outward(facet->normal[0], facet->normal[1], facet->normal[2]);
      if (n.dot(outward) < 0) std::swap(tri[1], tri[2]);
      hull.triangles.push_back(tri);
    }
  }
  int curlong = 0, totlong = 0;
  qh_freeqhull(qh, !qh_ALL);
  qh_memfreeshort(qh, &curlong, &totlong);
  std::fclose(errFile);
  std::string message = errText ? std::string(errText, errSize) : std::string();
  std::free(errText);
  if (code != 0 || hull.triangles.size() < 4) {
    const auto firstLine = message.substr(0, message.find('\n'));
    throw std::invalid_argument("convex hull failed: the points span no volume (coplanar or collinear)" +
                                (firstLine.empty() ? std::string() : " [qhull: " + firstLine + "]"));
  }
  return hull;
}

namespace {

// the turn o → a → b: positive counter-clockwise
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

}  // namespace

std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points, double tolerance) {
  std::sort(points.begin(), points.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < points.size(); hull[k++] = points[i++]) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= tolerance) --k;
  }
  for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0; hull[k++] = points[i]) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= tolerance) --k;
  }
  hull.resize(k - 1);
  return hull;
}

double insideConvexPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q,
                           Eigen::Vector2d* nearest) {
  double distance = std::numeric_limits<double>::infinity();
  bool inside = polygon.size() >= 3;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d& a = polygon[i];
    const Eigen::Vector2d& b = polygon[(i + 1) % polygon.size()];
    const Eigen::Vector2d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d onEdge = a + t * ab;
    const double d = (onEdge - q).norm();
    if (d < distance) {
      distance = d;
      if (nearest) *nearest = onEdge;
    }
    if (polygon.size() >= 3 && cross(a, b, q) < 0) inside = false;
  }
  if (inside && nearest) *nearest = q;
  return inside ? distance : -distance;
}

}  // namespace poise
