// Engine 2, steps b and c: closed-form slip capacity of a point contact on the exact friction cone, and
// max-flow / min-cut over the contact-interface graph (Boost Graph push-relabel).
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/push_relabel_max_flow.hpp>
#include <cmath>
#include <limits>

#include "poise/statics/robustness_decoupled.h"
#include "statics/decoupled/building_blocks.h"

namespace poise {

double slipCapacity(const Eigen::Vector3d& f, const Eigen::Vector3d& d, const Eigen::Vector3d& n, double mu) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double fn = f.dot(n), dn = d.dot(n);
  const Eigen::Vector3d ft = f - fn * n, dt = d - dn * n;
  const double mu2 = mu * mu;
  const double a = mu2 * dn * dn - dt.squaredNorm();
  const double b = mu2 * fn * dn - ft.dot(dt);
  const double c0 = mu2 * fn * fn - ft.squaredNorm();
  const double scale = std::max({f.squaredNorm(), 1e-300});
  // d inside the (closed) cone: f + s d stays inside for every s ≥ 0 (the cone is convex)
  if (dn >= 0 && a >= 0) return kInf;
  if (fn < 0 || c0 < -1e-12 * scale) return 0;  // already outside: no capacity left
  // the ray leaves the cone at the root (−b − √D)/a = c0 / (−b + √D) of a s² + 2 b s + c0 (stable form;
  // it is the larger root when a < 0, the smaller when a > 0, and −c0/(2b) when a = 0)
  const double disc = std::max(0.0, b * b - a * std::max(c0, 0.0));
  const double denom = -b + std::sqrt(disc);
  if (denom > 1e-300) return std::max(0.0, std::max(c0, 0.0) / denom);
  // c0 = 0 and b ≥ 0: f on the boundary; the ray re-enters and leaves again at −2b/a (a < 0 here)
  return a < 0 && b > 0 ? -2 * b / a : 0.0;
}

MinCut maxFlowMinCut(const FlowNetwork& network, int source, int sink) {
  using namespace boost;
  using Traits = adjacency_list_traits<vecS, vecS, directedS>;
  using Graph = adjacency_list<
      vecS, vecS, directedS, no_property,
      property<edge_capacity_t, double,
               property<edge_residual_capacity_t, double, property<edge_reverse_t, Traits::edge_descriptor>>>>;
  MinCut out;
  const int n = network.nodes;
  out.sourceSide.assign(static_cast<std::size_t>(n), false);
  if (source == sink) throw std::invalid_argument("maxFlowMinCut: source and sink are the same node");
  // a path of infinite arcs: the flow is +inf; otherwise the nodes it reaches bound a finite cut
  std::vector<int> stack{source};
  out.sourceSide[static_cast<std::size_t>(source)] = true;
  while (!stack.empty()) {
    const int u = stack.back();
    stack.pop_back();
    for (const auto& a : network.arcs) {
      if (a.from == u && std::isinf(a.capacity) && !out.sourceSide[static_cast<std::size_t>(a.to)]) {
        out.sourceSide[static_cast<std::size_t>(a.to)] = true;
        stack.push_back(a.to);
      }
    }
  }
  if (out.sourceSide[static_cast<std::size_t>(sink)]) {
    out.flow = std::numeric_limits<double>::infinity();
    return out;
  }
  // that finite cut costs at most the sum of the finite capacities: any larger stand-in for +inf keeps
  // infinite arcs out of every min cut, and the flow value is exact
  double finite = 0;
  for (const auto& a : network.arcs) {
    if (std::isfinite(a.capacity)) finite += std::max(0.0, a.capacity);
  }
  const double big = 2 * finite + 1;
  Graph g(static_cast<std::size_t>(n));
  auto capacity = get(edge_capacity, g);
  auto reverse = get(edge_reverse, g);
  auto residual = get(edge_residual_capacity, g);
  std::vector<Traits::edge_descriptor> forward;
  for (const auto& a : network.arcs) {
    const auto e = add_edge(static_cast<std::size_t>(a.from), static_cast<std::size_t>(a.to), g).first;
    const auto r = add_edge(static_cast<std::size_t>(a.to), static_cast<std::size_t>(a.from), g).first;
    capacity[e] = std::isinf(a.capacity) ? big : std::max(0.0, a.capacity);
    capacity[r] = 0;
    reverse[e] = r;
    reverse[r] = e;
    forward.push_back(e);
  }
  out.flow = push_relabel_max_flow(g, static_cast<std::size_t>(source), static_cast<std::size_t>(sink));
  // source side of the min cut: reachable from the source through arcs with residual capacity
  const double eps = 1e-12 * (1 + out.flow);
  std::fill(out.sourceSide.begin(), out.sourceSide.end(), false);
  out.sourceSide[static_cast<std::size_t>(source)] = true;
  stack = {source};
  while (!stack.empty()) {
    const auto u = static_cast<std::size_t>(stack.back());
    stack.pop_back();
    for (auto [it, end] = out_edges(u, g); it != end; ++it) {
      const auto v = target(*it, g);
      if (residual[*it] > eps && !out.sourceSide[v]) {
        out.sourceSide[v] = true;
        stack.push_back(static_cast<int>(v));
      }
    }
  }
  for (std::size_t i = 0; i < network.arcs.size(); ++i) {
    const auto& a = network.arcs[i];
    if (out.sourceSide[static_cast<std::size_t>(a.from)] && !out.sourceSide[static_cast<std::size_t>(a.to)]) {
      out.cutArcs.push_back(static_cast<int>(i));
    }
  }
  return out;
}

}  // namespace poise
