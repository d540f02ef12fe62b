#pragma once
// Convex hull of a point set (Qhull), as an outward-oriented closed triangle mesh.
#include <Eigen/Core>
#include <vector>

#include "poise/geometry.h"

namespace poise {

/// Throws std::invalid_argument when the points span no volume (fewer than 4, coplanar, collinear).
TriangleMesh convexHull(const std::vector<Eigen::Vector3d>& points);

}  // namespace poise
