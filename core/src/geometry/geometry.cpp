#include "poise/geometry/geometry.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace poise {

Eigen::Isometry3d Pose::isometry() const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = orientation.normalized().toRotationMatrix();
  X.translation() = position;
  return X;
}

Pose Pose::fromIsometry(const Eigen::Isometry3d& X) {
  Pose p;
  p.position = X.translation();
  p.orientation = Eigen::Quaterniond(X.linear()).normalized();
  return p;
}

Pose Pose::operator*(const Pose& o) const {
  Pose r;
  r.orientation = (orientation * o.orientation).normalized();
  r.position = position + orientation * o.position;
  return r;
}

Eigen::Vector3d Pose::operator*(const Eigen::Vector3d& p) const { return position + orientation * p; }

bool Pose::operator==(const Pose& o) const {
  return position == o.position && orientation.coeffs() == o.orientation.coeffs();
}

QuaternionNorm normalizeQuaternion(double x, double y, double z, double w) {
  QuaternionNorm q;
  const double largest = std::max({std::abs(x), std::abs(y), std::abs(z), std::abs(w)});
  if (!(largest > 0)) return q;  // zero (or not finite: the callers check finiteness first)
  Eigen::Vector4d c(x / largest, y / largest, z / largest, w / largest);  // the largest is ±1: no overflow
  const double scaled = c.norm();                                         // in [1, 2]
  q.norm = largest * scaled;
  c /= scaled;
  q.unit = Eigen::Quaterniond(c[3], c[0], c[1], c[2]);
  return q;
}

DirectionNorm normalizeDirection(const Eigen::Vector3d& v) {
  DirectionNorm d;
  const double largest = v.cwiseAbs().maxCoeff();
  if (!(largest > 0)) return d;
  const Eigen::Vector3d c = v / largest;
  const double scaled = c.norm();  // in [1, sqrt(3)]
  d.norm = largest * scaled;
  d.unit = c / scaled;
  return d;
}

Eigen::Quaterniond quaternionFromRpyDegrees(const Eigen::Vector3d& rpy_deg) {
  const Eigen::Vector3d r = rpy_deg * (M_PI / 180.0);
  return Eigen::Quaterniond(Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d rpyDegreesFromQuaternion(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin p
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  double roll, yaw;
  if (std::abs(R(2, 0)) < 1 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: put everything in yaw
    roll = 0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return Eigen::Vector3d(roll, pitch, yaw) * (180.0 / M_PI);
}

double TriangleMesh::triangleArea(std::size_t t) const {
  const auto& tri = triangles[t];
  return 0.5 * (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]).norm();
}

Eigen::Vector3d TriangleMesh::triangleNormal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Eigen::Vector3d n = (vertices[tri[1]] - vertices[tri[0]]).cross(vertices[tri[2]] - vertices[tri[0]]);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

double TriangleMesh::area() const {
  double a = 0;
  for (std::size_t t = 0; t < triangles.size(); ++t) a += triangleArea(t);
  return a;
}

double TriangleMesh::signedVolume() const {
  double v = 0;
  for (const auto& tri : triangles) v += vertices[tri[0]].dot(vertices[tri[1]].cross(vertices[tri[2]]));
  return v / 6.0;
}

TriangleMesh TriangleMesh::transformed(const Eigen::Isometry3d& X) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = X * v;
  return out;
}

TriangleMesh TriangleMesh::scaled(const Eigen::Vector3d& s) const {
  TriangleMesh out = *this;
  for (auto& v : out.vertices) v = v.cwiseProduct(s);
  if (s.x() * s.y() * s.z() < 0) {
    for (auto& t : out.triangles) std::swap(t[1], t[2]);
  }
  return out;
}

void Aabb::extend(const Eigen::Vector3d& p) {
  min = min.cwiseMin(p);
  max = max.cwiseMax(p);
}

void Aabb::extend(const Aabb& b) {
  if (!b.valid()) return;
  min = min.cwiseMin(b.min);
  max = max.cwiseMax(b.max);
}

Aabb boundingBox(const TriangleMesh& mesh) {
  Aabb b;
  for (const auto& v : mesh.vertices) b.extend(v);
  return b;
}

TriangleMesh boxMesh(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  }
  // two outward triangles per face (vertex index bits: x=1, y=2, z=4)
  m.triangles = {{0, 2, 3}, {0, 3, 1},   // -z
                 {4, 5, 7}, {4, 7, 6},   // +z
                 {0, 1, 5}, {0, 5, 4},   // -y
                 {2, 6, 7}, {2, 7, 3},   // +y
                 {0, 4, 6}, {0, 6, 2},   // -x
                 {1, 3, 7}, {1, 7, 5}};  // +x
  return m;
}

MeshTopology analyseTopology(const TriangleMesh& mesh, double area_epsilon) {
  MeshTopology topo;
  std::map<std::pair<int, int>, int> edgeUse;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (mesh.triangleArea(t) <= area_epsilon) ++topo.degenerateTriangles;
    const auto& tri = mesh.triangles[t];
    for (int e = 0; e < 3; ++e) {
      int a = tri[e], b = tri[(e + 1) % 3];
      if (a > b) std::swap(a, b);
      ++edgeUse[{a, b}];
    }
  }
  for (const auto& [edge, count] : edgeUse) {
    if (count == 1) ++topo.boundaryEdges;
    if (count > 2) ++topo.nonManifoldEdges;
  }
  return topo;
}

}  // namespace poise
