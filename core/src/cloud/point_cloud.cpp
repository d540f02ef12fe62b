#include "poise/cloud/point_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "poise/base/random.h"
#include "poise/geometry/convex_polyhedron.h"

namespace poise {

const ScalarField* PointCloud::scalar(const std::string& name) const {
  for (const auto& s : scalars) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

ScalarField& PointCloud::addScalar(const std::string& name, double fill) {
  for (auto& s : scalars) {
    if (s.name == name) {
      s.values.assign(points.size(), fill);
      return s;
    }
  }
  scalars.push_back({name, std::vector<double>(points.size(), fill)});
  return scalars.back();
}

namespace {
bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}
}  // namespace

bool PointCloud::operator==(const PointCloud& o) const {
  if (points != o.points || normals != o.normals || bodyIds != o.bodyIds || scalars.size() != o.scalars.size()) {
    return false;
  }
  for (std::size_t i = 0; i < scalars.size(); ++i) {
    if (scalars[i].name != o.scalars[i].name || !sameBits(scalars[i].values, o.scalars[i].values)) return false;
  }
  return true;
}

void PointCloud::permute(const std::vector<std::size_t>& order) {
  auto apply = [&](auto& v) {
    if (v.empty()) return;
    auto copy = v;
    for (std::size_t i = 0; i < order.size(); ++i) v[i] = copy[order[i]];
  };
  apply(points);
  apply(normals);
  apply(bodyIds);
  for (auto& s : scalars) apply(s.values);
}

PointCloud sampleSurfaceCloud(const std::vector<BodyGeometry>& bodies, const CloudOptions& options) {
  // world-frame triangles of the selected bodies and their cumulative areas
  struct Triangle {
    Eigen::Vector3d a, b, c, normal;
    int body;
    int part;  // a compound body's part the triangle is on (−1: a one-shape body)
  };
  std::vector<Triangle> triangles;
  std::vector<double> cumulative;
  double total = 0;
  // a compound body's parts in the world: a point of one part that lies on or in another is not on the
  // union's outer surface (a face the two share) and is drawn again
  std::vector<std::vector<ConvexPolyhedron>> parts_W(bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (options.movableOnly && bodies[i].fixed) continue;
    const TriangleMesh world = bodies[i].surface_B.transformed(bodies[i].X_WB.isometry());
    std::vector<int> partOf(world.triangles.size(), -1);
    std::size_t at = 0;
    for (std::size_t p = 0; p < bodies[i].parts_B.size(); ++p) {
      parts_W[i].push_back(
          ConvexPolyhedron::fromConvexMesh(bodies[i].parts_B[p]).transformed(bodies[i].X_WB.isometry()));
      for (std::size_t t = 0; t < bodies[i].parts_B[p].triangles.size() && at < partOf.size(); ++t) {
        partOf[at++] = static_cast<int>(p);
      }
    }
    for (std::size_t t = 0; t < world.triangles.size(); ++t) {
      const double area = world.triangleArea(t);
      if (!(area > 0)) continue;
      const auto& tri = world.triangles[t];
      triangles.push_back({world.vertices[tri[0]], world.vertices[tri[1]], world.vertices[tri[2]],
                           world.triangleNormal(t), static_cast<int>(i), partOf[t]});
      total += area;
      cumulative.push_back(total);
    }
  }
  const auto shared = [&](const Triangle& tri, const Eigen::Vector3d& p) {
    if (tri.part < 0) return false;
    const auto& parts = parts_W[static_cast<std::size_t>(tri.body)];
    for (std::size_t q = 0; q < parts.size(); ++q) {
      if (static_cast<int>(q) != tri.part && parts[q].signedPlaneDistance(p) <= 1e-9 * (1 + p.norm())) return true;
    }
    return false;
  };
  if (!(total > 0)) {
    throw std::invalid_argument(options.movableOnly
                                    ? "the scene has no movable body with a surface to sample; use all bodies"
                                    : "the scene has no surface to sample");
  }
  Rng rng(options.seed);
  PointCloud cloud;
  cloud.points.reserve(options.points);
  cloud.normals.reserve(options.points);
  cloud.bodyIds.reserve(options.points);
  std::size_t drawn = 0;
  while (cloud.points.size() < options.points) {
    if (++drawn > 100 * options.points + 1000) {
      throw std::invalid_argument("the surface to sample lies almost wholly inside the bodies' own parts");
    }
    const double u = rng.uniform() * total;
    const std::size_t t = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin()),
        triangles.size() - 1);
    const Triangle& tri = triangles[t];
    // uniform on the triangle: sqrt warp of barycentric coordinates
    const double s = std::sqrt(rng.uniform());
    const double r = rng.uniform();
    const Eigen::Vector3d p = (1 - s) * tri.a + s * (1 - r) * tri.b + s * r * tri.c;
    if (shared(tri, p)) continue;
    cloud.points.push_back(p);
    cloud.normals.push_back(tri.normal);
    cloud.bodyIds.push_back(tri.body);
  }
  return cloud;
}

void shufflePoints(PointCloud& cloud, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::size_t> order(cloud.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  cloud.permute(order);
}

}  // namespace poise
