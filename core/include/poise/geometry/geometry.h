#pragma once
// Basic geometry: poses, triangle meshes, axis-aligned boxes. SI units, z up.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <vector>

namespace poise {

/// A rigid transform. X_AB is the pose of frame B in frame A: p_A = X_AB * p_B.
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               ///< p_ABo in metres
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< R_AB, unit quaternion

  Eigen::Isometry3d isometry() const;
  static Pose fromIsometry(const Eigen::Isometry3d& X);
  Pose operator*(const Pose& other) const;  ///< composition X_AC = X_AB * X_BC
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const;
  bool operator==(const Pose& o) const;
};

/// A quaternion given as x, y, z, w at any scale, and its norm: the components are divided by the largest
/// first, so that neither the norm nor the unit quaternion overflows or underflows (4.66e307, 1.7e308 has
/// norm 1.8e308, beyond a double: `norm` is then +inf, `unit` still exact). `unit` is meaningful when `norm`
/// is above 0; every component must be finite.
struct QuaternionNorm {
  Eigen::Quaterniond unit = Eigen::Quaterniond::Identity();
  double norm = 0;
};
QuaternionNorm normalizeQuaternion(double x, double y, double z, double w);

/// The same for a direction (finite components): `unit` along v and v's norm (+inf past a double's range).
struct DirectionNorm {
  Eigen::Vector3d unit = Eigen::Vector3d::Zero();
  double norm = 0;
};
DirectionNorm normalizeDirection(const Eigen::Vector3d& v);

/// Rotation from roll, pitch, yaw in degrees: R = Rz(yaw) * Ry(pitch) * Rx(roll) (extrinsic x, y, z).
Eigen::Quaterniond quaternionFromRpyDegrees(const Eigen::Vector3d& rpy_deg);
/// Inverse of quaternionFromRpyDegrees (pitch in [-90, 90]).
Eigen::Vector3d rpyDegreesFromQuaternion(const Eigen::Quaterniond& q);

/// An indexed triangle mesh; triangles are counter-clockwise seen from outside (outward normals).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;

  bool empty() const { return triangles.empty(); }
  double area() const;
  /// signed volume by the divergence theorem (positive for a closed outward-oriented mesh)
  double signedVolume() const;
  Eigen::Vector3d triangleNormal(std::size_t t) const;  ///< unit normal, zero for degenerate triangles
  double triangleArea(std::size_t t) const;
  TriangleMesh transformed(const Eigen::Isometry3d& X) const;
  TriangleMesh scaled(const Eigen::Vector3d& s) const;  ///< flips winding when the scale is a reflection
};

/// Axis-aligned bounding box.
struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Eigen::Vector3d& p);
  void extend(const Aabb& b);
  bool valid() const { return (min.array() <= max.array()).all(); }
  Eigen::Vector3d size() const { return max - min; }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};
Aabb boundingBox(const TriangleMesh& mesh);

/// The 12-triangle surface of a box of full size `size` centred at the origin.
TriangleMesh boxMesh(const Eigen::Vector3d& size);

/// Topology facts about a mesh, for import checks.
struct MeshTopology {
  std::size_t boundaryEdges = 0;        ///< edges used by exactly one triangle (open mesh)
  std::size_t nonManifoldEdges = 0;     ///< edges used by more than two triangles
  std::size_t degenerateTriangles = 0;  ///< zero-area triangles
  bool closed() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
};
MeshTopology analyseTopology(const TriangleMesh& mesh, double area_epsilon = 1e-14);

}  // namespace poise
