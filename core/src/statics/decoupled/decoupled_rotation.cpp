// Engine 2, beyond the paper: rotational slip — a group turning about the normal of its cut while every
// cut contact slides (a slab pushed sideways near a corner pivots on one support and drags over the other).
#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>

#include "statics/decoupled/decoupled_topple.h"

namespace poise::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Query {
  const RotationPlane& plane;
  Eigen::Vector2d p, e;                         // push point and the push's in-plane part
  std::vector<double> increment;                // per loaded contact: its normal force's increment per newton of push
  std::vector<std::pair<double, int>> unloads;  // (push at which contact i's normal force reaches 0, i)
};

// F(c) for the rotation about c: the smallest F at which F · drive reaches the friction torque
// Σ μ max(0, N_i + F ΔN_i) |q_i − c| (the push presses some contacts harder and unloads others); +inf when
// the push does not drive the rotation or the friction grows faster than the drive
double load(const Query& s, const Eigen::Vector2d& c) {
  const RotationPlane& g = s.plane;
  const Eigen::Vector2d r = s.p - c;
  // speed of the push point per rad/s: a × r in the plane is (−r_y, r_x)
  const double drive = std::abs(s.e.x() * -r.y() + s.e.y() * r.x());
  // h(F) = friction(F) − F drive is convex and piecewise linear: walk its pieces from F = 0
  double value = 0, slope = -drive;
  for (std::size_t i = 0; i < g.q.size(); ++i) {
    const double arm = (g.q[i] - c).norm();
    value += g.muN[i] * arm;
    slope += g.mu[i] * s.increment[i] * arm;
  }
  double F = 0;
  for (const auto& [at, i] : s.unloads) {
    if (slope < 0 && value + slope * (at - F) <= 0) break;  // the root lies before this contact unloads
    value += slope * (at - F);
    F = at;
    slope -= g.mu[static_cast<std::size_t>(i)] * s.increment[static_cast<std::size_t>(i)] *
             (g.q[static_cast<std::size_t>(i)] - c).norm();  // unloaded: it carries and resists nothing more
  }
  if (slope >= -1e-12 * std::max(1.0, drive)) return value <= 0 ? F : kInf;
  return F - value / slope;
}

// Nelder–Mead in 2-D from `start` with initial step `step`
Eigen::Vector2d refine(const Query& s, const Eigen::Vector2d& start, double step, double* best) {
  std::array<Eigen::Vector2d, 3> x = {start, start + Eigen::Vector2d(step, 0), start + Eigen::Vector2d(0, step)};
  std::array<double, 3> f = {load(s, x[0]), load(s, x[1]), load(s, x[2])};
  for (int it = 0; it < 80; ++it) {
    std::array<int, 3> o = {0, 1, 2};
    std::sort(o.begin(), o.end(), [&](int a, int b) { return f[a] < f[b]; });
    const int lo = o[0], mid = o[1], hi = o[2];
    if ((x[hi] - x[lo]).norm() < 1e-7 * step && std::abs(f[hi] - f[lo]) <= 1e-10 * (1 + std::abs(f[lo]))) break;
    const Eigen::Vector2d centroid = 0.5 * (x[lo] + x[mid]);
    const Eigen::Vector2d reflected = centroid + (centroid - x[hi]);
    const double fr = load(s, reflected);
    if (fr < f[lo]) {
      const Eigen::Vector2d expanded = centroid + 2 * (centroid - x[hi]);
      const double fe = load(s, expanded);
      if (fe < fr) {
        x[hi] = expanded;
        f[hi] = fe;
      } else {
        x[hi] = reflected;
        f[hi] = fr;
      }
    } else if (fr < f[mid]) {
      x[hi] = reflected;
      f[hi] = fr;
    } else {
      const Eigen::Vector2d contracted = centroid + 0.5 * (x[hi] - centroid);
      const double fc = load(s, contracted);
      if (fc < f[hi]) {
        x[hi] = contracted;
        f[hi] = fc;
      } else {  // shrink towards the best
        for (int k : {mid, hi}) {
          x[k] = x[lo] + 0.5 * (x[k] - x[lo]);
          f[k] = load(s, x[k]);
        }
      }
    }
  }
  const int b = static_cast<int>(std::min_element(f.begin(), f.end()) - f.begin());
  *best = f[b];
  return x[b];
}

}  // namespace

RotationPlane prepareRotationPlane(const std::vector<CutContact>& cut) {
  RotationPlane g;
  if (cut.empty()) return g;
  g.a = cut.front().n.normalized();
  for (const auto& c : cut) {
    if (c.n.normalized().dot(g.a) < 1 - 1e-9) return g;  // not one plane of sliding
  }
  g.u = g.a.unitOrthogonal();
  g.v = g.a.cross(g.u);
  for (const auto& c : cut) {
    g.height += c.p.dot(g.a) / static_cast<double>(cut.size());
    const double N = c.f.dot(g.a);
    if (N <= 0) continue;  // a contact carrying nothing resists nothing
    g.q.emplace_back(c.p.dot(g.u), c.p.dot(g.v));
    g.muN.push_back(c.mu * N);
    g.mu.push_back(c.mu);
  }
  g.valid = !g.q.empty();
  if (!g.valid) return g;
  // the increments balance the push's force along a and its moments about u and v (about the plane's
  // origin): Σ ΔN = −F e·a, Σ ΔN y = −F m_u, Σ ΔN (−x) = −F m_v; minimum-norm where it is indeterminate
  Eigen::MatrixXd A(3, static_cast<Eigen::Index>(g.q.size()));
  for (std::size_t i = 0; i < g.q.size(); ++i) A.col(static_cast<Eigen::Index>(i)) << 1.0, g.q[i].y(), -g.q[i].x();
  g.pressure = A.completeOrthogonalDecomposition().pseudoInverse();
  return g;
}

RotationalSlip rotationalSlip(const RotationPlane& g, const Eigen::Vector3d& p, const Eigen::Vector3d& e) {
  RotationalSlip out;
  if (!g.valid) return out;
  Query s{g, {p.dot(g.u), p.dot(g.v)}, {e.dot(g.u), e.dot(g.v)}, {}, {}};
  if (s.e.norm() < 1e-12) return out;  // a push along the normal turns nothing
  const Eigen::Vector3d m = (p - g.height * g.a).cross(e);
  const Eigen::VectorXd increment = -(g.pressure * Eigen::Vector3d(e.dot(g.a), m.dot(g.u), m.dot(g.v)));
  for (std::size_t i = 0; i < g.q.size(); ++i) {
    const double d = increment[static_cast<Eigen::Index>(i)];
    s.increment.push_back(d);
    if (d < 0 && g.mu[i] > 0) s.unloads.push_back({g.muN[i] / g.mu[i] / -d, static_cast<int>(i)});
  }
  std::sort(s.unloads.begin(), s.unloads.end());
  // the load is quasi-convex in c on each side of the push's line: start from the best contact point (or
  // the contacts' mean) and refine
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& q : g.q) mean += q / static_cast<double>(g.q.size());
  double extent = (s.p - mean).norm();
  for (const auto& q : g.q) extent = std::max(extent, (q - mean).norm());
  Eigen::Vector2d start = mean;
  double best = load(s, mean);
  for (const auto& q : g.q) {
    const double f = load(s, q);
    if (f < best) {
      best = f;
      start = q;
    }
  }
  if (!std::isfinite(best)) {
    // no finite start: far out along the push's normal in the plane, where the rotation becomes translation
    const Eigen::Vector2d side(-s.e.y(), s.e.x());
    start = mean + 10 * std::max(extent, 1e-3) * side.normalized();
  }
  double refined = kInf;
  const Eigen::Vector2d centre = refine(s, start, 0.1 * std::max(extent, 1e-3), &refined);
  if (!std::isfinite(refined)) return out;
  out.value = refined;
  out.centre = centre.x() * g.u + centre.y() * g.v + g.height * g.a;
  const Eigen::Vector2d r = s.p - centre;
  out.axis = (s.e.x() * -r.y() + s.e.y() * r.x()) >= 0 ? g.a : Eigen::Vector3d(-g.a);
  return out;
}

}  // namespace poise::detail
