// The guidance loss's terms beyond the paper (docs/model.md): the penetration term and the lateral pull
// towards sturdier support, added to the paper's pair sum in GuidanceLoss::pairSum.
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "guidance_geometry.h"
#include "poise/ml/guidance.h"

namespace poise::ml {

using internal::planeDistance;

// R̄_i, the Nadaraya–Watson mean of R̃ over the scene points of i's surface (normals within 60° of n_i,
// within the gate of its plane) with weights e^(−|u|²/2σ²), u the offset in i's tangent plane, and its
// gradient along that plane: ∇R̄ = −Σ_j w_j (R̃_j − R̄) u_j / (σ² Σ_j w_j), u_j = s_i − s_j projected
void GuidanceLoss::prepareLateral() {
  const double sigma = options_.lateralSigma;
  lateralMean_.assign(sceneP_.size(), 0.0);
  lateralGradient_.assign(sceneP_.size(), Eigen::Vector3d::Zero());
  std::vector<int> near;
  for (std::size_t i = 0; i < sceneP_.size(); ++i) {
    index_.nearestWithin(sceneP_[i], kLateralNeighbours, 3 * sigma, near);
    double W = 0, S = 0;
    Eigen::Vector3d G = Eigen::Vector3d::Zero(), G1 = Eigen::Vector3d::Zero();
    for (int j : near) {
      const auto ju = static_cast<std::size_t>(j);
      if (sceneN_[ju].dot(sceneN_[i]) < 0.5) continue;
      const Eigen::Vector3d diff = sceneP_[i] - sceneP_[ju];
      const double dn = sceneN_[i].dot(diff);
      if (std::abs(dn) > options_.lateralGate) continue;
      const Eigen::Vector3d u = diff - dn * sceneN_[i];
      const double w = std::exp(-u.squaredNorm() / (2 * sigma * sigma));
      W += w;
      S += w * weight_[ju];
      G += (w * weight_[ju]) * u;
      G1 += w * u;
    }
    if (W <= 0) continue;  // i itself always counts (w = 1): not reached
    lateralMean_[i] = S / W;
    lateralGradient_[i] = -(G - lateralMean_[i] * G1) / (sigma * sigma * W);
  }
}

// the lateral term of one object point q (normal m): the nearest scene point i facing it (opposed normals,
// within the gate along n_i) carries R̄_i and its tangential gradient ∇R̄_i (precomputed); J −= w (R̄_i +
// ∇R̄_i · u), u the offset of q in i's tangent plane, so ∂J/∂t = −w ∇R̄_i: it never pushes a candidate into
// or off its support, and it moves the position only (applied at the contact points it would tilt too)
void GuidanceLoss::addLateral(const Eigen::Vector3d& q, const Eigen::Vector3d& m, const std::vector<int>& near,
                              Eigen::Vector3d& gt, double& J) const {
  const double lateralScale = options_.lateralWeight / static_cast<double>(std::max<std::size_t>(objectP_.size(), 1));
  for (int i : near) {  // nearest first
    const auto iu = static_cast<std::size_t>(i);
    if (sceneN_[iu].dot(m) > -0.5) continue;
    const Eigen::Vector3d diff = q - sceneP_[iu];
    const double dn = sceneN_[iu].dot(diff);
    if (std::abs(dn) > options_.lateralGate) continue;
    J -= lateralScale * (lateralMean_[iu] + lateralGradient_[iu].dot(diff - dn * sceneN_[iu]));
    gt -= lateralScale * lateralGradient_[iu];
    return;
  }
}

// signed distance to each convex body = max over its face planes; depth inside penalised, squared
void GuidanceLoss::addPenetration(const Eigen::Vector3d& q, Eigen::Vector3d& gq, double& J) const {
  for (const auto& body : bodies_) {
    if (body.normals.empty()) continue;
    std::size_t face = 0;
    const double sd = planeDistance(body, q, 0, face);  // outside one plane: outside the body
    if (sd < 0) {
      const double w = options_.penetrationWeight / static_cast<double>(objectP_.size());
      J += w * sd * sd;
      gq += (2 * w * sd) * body.normals[face];
    }
  }
}

}  // namespace poise::ml
