#include "poise/convex_hull.h"

#include <cstdio>
#include <cstdlib>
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
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, options, nullptr,
                                errFile);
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

}  // namespace poise
