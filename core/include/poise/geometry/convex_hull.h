#pragma once
// Convex hull of a point set (Qhull), as an outward-oriented closed triangle mesh; convex hulls and polygon
// distances in the plane.
#include <Eigen/Core>
#include <vector>

#include "poise/geometry/geometry.h"

namespace poise {

/// Throws std::invalid_argument when the points span no volume (fewer than 4, coplanar, collinear).
TriangleMesh convexHull(const std::vector<Eigen::Vector3d>& points);

/// The convex hull of points in the plane, counter-clockwise (Andrew's monotone chain): a point whose turn
/// from the last two (their cross product) is at most `tolerance` is dropped, so collinear points are at 0;
/// fewer than 3 points come back sorted by x, then y.
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points, double tolerance = 0);

/// Signed distance of q inside a convex polygon (counter-clockwise, as convexHull2d gives; one or two points
/// are a point or a segment, which nothing is inside): its distance to the nearest edge when inside, minus
/// its distance to the polygon outside. `nearest`, when given, gets the polygon's point nearest to q (q
/// itself inside). The polygon must not be empty.
double insideConvexPolygon(const std::vector<Eigen::Vector2d>& polygon, const Eigen::Vector2d& q,
                           Eigen::Vector2d* nearest = nullptr);

}  // namespace poise
