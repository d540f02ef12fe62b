#pragma once
// Exact k-nearest-neighbour queries over a fixed point set: a k-d tree in double precision, built once,
// queried without allocation (the guidance loss asks ~10⁴ queries per denoising step).
// Ties in distance are broken by the smaller index, so results do not depend on the tree's layout.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace poise {

class NearestNeighbours {
 public:
  explicit NearestNeighbours(const std::vector<Eigen::Vector3d>& points);

  /// indices of the k nearest points to q, nearest first (fewer if the set is smaller)
  std::vector<int> nearest(const Eigen::Vector3d& q, int k) const;
  /// the same into `out` (min(k, size()) of them), reusing its storage. Queries made in spatial order
  /// (e.g. mortonOrder) run faster than in random order (the same tree paths stay in cache).
  void nearest(const Eigen::Vector3d& q, int k, std::vector<int>& out) const;
  /// the k nearest of the points at most maxDistance from q (fewer if fewer lie that close; none for a
  /// negative radius) into `out`: the k nearest overall less those farther than maxDistance, in the same
  /// order. The search prunes at the radius from the start.
  void nearestWithin(const Eigen::Vector3d& q, int k, double maxDistance, std::vector<int>& out) const;
  std::size_t size() const { return index_.size(); }

 private:
  struct Node {
    double split = 0;        // inner node: the splitting coordinate value
    std::int32_t axis = -1;  // -1 = leaf
    std::int32_t right = 0;  // inner node: index of the right child (the left one follows this node)
    std::int32_t begin = 0;  // leaf: range into xs_/ys_/zs_/index_
    std::int32_t end = 0;
  };
  std::int32_t build(const std::vector<Eigen::Vector3d>& points, std::int32_t begin, std::int32_t end);
  struct Heap;
  void search(std::int32_t node, const double* q, Heap& heap, double* offset, double distance2) const;

  std::vector<double> xs_, ys_, zs_;  // coordinates in tree order, padded by kLeafSize points at 1e300
  std::vector<int> index_;            // tree order -> original index
  std::vector<Node> nodes_;
};

/// Indices of `points` in Morton (Z-curve) order over their bounding box (10 bits per axis), ties by index:
/// consecutive points are close, so queries made along that order reuse the same tree paths.
std::vector<std::size_t> mortonOrder(const std::vector<Eigen::Vector3d>& points);

}  // namespace poise
