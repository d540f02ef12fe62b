#include "poise/ml/observation.h"

#include <algorithm>

#include "poise/random.h"

namespace poise::ml {

ObservationProcessor::ObservationProcessor(std::vector<Eigen::Vector3d> scene_W, std::vector<Eigen::Vector3d> object_O,
                                           const ObservationOptions& options)
    : scene_W_(std::move(scene_W)), object_O_(std::move(object_O)), options_(options), index_(scene_W_) {}

Observation ObservationProcessor::observe(const Pose& X_WO) const {
  Observation obs;
  const Eigen::Isometry3d X = X_WO.isometry();
  std::vector<Eigen::Vector3d> object_W;
  object_W.reserve(object_O_.size());
  for (const auto& p : object_O_) object_W.push_back(X * p);
  // the union of every transformed object point's k nearest scene points
  std::vector<char> used(scene_W_.size(), 0);
  for (const auto& p : object_W) {
    for (int i : index_.nearest(p, options_.k)) used[static_cast<std::size_t>(i)] = 1;
  }
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (used[i]) obs.contextIndices.push_back(static_cast<int>(i));
  }
  if (obs.contextIndices.size() > options_.maxContext) {
    Rng rng(options_.seed);
    for (std::size_t i = obs.contextIndices.size(); i > 1; --i) {
      std::swap(obs.contextIndices[i - 1], obs.contextIndices[rng.below(i)]);
    }
    obs.contextIndices.resize(options_.maxContext);
    std::sort(obs.contextIndices.begin(), obs.contextIndices.end());
  }
  for (int i : obs.contextIndices) obs.centroid_W += scene_W_[static_cast<std::size_t>(i)];
  if (!obs.contextIndices.empty()) obs.centroid_W /= static_cast<double>(obs.contextIndices.size());
  for (int i : obs.contextIndices) obs.context_C.push_back(scene_W_[static_cast<std::size_t>(i)] - obs.centroid_W);
  for (const auto& p : object_W) obs.object_C.push_back(p - obs.centroid_W);
  obs.X_CO = X_WO;
  obs.X_CO.position -= obs.centroid_W;
  return obs;
}

}  // namespace poise::ml
