#include "poise/geometry/mass_properties.h"

#include <stdexcept>

namespace poise {

MassProperties boxMassProperties(const Eigen::Vector3d& size, double density) {
  MassProperties p;
  p.volume = size.prod();
  p.mass = density * p.volume;
  const Eigen::Vector3d s2 = size.cwiseProduct(size);
  p.inertia.diagonal() << s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y();
  p.inertia *= p.mass / 12.0;
  return p;
}

// Volume integrals of 1, x, y, z, x^2, y^2, z^2, xy, yz, zx over a closed polyhedron by the divergence
// theorem, summed triangle by triangle (D. Eberly, "Polyhedral Mass Properties (Revisited)", 2002).
MassProperties meshMassProperties(const TriangleMesh& mesh, double density) {
  double integral[10] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
  auto subexpressions = [](double w0, double w1, double w2, double& f1, double& f2, double& f3, double& g0, double& g1,
                           double& g2) {
    const double temp0 = w0 + w1;
    f1 = temp0 + w2;
    const double temp1 = w0 * w0;
    const double temp2 = temp1 + w1 * temp0;
    f2 = temp2 + w2 * f1;
    f3 = w0 * temp1 + w1 * temp2 + w2 * f2;
    g0 = f2 + w0 * (f1 + w0);
    g1 = f2 + w1 * (f1 + w1);
    g2 = f2 + w2 * (f1 + w2);
  };
  for (const auto& tri : mesh.triangles) {
    const Eigen::Vector3d& p0 = mesh.vertices[tri[0]];
    const Eigen::Vector3d& p1 = mesh.vertices[tri[1]];
    const Eigen::Vector3d& p2 = mesh.vertices[tri[2]];
    const Eigen::Vector3d d = (p1 - p0).cross(p2 - p0);
    double f1x, f2x, f3x, g0x, g1x, g2x, f1y, f2y, f3y, g0y, g1y, g2y, f1z, f2z, f3z, g0z, g1z, g2z;
    subexpressions(p0.x(), p1.x(), p2.x(), f1x, f2x, f3x, g0x, g1x, g2x);
    subexpressions(p0.y(), p1.y(), p2.y(), f1y, f2y, f3y, g0y, g1y, g2y);
    subexpressions(p0.z(), p1.z(), p2.z(), f1z, f2z, f3z, g0z, g1z, g2z);
    integral[0] += d.x() * f1x;
    integral[1] += d.x() * f2x;
    integral[2] += d.y() * f2y;
    integral[3] += d.z() * f2z;
    integral[4] += d.x() * f3x;
    integral[5] += d.y() * f3y;
    integral[6] += d.z() * f3z;
    integral[7] += d.x() * (p0.y() * g0x + p1.y() * g1x + p2.y() * g2x);
    integral[8] += d.y() * (p0.z() * g0y + p1.z() * g1y + p2.z() * g2y);
    integral[9] += d.z() * (p0.x() * g0z + p1.x() * g1z + p2.x() * g2z);
  }
  integral[0] /= 6.0;
  for (int i = 1; i <= 3; ++i) integral[i] /= 24.0;
  for (int i = 4; i <= 6; ++i) integral[i] /= 60.0;
  for (int i = 7; i <= 9; ++i) integral[i] /= 120.0;

  MassProperties p;
  p.volume = integral[0];
  if (!(p.volume > 0)) {
    throw std::invalid_argument("mesh encloses no positive volume (got " + std::to_string(p.volume) +
                                " m^3): it is open, degenerate or oriented inward");
  }
  const Eigen::Vector3d c = Eigen::Vector3d(integral[1], integral[2], integral[3]) / p.volume;
  p.centerOfMass = c;
  const double v = p.volume;
  Eigen::Matrix3d I;
  I(0, 0) = integral[5] + integral[6] - v * (c.y() * c.y() + c.z() * c.z());
  I(1, 1) = integral[4] + integral[6] - v * (c.z() * c.z() + c.x() * c.x());
  I(2, 2) = integral[4] + integral[5] - v * (c.x() * c.x() + c.y() * c.y());
  I(0, 1) = I(1, 0) = -(integral[7] - v * c.x() * c.y());
  I(1, 2) = I(2, 1) = -(integral[8] - v * c.y() * c.z());
  I(0, 2) = I(2, 0) = -(integral[9] - v * c.z() * c.x());
  p.mass = density * v;
  p.inertia = density * I;
  return p;
}

MassProperties withMass(MassProperties props, double mass) {
  if (props.mass > 0) {
    props.inertia *= mass / props.mass;
  } else if (props.volume > 0) {
    throw std::invalid_argument("withMass: properties have zero mass; compute them with a density first");
  }
  props.mass = mass;
  return props;
}

MassProperties combinedMassProperties(const std::vector<MassProperties>& parts) {
  MassProperties out;
  for (const auto& p : parts) {
    out.volume += p.volume;
    out.mass += p.mass;
    out.centerOfMass += p.mass * p.centerOfMass;
  }
  if (out.mass > 0) out.centerOfMass /= out.mass;
  for (const auto& p : parts) {
    const Eigen::Vector3d d = p.centerOfMass - out.centerOfMass;
    out.inertia += p.inertia + p.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return out;
}

}  // namespace poise
