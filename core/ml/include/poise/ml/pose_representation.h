#pragma once
// The 9-D pose vector (docs/model.md) (position + first two rotation columns, Zhou et al. 2019) and the
// Gram–Schmidt map back to SO(3).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "poise/geometry/geometry.h"

namespace poise::ml {

using Vector9d = Eigen::Matrix<double, 9, 1>;

Vector9d toVector9(const Pose& X);
/// rotation from the 6-D part by Gram–Schmidt: b1 = a1/|a1|, b2 = unit(a2 − (b1·a2) b1), b3 = b1 × b2
Eigen::Matrix3d gramSchmidt(const Eigen::Vector3d& a1, const Eigen::Vector3d& a2);
Pose fromVector9(const Vector9d& x);

}  // namespace poise::ml
