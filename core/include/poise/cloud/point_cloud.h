#pragma once
// Surface point clouds: points with outward unit normals, the body they lie on, and named scalar fields.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "poise/scene/body_geometry.h"

namespace poise {

struct ScalarField {
  std::string name;            ///< e.g. "robustness" (values may be +inf)
  std::vector<double> values;  ///< one per point
};

struct PointCloud {
  std::vector<Eigen::Vector3d> points;   ///< world frame, m
  std::vector<Eigen::Vector3d> normals;  ///< outward unit normals
  std::vector<int> bodyIds;              ///< index of the body in the scene, -1 if unknown
  std::vector<ScalarField> scalars;

  std::size_t size() const { return points.size(); }
  const ScalarField* scalar(const std::string& name) const;
  ScalarField& addScalar(const std::string& name, double fill = 0);
  bool operator==(const PointCloud& o) const;  ///< exact (bitwise for finite values, inf == inf)
  /// apply a permutation: new point i is old point order[i]
  void permute(const std::vector<std::size_t>& order);
};

struct CloudOptions {
  std::size_t points = 1024;
  std::uint64_t seed = 0;
  bool movableOnly = true;  ///< scene clouds sample the movable bodies only
};

/// Area-weighted uniform samples over the surfaces of the selected bodies (world frame).
/// Throws std::invalid_argument if the selected bodies have no surface area.
PointCloud sampleSurfaceCloud(const std::vector<BodyGeometry>& bodies, const CloudOptions& options);

/// Shuffle the order of the points (used by scene variations).
void shufflePoints(PointCloud& cloud, std::uint64_t seed);

}  // namespace poise
