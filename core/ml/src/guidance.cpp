// The paper's stability loss J (docs/model.md, "Guidance"): the pair sum over scene and object points and its
// gradient, carried through Gram–Schmidt by autograd. The loss terms beyond the paper are in
// guidance_terms.cpp, the corrections in corrections.cpp.
#include "poise/ml/guidance.h"

#include <torch/torch.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "parallel_for.h"

namespace poise::ml {
namespace {

// batched Gram–Schmidt: [K, 3] × 2 -> [K, 3, 3] with columns b1, b2, b3
torch::Tensor gramSchmidtBatch(const torch::Tensor& a1, const torch::Tensor& a2) {
  const auto b1 = a1 / a1.norm(2, 1, true);
  const auto u = a2 - (b1 * a2).sum(1, true) * b1;
  const auto b2 = u / u.norm(2, 1, true);
  const auto b3 = torch::cross(b1, b2, 1);
  return torch::stack({b1, b2, b3}, 2);
}

}  // namespace

GuidanceLoss::GuidanceLoss(std::vector<Eigen::Vector3d> scenePoints, std::vector<Eigen::Vector3d> sceneNormals,
                           const std::vector<double>& robustness, std::vector<Eigen::Vector3d> objectPoints,
                           std::vector<Eigen::Vector3d> objectNormals, const GuidanceOptions& options,
                           std::vector<ConvexPlanes> bodies, const Eigen::Vector3d& objectCom_O, LoadPaths loads)
    : sceneP_(std::move(scenePoints)),
      sceneN_(std::move(sceneNormals)),
      objectP_(std::move(objectPoints)),
      objectN_(std::move(objectNormals)),
      options_(options),
      bodies_(std::move(bodies)),
      objectCom_O_(objectCom_O),
      loads_(std::move(loads)),
      index_(sceneP_) {
  // object points in a spatially coherent (Morton) order, so consecutive KNN queries walk the same tree paths
  if (objectP_.size() == objectN_.size()) {
    std::vector<Eigen::Vector3d> p, n;
    for (std::size_t j : mortonOrder(objectP_)) {
      p.push_back(objectP_[j]);
      n.push_back(objectN_[j]);
    }
    objectP_ = std::move(p);
    objectN_ = std::move(n);
  }
  for (const auto& p : sceneP_) {
    lo_ = lo_.cwiseMin(p);
    hi_ = hi_.cwiseMax(p);
  }
  for (double r : robustness) weight_.push_back(normalisedRobustness(r, options.robustnessCap));
  if (options_.lateralWeight > 0) prepareLateral();
}

GuidanceLoss::~GuidanceLoss() = default;

GuidanceLoss::Value GuidanceLoss::evaluate(const Vector9d& x9) const {
  return evaluate(std::vector<Vector9d>{x9}).front();
}

// The pair sum and the penetration term are differentiated by hand with respect to the pose's rotation
// matrix R and position t (dJ/dR, dJ/dt: plain loops, no tensor per pair); autograd then carries dJ/dR
// through Gram–Schmidt to the 9-D vector. Per pair (s = scene point, q = R p + t, m = R n_O):
//   term = −c w |n_S·m| e^(−d/d_max), d = ‖s − q‖   →   ∂/∂q = c w |a| e^(−d/d_max) (q − s) / (d_max d),
//   ∂/∂m = −c w sign(a) e^(−d/d_max) n_S,   and ∂q/∂R = · p^T, ∂m/∂R = · n_O^T.
std::vector<GuidanceLoss::Value> GuidanceLoss::evaluate(const std::vector<Vector9d>& xs, int threads) const {
  const long K = static_cast<long>(xs.size());
  if (K == 0) return {};
  std::vector<Value> out(static_cast<std::size_t>(K));
  std::vector<Eigen::Matrix3d> dR(static_cast<std::size_t>(K), Eigen::Matrix3d::Zero());
  std::vector<Eigen::Vector3d> dt(static_cast<std::size_t>(K), Eigen::Vector3d::Zero());
  parallelFor(K, threads, [&](long c) {
    const auto cu = static_cast<std::size_t>(c);
    out[cu].J = pairSum(xs[cu], dR[cu], dt[cu], nullptr);
  });
  return chainThroughGramSchmidt(xs, dR, dt, std::move(out));
}

std::vector<double> GuidanceLoss::sceneShares(const Vector9d& x) const {
  std::vector<double> shares(sceneP_.size(), 0.0);
  Eigen::Matrix3d gR;
  Eigen::Vector3d gt;
  pairSum(x, gR, gt, &shares);
  return shares;
}

double GuidanceLoss::pairSum(const Vector9d& x, Eigen::Matrix3d& gR, Eigen::Vector3d& gt,
                             std::vector<double>* shares) const {
  const std::size_t N = objectP_.size();
  const double scale = 1.0 / static_cast<double>(sceneP_.size());
  // pairs farther apart than kCutoff · d_max weigh < e^(−kCutoff) ≈ 6e−6 and are skipped
  const double cutoff = kCutoff * options_.dMax, cutoff2 = cutoff * cutoff;
  const std::vector<int> none;
  std::vector<int> all;
  if (options_.fullSum) {
    all.resize(sceneP_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  }
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  const Eigen::Vector3d t = x.head<3>();
  std::vector<int> knn;
  double J = 0;
  gR.setZero();
  gt.setZero();
  for (std::size_t j = 0; j < N; ++j) {
    const Eigen::Vector3d q = R * objectP_[j] + t;
    const Eigen::Vector3d m = R * objectN_[j];
    // a point farther than the cut-off from the scene's bounding box has no pair that counts
    const bool far = (q - q.cwiseMax(lo_).cwiseMin(hi_)).squaredNorm() > cutoff2;
    // only the neighbours inside the cut-off count: the search stops there (a hair beyond it, so that the
    // pair test below alone decides a pair at exactly the cut-off, however each side rounds)
    if (!options_.fullSum && !far) index_.nearestWithin(q, options_.k, cutoff * (1 + 1e-12), knn);
    Eigen::Vector3d gq = Eigen::Vector3d::Zero(), gm = Eigen::Vector3d::Zero();
    for (int i : far ? none : options_.fullSum ? all : knn) {
      const auto iu = static_cast<std::size_t>(i);
      const Eigen::Vector3d diff = q - sceneP_[iu];
      const double d2 = diff.squaredNorm();
      if (d2 > cutoff2) continue;
      const double d = std::sqrt(d2 + 1e-18);
      const double a = sceneN_[iu].dot(m);
      const double we = scale * weight_[iu] * std::exp(-d / options_.dMax);
      J -= we * std::abs(a);
      if (shares) (*shares)[iu] += we * std::abs(a);
      gq += (we * std::abs(a) / (options_.dMax * d)) * diff;
      gm -= (a > 0 ? we : a < 0 ? -we : 0.0) * sceneN_[iu];
    }
    if (options_.penetrationWeight > 0) addPenetration(q, gq, J);
    if (options_.lateralWeight > 0 && !far) {
      if (options_.fullSum) index_.nearestWithin(q, options_.k, cutoff * (1 + 1e-12), knn);
      addLateral(q, m, knn, gt, J);
    }
    gt += gq;
    gR += gq * objectP_[j].transpose() + gm * objectN_[j].transpose();
  }
  return J;
}

std::vector<GuidanceLoss::Value> GuidanceLoss::chainThroughGramSchmidt(const std::vector<Vector9d>& xs,
                                                                       const std::vector<Eigen::Matrix3d>& dR,
                                                                       const std::vector<Eigen::Vector3d>& dt,
                                                                       std::vector<Value> out) const {
  const long K = static_cast<long>(xs.size());
  // chain rule through Gram–Schmidt by autograd: d/dx of Σ_c <dJ/dR_c, R_c(x)> + <dJ/dt_c, t_c>
  torch::NoGradGuard outer;
  auto x = torch::empty({K, 9}, torch::kFloat64);
  auto gRt = torch::empty({K, 3, 3}, torch::kFloat64);
  {
    auto xa = x.accessor<double, 2>();
    auto ga = gRt.accessor<double, 3>();
    for (long c = 0; c < K; ++c) {
      for (int k = 0; k < 9; ++k) xa[c][k] = xs[static_cast<std::size_t>(c)][k];
      for (int r = 0; r < 3; ++r) {
        for (int q = 0; q < 3; ++q) ga[c][r][q] = dR[static_cast<std::size_t>(c)](r, q);
      }
    }
  }
  x.set_requires_grad(true);
  {
    torch::AutoGradMode enable(true);
    const auto R = gramSchmidtBatch(x.slice(1, 3, 6), x.slice(1, 6, 9));  // [K, 3, 3]
    (R * gRt).sum().backward();
  }
  const auto g = x.grad().contiguous();
  const auto ga = g.accessor<double, 2>();
  for (long c = 0; c < K; ++c) {
    auto& v = out[static_cast<std::size_t>(c)];
    for (int k = 0; k < 9; ++k) v.gradient[k] = ga[c][k];
    v.gradient.head<3>() = dt[static_cast<std::size_t>(c)];  // ∂t/∂x_{0..2} = I
  }
  return out;
}

}  // namespace poise::ml
