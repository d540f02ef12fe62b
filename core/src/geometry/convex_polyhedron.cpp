#include "poise/geometry/convex_polyhedron.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace poise {

ConvexPolyhedron ConvexPolyhedron::fromConvexMesh(const TriangleMesh& mesh) {
  ConvexPolyhedron poly;
  poly.vertices = mesh.vertices;
  const double scale = std::max(1.0, boundingBox(mesh).size().norm());
  struct Group {
    Eigen::Vector3d normal;
    double offset;
    std::set<int> vertices;
  };
  std::vector<Group> groups;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d n = mesh.triangleNormal(t);
    if (n.isZero()) continue;
    const auto& tri = mesh.triangles[t];
    const double d = n.dot(mesh.vertices[tri[0]]);
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return (g.normal - n).norm() < 1e-7 && std::abs(g.offset - d) < 1e-7 * scale;
    });
    if (it == groups.end()) {
      groups.push_back({n, d, {}});
      it = groups.end() - 1;
    }
    it->vertices.insert(tri.begin(), tri.end());
  }
  for (const auto& g : groups) {
    // order the face's vertices counter-clockwise about the outward normal
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int v : g.vertices) c += mesh.vertices[v];
    c /= static_cast<double>(g.vertices.size());
    const Eigen::Vector3d t1 = (mesh.vertices[*g.vertices.begin()] - c).normalized();
    const Eigen::Vector3d t2 = g.normal.cross(t1);
    std::vector<std::pair<double, int>> byAngle;
    for (int v : g.vertices) {
      const Eigen::Vector3d r = mesh.vertices[v] - c;
      byAngle.push_back({std::atan2(r.dot(t2), r.dot(t1)), v});
    }
    std::sort(byAngle.begin(), byAngle.end());
    PolygonFace f;
    f.normal = g.normal;
    f.offset = g.offset;
    for (const auto& [angle, v] : byAngle) f.vertices.push_back(v);
    poly.faces.push_back(std::move(f));
  }
  return poly;
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Eigen::Isometry3d& X) const {
  ConvexPolyhedron out = *this;
  for (auto& v : out.vertices) v = X * v;
  for (auto& f : out.faces) {
    f.normal = X.linear() * f.normal;
    f.offset = f.normal.dot(out.vertices[f.vertices.front()]);
  }
  return out;
}

double ConvexPolyhedron::signedPlaneDistance(const Eigen::Vector3d& p) const {
  double d = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < faces.size(); ++f) d = std::max(d, planeDistance(f, p));
  return d;
}

Aabb ConvexPolyhedron::bounds() const {
  Aabb b;
  for (const auto& v : vertices) b.extend(v);
  return b;
}

}  // namespace poise
