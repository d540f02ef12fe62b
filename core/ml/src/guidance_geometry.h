#pragma once
// Geometry the guidance's penetration term, the corrections and the sampler share (internal to poise_ml).
#include <cstddef>
#include <limits>

#include "poise/ml/guidance.h"

namespace poise::ml::internal {

// a 9-D vector in normalised units (position / scale) in metres
inline Vector9d inMetres(Vector9d v, double scale) {
  v.head<3>() *= scale;
  return v;
}

// signed distance of q to a convex body: the largest n·q − d over its face planes (negative inside) and the
// face that attains it; the scan stops once the value exceeds `stopAbove`, which it then only bounds below
inline double planeDistance(const ConvexPlanes& body, const Eigen::Vector3d& q, double stopAbove, std::size_t& face) {
  face = 0;
  double sd = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < body.normals.size() && sd <= stopAbove; ++f) {
    const double v = body.normals[f].dot(q) - body.offsets[f];
    if (v > sd) sd = v, face = f;
  }
  return sd;
}

}  // namespace poise::ml::internal
