#include "poise/ml/guidance.h"

#include <torch/torch.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "parallel_for.h"
#include "poise/convex_hull.h"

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

// signed distance of q to a convex body: the largest n·q − d over its face planes (negative inside) and the
// face that attains it; the scan stops once the value exceeds `stopAbove`, which it then only bounds below
double planeDistance(const ConvexPlanes& body, const Eigen::Vector3d& q, double stopAbove, std::size_t& face) {
  face = 0;
  double sd = -std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < body.normals.size() && sd <= stopAbove; ++f) {
    const double v = body.normals[f].dot(q) - body.offsets[f];
    if (v > sd) sd = v, face = f;
  }
  return sd;
}

// is q outside a face plane of the body other than `face` (over an edge or a corner, not over the face)
bool outsideAnother(const ConvexPlanes& body, const Eigen::Vector3d& q, std::size_t face) {
  for (std::size_t f = 0; f < body.normals.size(); ++f) {
    if (f != face && body.normals[f].dot(q) - body.offsets[f] > 0) return true;
  }
  return false;
}

// how far q can fall straight down (−z) before it enters the convex body, when it enters through an upward
// face; +inf if it misses the body, enters through another face or is inside already
double dropDistance(const ConvexPlanes& body, const Eigen::Vector3d& q) {
  double enter = 0, exit = std::numeric_limits<double>::infinity();
  std::size_t entry = body.normals.size();
  for (std::size_t f = 0; f < body.normals.size(); ++f) {
    const double v = body.normals[f].dot(q) - body.offsets[f], nz = body.normals[f].z();
    if (nz > 1e-9) {
      if (v / nz > enter) enter = v / nz, entry = f;  // below q: the ray meets this plane at s = v / nz
    } else if (nz < -1e-9) {
      exit = std::min(exit, v / nz);
    } else if (v > 0) {
      return std::numeric_limits<double>::infinity();  // a vertical face q is outside of
    }
  }
  if (entry == body.normals.size() || enter > exit || body.normals[entry].z() < kUpwardCos) {
    return std::numeric_limits<double>::infinity();
  }
  return enter;
}

// the point `margin` inside a convex polygon (towards its centroid, no farther) that a point c less than the
// margin inside it (or outside) should move to; none when c lies the margin inside already
std::optional<Eigen::Vector2d> marginTarget(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& c,
                                            double margin) {
  Eigen::Vector2d nearest;
  const double depth = std::max(0.0, insideConvexPolygon(hull, c, &nearest));  // 0 outside
  if (depth >= margin) return std::nullopt;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& h : hull) centroid += h / static_cast<double>(hull.size());
  const Eigen::Vector2d inward = centroid - nearest;
  const double along = std::min(margin - depth, inward.norm());
  return inward.norm() > 0 ? Eigen::Vector2d(nearest + along * inward.normalized()) : nearest;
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

double GuidanceLoss::supportGap(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, Eigen::Vector3d& normal) const {
  double gap = std::numeric_limits<double>::infinity();
  normal = Eigen::Vector3d::UnitZ();
  const double gate = options_.contactGate;
  for (const auto& p : objectP_) {
    const Eigen::Vector3d q = R * p + t;
    for (const auto& body : bodies_) {
      // outside (within the gate), the face that attains the signed distance must face upwards and q lie over
      // it; inside, the point's way out is through the nearest upward face (a point near a side face counts
      // too), unless it lies deeper than the gate below it (inside a wall it meets from the side)
      std::size_t face = 0;
      const double sd = planeDistance(body, q, gate, face);
      if (body.normals.empty() || sd > gate) continue;
      double g = sd;
      Eigen::Vector3d n = body.normals[face];
      if (sd <= 0) {
        g = -std::numeric_limits<double>::infinity();
        for (std::size_t f = 0; f < body.normals.size(); ++f) {
          const double v = body.normals[f].dot(q) - body.offsets[f];
          if (body.normals[f].z() >= kUpwardCos && v > g) g = v, n = body.normals[f];
        }
        if (g < -gate) continue;
      } else if (n.z() < kUpwardCos || outsideAnother(body, q, face)) {
        continue;  // beside the body, or over an edge or corner of it rather than its face
      }
      if (g < gap) gap = g, normal = n;
    }
  }
  return gap;
}

Eigen::Vector3d GuidanceLoss::contactMove(const Vector9d& x) const {
  if (options_.contactStep <= 0) return Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  const Eigen::Vector3d t = x.head<3>();
  Eigen::Vector3d normal;
  const double gap = supportGap(R, t, normal);
  if (!(std::abs(gap) <= options_.contactGate)) {
    // nothing within the gate: the drop onto the first upward face straight below, if on
    if (!(options_.dropGate > 0)) return Eigen::Vector3d::Zero();
    double drop = std::numeric_limits<double>::infinity();
    for (const auto& p : objectP_) {
      for (const auto& body : bodies_) drop = std::min(drop, dropDistance(body, R * p + t));
    }
    if (!(drop <= options_.dropGate)) return Eigen::Vector3d::Zero();
    return options_.contactStep * (options_.contactTarget - drop) * Eigen::Vector3d::UnitZ();
  }
  return options_.contactStep * (options_.contactTarget - gap) * normal;
}

Eigen::Matrix3d GuidanceLoss::levelTurn(const Vector9d& x) const {
  if (options_.levelStep <= 0) return Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  Eigen::Vector3d normal;
  if (!(std::abs(supportGap(R, x.head<3>(), normal)) <= options_.contactGate)) return Eigen::Matrix3d::Identity();
  // the object's cloud normal facing the support most squarely, and the turn that makes it face it exactly
  double facing = -2;
  Eigen::Vector3d m = -normal;
  for (const auto& n_O : objectN_) {
    const Eigen::Vector3d w = R * n_O;
    if (-w.dot(normal) > facing) facing = -w.dot(normal), m = w;
  }
  const double angle = std::acos(std::clamp(facing, -1.0, 1.0));
  const Eigen::Vector3d axis = m.cross(-normal);
  if (!(angle > 0) || angle > options_.levelMaxDegrees * M_PI / 180 || axis.norm() == 0) {
    return Eigen::Matrix3d::Identity();
  }
  return Eigen::AngleAxisd(options_.levelStep * angle, axis.normalized()).toRotationMatrix();
}

Eigen::Vector2d GuidanceLoss::feet(const Vector9d& x, std::vector<Eigen::Vector2d>& at, std::vector<int>& solid) const {
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  const Eigen::Vector3d t = x.head<3>();
  at.clear();
  solid.clear();
  for (const auto& p : objectP_) {
    const Eigen::Vector3d q = R * p + t;
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      const ConvexPlanes& body = bodies_[b];
      std::size_t face = 0;
      const double sd = planeDistance(body, q, options_.supportBand, face);
      if (body.normals.empty() || sd > options_.supportBand || sd < -options_.contactGate ||
          body.normals[face].z() < kUpwardCos) {
        continue;
      }
      at.push_back(q.head<2>());
      solid.push_back(static_cast<int>(b));
      break;
    }
  }
  return (R * objectCom_O_ + t).head<2>();
}

Eigen::Vector3d GuidanceLoss::supportMove(const Vector9d& x) const {
  if (options_.supportStep <= 0) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> at;
  std::vector<int> solid;
  const Eigen::Vector2d com = feet(x, at, solid);
  if (at.empty()) return Eigen::Vector3d::Zero();
  const std::optional<Eigen::Vector2d> target = marginTarget(convexHull2d(std::move(at)), com, options_.supportMargin);
  if (!target) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d move = *target - com;
  if (!(move.norm() <= options_.supportGate)) return Eigen::Vector3d::Zero();
  return options_.supportStep * Eigen::Vector3d(move.x(), move.y(), 0);
}

// The body most of the feet rest on, then the bodies under it while each rests on one (as LoadBody's chain):
// the first whose load with the object has its centre of mass c less than the margin inside its support moves
// the object by (c* − c)(M + m_O)/m_O, c* the point the margin inside
Eigen::Vector3d GuidanceLoss::loadMove(const Vector9d& x) const {
  if (options_.loadStep <= 0 || !(loads_.objectMass > 0)) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> at;
  std::vector<int> solid;
  const Eigen::Vector2d com = feet(x, at, solid);
  std::vector<int> count(loads_.bodies.size(), 0);
  for (const auto s : solid) {
    const auto su = static_cast<std::size_t>(s);
    if (su < loads_.solidBody.size()) ++count[static_cast<std::size_t>(loads_.solidBody[su])];
  }
  const auto top = std::max_element(count.begin(), count.end());
  if (top == count.end() || *top == 0) return Eigen::Vector3d::Zero();
  const double mO = loads_.objectMass;
  const std::size_t n = loads_.bodies.size();
  for (auto k = static_cast<std::size_t>(top - count.begin()), links = std::size_t{0}; links <= n; ++links) {
    const LoadBody& b = loads_.bodies[k];
    if (b.fixed || b.support.empty()) break;
    const double M = b.loadMass + mO;
    const Eigen::Vector2d c = (b.loadMass * b.loadCom_W.head<2>() + mO * com) / M;
    if (const auto target = marginTarget(b.support, c, options_.loadMargin)) {
      const Eigen::Vector2d move = (*target - c) * (M / mO);
      return options_.loadStep * Eigen::Vector3d(move.x(), move.y(), 0);
    }
    if (b.supporters.size() != 1) break;
    k = static_cast<std::size_t>(b.supporters.front());
  }
  return Eigen::Vector3d::Zero();
}

}  // namespace poise::ml
