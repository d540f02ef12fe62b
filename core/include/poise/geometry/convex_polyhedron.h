#pragma once
// Convex polyhedra with planar polygon faces, the shape statics works with (boxes; hulls of meshes).
#include <Eigen/Core>
#include <vector>

#include "poise/geometry/geometry.h"

namespace poise {

/// A planar convex face: vertex indices counter-clockwise seen from outside, outward unit normal,
/// plane n·x = offset.
struct PolygonFace {
  std::vector<int> vertices;
  Eigen::Vector3d normal;
  double offset = 0;
};

struct ConvexPolyhedron {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<PolygonFace> faces;

  /// Merges the coplanar triangles of a closed convex triangle mesh (e.g. a hull) into polygon faces.
  static ConvexPolyhedron fromConvexMesh(const TriangleMesh& mesh);
  ConvexPolyhedron transformed(const Eigen::Isometry3d& X) const;
  /// signed distance of p to the plane of face f (positive outside)
  double planeDistance(std::size_t f, const Eigen::Vector3d& p) const {
    return faces[f].normal.dot(p) - faces[f].offset;
  }
  /// max over faces of planeDistance: <= 0 inside, > 0 outside (a lower bound of the distance outside)
  double signedPlaneDistance(const Eigen::Vector3d& p) const;
  Aabb bounds() const;
};

}  // namespace poise
