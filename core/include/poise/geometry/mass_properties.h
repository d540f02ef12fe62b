#pragma once
// Mass properties of homogeneous solids: volume, centre of mass, inertia.
#include <Eigen/Core>
#include <vector>

#include "poise/geometry/geometry.h"

namespace poise {

/// Mass properties in the body frame B. Inertia is about the centre of mass, axes of B.
struct MassProperties {
  double volume = 0;                                       ///< m^3
  double mass = 0;                                         ///< kg
  Eigen::Vector3d centerOfMass = Eigen::Vector3d::Zero();  ///< p_BBcm, m
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();       ///< I_Bcm, kg m^2
};

/// Box of full size `size` centred at the origin with the given density (kg/m^3).
MassProperties boxMassProperties(const Eigen::Vector3d& size, double density);

/// Closed, outward-oriented triangle mesh (divergence theorem, exact for polyhedra).
/// Throws std::invalid_argument if the enclosed volume is not positive.
MassProperties meshMassProperties(const TriangleMesh& mesh, double density);

/// Same properties rescaled to a total mass (density = mass / volume).
MassProperties withMass(MassProperties props, double mass);

/// The properties of a rigid union of parts that do not overlap, all in one frame: volumes and masses add,
/// the centre of mass is the mass-weighted mean, the inertias move to it (parallel axes).
MassProperties combinedMassProperties(const std::vector<MassProperties>& parts);

}  // namespace poise
