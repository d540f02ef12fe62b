#pragma once
// Exact k-nearest-neighbour queries over a fixed point set: a k-d tree in double precision, built once,
// queried without allocation (the guidance loss asks ~10⁴ queries per denoising step).
// Ties in distance are broken by the smaller index, so results do not depend on the tree's layout.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace poise {

class NearestNeighbours {
 public:
  explicit NearestNeighbours(const std::vector<Eigen::Vector3d>& points);

  /// indices of the k nearest points to q, nearest first (fewer if the set is smaller)
  std::vector<int> nearest(const Eigen::Vector3d& q, int k) const;
  /// the same into `out`, reusing its storage, restricted to points at most maxDistance from q: the k
  /// nearest of those (fewer if fewer lie that close; min(k, size()) without a radius) — the k nearest
  /// overall less those farther than maxDistance, in the same order. Queries made in spatial order
  /// (e.g. mortonOrder) run ~20 % faster than in random order (the same tree paths stay in cache).
  void nearest(const Eigen::Vector3d& q, int k, std::vector<int>& out,
               double maxDistance = std::numeric_limits<double>::infinity()) const;
  std::size_t size() const { return index_.size(); }

 private:
  struct Node {
    double split = 0;        // inner node: the splitting coordinate value
    std::int32_t axis = -1;  // -1 = leaf
    std::int32_t right = 0;  // inner node: index of the right child (the left one follows this node)
    std::int32_t begin = 0;  // leaf: range into points_/index_
    std::int32_t end = 0;
  };
  std::int32_t build(std::int32_t begin, std::int32_t end);
  struct Heap;
  void search(std::int32_t node, const double* q, Heap& heap, double* offset, double distance2) const;

  std::vector<double> points_;  // xyz per point, in tree order
  std::vector<double> xs_, ys_, zs_;  // the same per coordinate, padded by kLeafSize points at 1e300
  std::vector<int> index_;      // tree order -> original index
  std::vector<int> slot_;       // original index -> tree order
  std::vector<Node> nodes_;
};

/// Indices of `points` in Morton (Z-curve) order over their bounding box (10 bits per axis), ties by index:
/// consecutive points are close, so queries made along that order reuse the same tree paths.
std::vector<std::size_t> mortonOrder(const std::vector<Eigen::Vector3d>& points);

}  // namespace poise
