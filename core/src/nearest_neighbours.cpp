#include "poise/nearest_neighbours.h"

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

namespace poise {

struct NearestNeighbours::Impl {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud{new pcl::PointCloud<pcl::PointXYZ>};
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
};

NearestNeighbours::NearestNeighbours(const std::vector<Eigen::Vector3d>& points) : impl_(std::make_unique<Impl>()) {
  impl_->cloud->reserve(points.size());
  for (const auto& p : points) {
    impl_->cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                          static_cast<float>(p.z())));
  }
  if (!points.empty()) impl_->tree.setInputCloud(impl_->cloud);
}

NearestNeighbours::~NearestNeighbours() = default;
NearestNeighbours::NearestNeighbours(NearestNeighbours&&) noexcept = default;
NearestNeighbours& NearestNeighbours::operator=(NearestNeighbours&&) noexcept = default;

std::vector<int> NearestNeighbours::nearest(const Eigen::Vector3d& q, int k) const {
  if (impl_->cloud->empty() || k <= 0) return {};
  k = std::min<int>(k, static_cast<int>(impl_->cloud->size()));
  std::vector<int> indices(static_cast<std::size_t>(k));
  std::vector<float> distances(static_cast<std::size_t>(k));
  const pcl::PointXYZ query(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
  const int found = impl_->tree.nearestKSearch(query, k, indices, distances);
  indices.resize(static_cast<std::size_t>(std::max(found, 0)));
  return indices;
}

std::size_t NearestNeighbours::size() const { return impl_->cloud->size(); }

}  // namespace poise
