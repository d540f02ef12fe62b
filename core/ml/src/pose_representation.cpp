#include "poise/ml/pose_representation.h"

namespace poise::ml {

Vector9d toVector9(const Pose& X) {
  const Eigen::Matrix3d R = X.orientation.normalized().toRotationMatrix();
  Vector9d x;
  x << X.position, R.col(0), R.col(1);
  return x;
}

Eigen::Matrix3d gramSchmidt(const Eigen::Vector3d& a1, const Eigen::Vector3d& a2) {
  Eigen::Matrix3d R;
  const Eigen::Vector3d b1 = a1.normalized();
  const Eigen::Vector3d b2 = (a2 - b1.dot(a2) * b1).normalized();
  R << b1, b2, b1.cross(b2);
  return R;
}

Pose fromVector9(const Vector9d& x) {
  Pose X;
  X.position = x.head<3>();
  X.orientation = Eigen::Quaterniond(gramSchmidt(x.segment<3>(3), x.segment<3>(6))).normalized();
  return X;
}

}  // namespace poise::ml
