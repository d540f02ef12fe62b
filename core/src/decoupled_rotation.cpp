// Engine 2, beyond the paper: rotational slip — a group turning about the normal of its cut while every
// cut contact slides (a slab pushed sideways near a corner pivots on one support and drags over the other).
#include <algorithm>
#include <array>
#include <cmath>

#include "decoupled_topple.h"

namespace poise::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Query {
  const RotationPlane& plane;
  Eigen::Vector2d p, e;  // push point and the push's in-plane part
  double eNormal = 0;    // the push's part along a
};

// F(c) for the rotation about c; +inf when the push does not drive it or presses the group down harder
// than the rotation frees it
double load(const Query& s, const Eigen::Vector2d& c) {
  const RotationPlane& g = s.plane;
  double friction = 0;
  for (std::size_t i = 0; i < g.q.size(); ++i) friction += g.muN[i] * (g.q[i] - c).norm();
  const Eigen::Vector2d r = s.p - c;
  // speed of the push point per rad/s: a × r in the plane is (−r_y, r_x)
  const double drive = std::abs(s.e.x() * -r.y() + s.e.y() * r.x());
  const double denominator = drive + s.eNormal / g.totalN * friction;
  return denominator > 1e-12 ? friction / denominator : kInf;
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
    g.totalN += N;
  }
  g.valid = !g.q.empty();
  return g;
}

RotationalSlip rotationalSlip(const RotationPlane& g, const Eigen::Vector3d& p, const Eigen::Vector3d& e) {
  RotationalSlip out;
  if (!g.valid) return out;
  const Query s{g, {p.dot(g.u), p.dot(g.v)}, {e.dot(g.u), e.dot(g.v)}, e.dot(g.a)};
  if (s.e.norm() < 1e-12) return out;  // a push along the normal turns nothing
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
