#include "statics/equilibrium_certificate.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace poise::detail {

std::vector<RobustnessQuery> calibrationQueries(const StaticsModel& model, int body, std::size_t face) {
  std::vector<RobustnessQuery> queries;
  constexpr std::size_t kCorners = 8;  // a face with more vertices: every k-th of them
  constexpr int kAzimuths = 12;        // directions in the face the turned pushes lean towards
  const ConvexPolyhedron& hull = model.bodies.at(static_cast<std::size_t>(body)).hull_W;
  const PolygonFace& f = hull.faces.at(face);
  if (f.vertices.empty()) return queries;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : f.vertices) centre += hull.vertices[static_cast<std::size_t>(v)];
  centre /= static_cast<double>(f.vertices.size());
  std::vector<Eigen::Vector3d> points{centre};
  const std::size_t step = (f.vertices.size() + kCorners - 1) / kCorners;
  for (std::size_t k = 0; k < f.vertices.size(); k += step) {
    const Eigen::Vector3d& v = hull.vertices[static_cast<std::size_t>(f.vertices[k])];
    points.push_back(v);
    points.push_back(0.5 * (v + centre));
  }
  const Eigen::Vector3d n = f.normal.normalized();
  const Eigen::Vector3d t1 =
      (std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY()).cross(n).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  std::vector<Eigen::Vector3d> directions{-n};
  for (double degrees : {20.0, 40.0, 60.0, 90.0}) {
    const double a = degrees * M_PI / 180;
    for (int k = 0; k < kAzimuths; ++k) {
      const double b = 2 * M_PI * k / kAzimuths;
      directions.push_back(std::cos(a) * -n + std::sin(a) * (std::cos(b) * t1 + std::sin(b) * t2));
    }
  }
  for (const auto& p : points) {
    for (const auto& e : directions) queries.push_back({body, p, e});
  }
  return queries;
}

CarriedLoads::CarriedLoads(std::shared_ptr<const StaticsModel> model, const FrictionPyramid& pyramid)
    : model_(std::move(model)), pyramid_(pyramid) {
  for (std::size_t b = 0; b < model_->bodies.size(); ++b) bodies_.push_back(std::make_unique<Slot>());
}

const CarriedLoads::Loads& CarriedLoads::of(int body) const {
  Slot& slot = *bodies_.at(static_cast<std::size_t>(body));
  std::call_once(slot.once, [&] {
    if (model_->bodies[static_cast<std::size_t>(body)].fixed) return;
    RobustnessLp lp(*model_, pyramid_);
    if (lp.unstable()) return;
    for (std::size_t f = 0; f < model_->bodies[static_cast<std::size_t>(body)].hull_W.faces.size(); ++f) {
      for (const auto& q : calibrationQueries(*model_, body, f)) {
        const double R = lp.solve(q);
        const auto w = lp.equilibrium().wrench(q.body, q.p_W, q.e_W.normalized());
        if (std::isinf(R)) {
          slot.loads.rays.push_back(w);
        } else if (R > 0) {
          slot.loads.points.push_back(R * w);
        }
      }
    }
  });
  return slot.loads;
}

std::size_t CarriedLoads::count() const {
  std::size_t n = 0;
  for (const auto& slot : bodies_) n += slot->loads.points.size() + slot->loads.rays.size();
  return n;
}

LoadHull::LoadHull(std::shared_ptr<const CarriedLoads> loads) : loads_(std::move(loads)) {}

LoadHull::~LoadHull() = default;

double LoadHull::lowerBound(const StaticsModel& model, const RobustnessQuery& q) {
  const auto body = static_cast<std::size_t>(q.body);
  const CarriedLoads::Loads& loads = loads_->of(q.body);
  const auto& points = loads.points;
  const auto& rays = loads.rays;
  if (points.empty() && rays.empty()) return 0;
  if (lp_.size() <= body) lp_.resize(model.bodies.size());
  auto& lp = lp_[body];
  const int n = static_cast<int>(points.size() + rays.size());
  if (!lp) {
    // rows 0–5: Σ θ_k W_k + Σ ρ_j V_j − f w = 0; row 6: Σ θ_k ≤ 1 (the rest of the weight on the load 0)
    lp = std::make_unique<ClpSimplex>();
    lp->setLogLevel(0);
    std::vector<double> rowLower(7, 0.0), rowUpper(7, 0.0);
    rowLower[6] = -COIN_DBL_MAX;
    rowUpper[6] = 1.0;
    std::vector<int> starts{0}, rows;
    std::vector<double> values;
    for (int k = 0; k < n; ++k) {
      const bool point = k < static_cast<int>(points.size());
      const auto& W = point ? points[static_cast<std::size_t>(k)] : rays[static_cast<std::size_t>(k) - points.size()];
      for (int r = 0; r < 6; ++r) rows.push_back(r), values.push_back(W[r]);
      if (point) rows.push_back(6), values.push_back(1.0);
      starts.push_back(static_cast<int>(values.size()));
    }
    for (int r = 0; r < 6; ++r) rows.push_back(r), values.push_back(0.0);  // f's column, filled per push
    starts.push_back(static_cast<int>(values.size()));
    std::vector<int> lengths;
    for (std::size_t k = 0; k + 1 < starts.size(); ++k) lengths.push_back(starts[k + 1] - starts[k]);
    const CoinPackedMatrix matrix(true, 7, n + 1, static_cast<CoinBigIndex>(values.size()), values.data(), rows.data(),
                                  starts.data(), lengths.data());
    std::vector<double> lower(static_cast<std::size_t>(n) + 1, 0.0),
        upper(static_cast<std::size_t>(n) + 1, COIN_DBL_MAX), cost(static_cast<std::size_t>(n) + 1, 0.0);
    cost.back() = 1.0;
    lp->loadProblem(matrix, lower.data(), upper.data(), cost.data(), rowLower.data(), rowUpper.data());
    lp->setOptimizationDirection(-1);
    lp->scaling(0);
  }
  const auto w = pushWrench(model.bodies[body].com_W, q.p_W, q.e_W.normalized());
  for (int r = 0; r < 6; ++r) lp->modifyCoefficient(r, n, -w[r], true);
  lp->dual();
  if (lp->status() != 0 && lp->status() != 2) {
    lp->allSlackBasis();
    lp->primal();
  }
  if (lp->status() == 2) return std::numeric_limits<double>::infinity();
  if (lp->status() != 0) return 0;  // nothing proven
  return std::max(0.0, lp->primalColumnSolution()[n]);
}

}  // namespace poise::detail
