#pragma once
// Observation processing at every denoising step (docs/model.md, "critical" in the paper): condition updating
// (the object cloud under the current pose estimate), KNN local scene context, and centring on the
// context's centroid — the pose position is centred too.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "poise/cloud/nearest_neighbours.h"
#include "poise/geometry/geometry.h"

namespace poise::ml {

struct ObservationOptions {
  int k = 16;                    ///< nearest scene points per query point
  std::size_t queryPoints = 0;   ///< object points used as KNN queries (a fixed seeded subset; 0 = all)
  bool global = false;           ///< context = the whole scene cloud (capped) instead of the KNN union
  std::size_t maxContext = 512;  ///< cap on |Ŝ| (deterministic subsample)
  std::uint64_t seed = 0;        ///< for that subsample
};

struct Observation {
  std::vector<int> contextIndices;                       ///< Ŝ as indices into the scene cloud, ascending
  std::vector<Eigen::Vector3d> context_C;                ///< Ŝ − c̄
  std::vector<Eigen::Vector3d> object_C;                 ///< X̂ O − c̄
  Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();  ///< c̄
  Pose X_CO;                                             ///< the pose with its position centred (X̂ shifted by −c̄)
};

class ObservationProcessor {
 public:
  /// scene cloud (world frame) and object cloud (object frame O)
  ObservationProcessor(std::vector<Eigen::Vector3d> scene_W, std::vector<Eigen::Vector3d> object_O,
                       const ObservationOptions& options = {});
  Observation observe(const Pose& X_WO) const;

 private:
  std::vector<Eigen::Vector3d> scene_W_, object_O_;
  std::vector<std::size_t> queries_;  // indices into object_O_
  ObservationOptions options_;
  NearestNeighbours index_;
};

}  // namespace poise::ml
