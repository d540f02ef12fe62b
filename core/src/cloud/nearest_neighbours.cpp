#include "poise/cloud/nearest_neighbours.h"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>

namespace poise {
namespace {
// leaves of up to 16 points, each scanned as one fixed-length (vectorised) loop: the fastest leaf size for
// the guidance's queries (docs/performance.md)
constexpr std::int32_t kLeafSize = 16;
}  // namespace

// the k best (squared distance, original index) so far, kept sorted ascending: for the small k used here an
// insertion shift beats a binary heap
struct NearestNeighbours::Heap {
  std::pair<double, int>* data;
  int capacity;
  int size = 0;
  double limit = std::numeric_limits<double>::infinity();  // the squared search radius
  double bound() const { return size < capacity ? limit : data[size - 1].first; }
  void offer(double d2, int index) {
    const std::pair<double, int> item{d2, index};
    int i = size;
    if (size < capacity) {
      ++size;
    } else if (item < data[size - 1]) {
      --i;
    } else {
      return;
    }
    while (i > 0 && item < data[i - 1]) {
      data[i] = data[i - 1];
      --i;
    }
    data[i] = item;
  }
};

NearestNeighbours::NearestNeighbours(const std::vector<Eigen::Vector3d>& points) {
  index_.resize(points.size());
  std::iota(index_.begin(), index_.end(), 0);
  if (!points.empty()) build(points, 0, static_cast<std::int32_t>(points.size()));
  // the coordinates in tree order, one array per axis, padded by a leaf of far points, for the leaf scans
  for (auto* a : {&xs_, &ys_, &zs_}) a->assign(index_.size() + kLeafSize, 1e300);
  for (std::size_t i = 0; i < index_.size(); ++i) {
    const auto& p = points[static_cast<std::size_t>(index_[i])];
    xs_[i] = p.x();
    ys_[i] = p.y();
    zs_[i] = p.z();
  }
}

std::int32_t NearestNeighbours::build(const std::vector<Eigen::Vector3d>& points, std::int32_t begin,
                                      std::int32_t end) {
  const auto self = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({});
  if (end - begin <= kLeafSize) {
    nodes_[static_cast<std::size_t>(self)].begin = begin;
    nodes_[static_cast<std::size_t>(self)].end = end;
    return self;
  }
  // split the widest extent at the median
  const auto coord = [&](int original, int axis) { return points[static_cast<std::size_t>(original)][axis]; };
  std::array<double, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::int32_t i = begin; i < end; ++i) {
    for (int k = 0; k < 3; ++k) {
      lo[static_cast<std::size_t>(k)] =
          std::min(lo[static_cast<std::size_t>(k)], coord(index_[static_cast<std::size_t>(i)], k));
      hi[static_cast<std::size_t>(k)] =
          std::max(hi[static_cast<std::size_t>(k)], coord(index_[static_cast<std::size_t>(i)], k));
    }
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (hi[static_cast<std::size_t>(k)] - lo[static_cast<std::size_t>(k)] >
        hi[static_cast<std::size_t>(axis)] - lo[static_cast<std::size_t>(axis)])
      axis = k;
  }
  const std::int32_t mid = begin + (end - begin) / 2;
  std::nth_element(index_.begin() + begin, index_.begin() + mid, index_.begin() + end,
                   [&](int a, int b) { return coord(a, axis) < coord(b, axis); });
  const double split = coord(index_[static_cast<std::size_t>(mid)], axis);
  build(points, begin, mid);  // left child = self + 1; its points all have coordinate <= split
  const std::int32_t right = build(points, mid, end);
  Node& node = nodes_[static_cast<std::size_t>(self)];
  node.axis = axis;
  node.split = split;
  node.right = right;
  return self;
}

void NearestNeighbours::search(std::int32_t n, const double* q, Heap& heap, double* offset, double distance2) const {
  const Node& node = nodes_[static_cast<std::size_t>(n)];
  if (node.axis < 0) {
    // the whole leaf's distances first (fixed length: the compiler vectorises it), then the offers
    const std::size_t b = static_cast<std::size_t>(node.begin);
    const double *xs = &xs_[b], *ys = &ys_[b], *zs = &zs_[b];
    double d2[kLeafSize];
    for (int i = 0; i < kLeafSize; ++i) {
      const double dx = xs[i] - q[0], dy = ys[i] - q[1], dz = zs[i] - q[2];
      d2[i] = dx * dx + dy * dy + dz * dz;
    }
    double bound = heap.bound();
    for (int i = 0; i < node.end - node.begin; ++i) {
      if (d2[i] > bound) continue;
      heap.offer(d2[i], index_[b + static_cast<std::size_t>(i)]);
      bound = heap.bound();
    }
    return;
  }
  const double delta = q[node.axis] - node.split;
  const std::int32_t nearSide = delta <= 0 ? n + 1 : node.right;
  const std::int32_t farSide = delta <= 0 ? node.right : n + 1;
  search(nearSide, q, heap, offset, distance2);
  // the far side's cell lies at least distance2 − offset[axis]² + delta² from q (its offset along this axis
  // becomes delta, the others stay: Arya & Mount's incremental distance, tighter than the split plane's
  // distance alone); <= keeps equal-distance points reachable, so ties resolve by index exactly
  const double previous = offset[node.axis];
  const double farDistance2 = distance2 - previous * previous + delta * delta;
  // rounded another way than a point's own squared distance: a relative slack of 1e−12 keeps a point that
  // ties the k-th distance to the last bit reachable
  if (farDistance2 <= heap.bound() * (1 + 1e-12)) {
    offset[node.axis] = delta;
    search(farSide, q, heap, offset, farDistance2);
    offset[node.axis] = previous;
  }
}

void NearestNeighbours::nearest(const Eigen::Vector3d& q, int k, std::vector<int>& out) const {
  nearestWithin(q, k, std::numeric_limits<double>::infinity(), out);
}

void NearestNeighbours::nearestWithin(const Eigen::Vector3d& q, int k, double maxDistance,
                                      std::vector<int>& out) const {
  k = std::max(0, std::min<int>(k, static_cast<int>(index_.size())));
  if (k == 0 || !(maxDistance >= 0)) {  // nothing asked, or a negative (or NaN) radius: nothing within it
    out.clear();
    return;
  }
  constexpr int kStack = 64;
  std::array<std::pair<double, int>, kStack> local;
  std::vector<std::pair<double, int>> large;
  if (k > kStack) large.resize(static_cast<std::size_t>(k));
  Heap heap{k > kStack ? large.data() : local.data(), k};
  // a radius prunes from the start (many of the guidance's queries have fewer than k points inside it)
  if (maxDistance < std::numeric_limits<double>::infinity()) heap.limit = maxDistance * maxDistance;
  const double query[3] = {q.x(), q.y(), q.z()};
  double offset[3] = {0, 0, 0};  // per axis, q's distance to the current cell (0: inside its range)
  search(0, query, heap, offset, 0.0);
  out.resize(static_cast<std::size_t>(heap.size));
  for (int i = 0; i < heap.size; ++i) out[static_cast<std::size_t>(i)] = heap.data[i].second;
}

std::vector<std::size_t> mortonOrder(const std::vector<Eigen::Vector3d>& points) {
  std::vector<std::pair<std::uint64_t, std::size_t>> keyed;
  if (!points.empty()) {
    Eigen::Vector3d lo = points.front(), hi = points.front();
    for (const auto& p : points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const Eigen::Vector3d extent = (hi - lo).cwiseMax(1e-12);
    for (std::size_t j = 0; j < points.size(); ++j) {
      const Eigen::Vector3d u = (points[j] - lo).cwiseQuotient(extent) * 1023.0;
      const std::uint64_t c[3] = {static_cast<std::uint64_t>(u.x()), static_cast<std::uint64_t>(u.y()),
                                  static_cast<std::uint64_t>(u.z())};
      std::uint64_t code = 0;
      for (int bit = 9; bit >= 0; --bit) {
        for (int a = 0; a < 3; ++a) code = (code << 1) | ((c[a] >> bit) & 1U);
      }
      keyed.push_back({code, j});
    }
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::size_t> order;
  order.reserve(keyed.size());
  for (const auto& kv : keyed) order.push_back(kv.second);
  return order;
}

std::vector<int> NearestNeighbours::nearest(const Eigen::Vector3d& q, int k) const {
  std::vector<int> out;
  nearest(q, k, out);
  return out;
}

}  // namespace poise
