#include "poise/ml/observation.h"

#include <algorithm>

#include "poise/base/random.h"

namespace poise::ml {

ObservationProcessor::ObservationProcessor(std::vector<Eigen::Vector3d> scene_W, std::vector<Eigen::Vector3d> object_O,
                                           const ObservationOptions& options)
    : scene_W_(std::move(scene_W)), object_O_(std::move(object_O)), options_(options), index_(scene_W_) {
  std::vector<std::size_t> all(object_O_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (options_.queryPoints > 0 && options_.queryPoints < all.size()) {
    Rng rng(mix64(options_.seed ^ 0x5155455259ULL));
    for (std::size_t i = all.size(); i > 1; --i) std::swap(all[i - 1], all[rng.below(i)]);
    all.resize(options_.queryPoints);
    std::sort(all.begin(), all.end());
  }
  // queried in spatial (Morton) order, which the k-d tree answers faster; the context is their union, so the
  // order does not change it
  std::vector<Eigen::Vector3d> at;
  for (std::size_t q : all) at.push_back(object_O_[q]);
  for (std::size_t j : mortonOrder(at)) queries_.push_back(all[j]);
}

Observation ObservationProcessor::observe(const Pose& X_WO) const {
  Observation obs;
  const Eigen::Isometry3d X = X_WO.isometry();
  std::vector<Eigen::Vector3d> object_W;
  object_W.reserve(object_O_.size());
  obs.object_C.reserve(object_O_.size());
  for (const auto& p : object_O_) object_W.push_back(X * p);
  // the union of every query point's k nearest scene points (or the whole scene)
  std::vector<char> used(scene_W_.size(), options_.global ? 1 : 0);
  if (!options_.global) {
    std::vector<int> knn;
    for (std::size_t q : queries_) {
      index_.nearest(object_W[q], options_.k, knn);
      for (int i : knn) used[static_cast<std::size_t>(i)] = 1;
    }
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
  obs.context_C.reserve(obs.contextIndices.size());
  for (int i : obs.contextIndices) obs.centroid_W += scene_W_[static_cast<std::size_t>(i)];
  if (!obs.contextIndices.empty()) obs.centroid_W /= static_cast<double>(obs.contextIndices.size());
  for (int i : obs.contextIndices) obs.context_C.push_back(scene_W_[static_cast<std::size_t>(i)] - obs.centroid_W);
  for (const auto& p : object_W) obs.object_C.push_back(p - obs.centroid_W);
  obs.X_CO = X_WO;
  obs.X_CO.position -= obs.centroid_W;
  return obs;
}

}  // namespace poise::ml
