#pragma once
// k-nearest-neighbour queries over a fixed point set (PCL's k-d tree behind a small interface).
#include <Eigen/Core>
#include <memory>
#include <vector>

namespace poise {

class NearestNeighbours {
 public:
  explicit NearestNeighbours(const std::vector<Eigen::Vector3d>& points);
  ~NearestNeighbours();
  NearestNeighbours(NearestNeighbours&&) noexcept;
  NearestNeighbours& operator=(NearestNeighbours&&) noexcept;

  /// indices of the k nearest points to q, nearest first (fewer if the set is smaller)
  std::vector<int> nearest(const Eigen::Vector3d& q, int k) const;
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace poise
