// Engine 1: the limit-analysis LP, maximise λ with λ·[e; (p − c) × e] added to body s.
#include <cmath>

#include "poise/statics/robustness.h"
#include "statics/equilibrium_lp.h"

namespace poise {
namespace detail {

RobustnessLp::RobustnessLp(const StaticsModel& model, const FrictionPyramid& pyramid) : eq_(model, pyramid) {
  eq_.load(lp_, 0.0);
  lp_.setOptimizationDirection(-1);  // maximise λ
  // λ column, its entries filled per query
  lambda_ = lp_.numberColumns();
  lp_.addColumn(0, nullptr, nullptr, 0.0, COIN_DBL_MAX, 1.0);
  lp_.scaling(0);  // the column changes every query: no scale factors to recompute
  lp_.primal();
  // at λ = 0 (no column entries yet) the LP is the stability test
  unstable_ = lp_.status() == 1;
}

double RobustnessLp::solve(const RobustnessQuery& q) {
  const StaticsModel& m = eq_.model;
  if (q.body < 0 || q.body >= static_cast<int>(m.bodies.size()) || m.bodies[static_cast<std::size_t>(q.body)].fixed) {
    throw std::invalid_argument("robustness query on body " + std::to_string(q.body) +
                                ", which is not a movable body of the scene");
  }
  // clear the previous body's rows, write this one's (zeros kept: the structure stays the same)
  if (lastBody_ >= 0 && lastBody_ != q.body) {
    for (int k = 0; k < 6; ++k)
      lp_.modifyCoefficient(eq_.rowBase[static_cast<std::size_t>(lastBody_)] + k, lambda_, 0.0, true);
  }
  const auto w = eq_.wrench(q.body, q.p_W, q.e_W.normalized());
  for (int k = 0; k < 6; ++k)
    lp_.modifyCoefficient(eq_.rowBase[static_cast<std::size_t>(q.body)] + k, lambda_, w[k], true);
  lastBody_ = q.body;
  // the dual simplex re-solves faster here than the primal one, with the same values to 1e-12; dual
  // infeasibility (status 2) is the unbounded λ
  lp_.dual();
  if (lp_.status() != 0 && lp_.status() != 2) {
    lp_.allSlackBasis();  // numerical trouble on the warm start: solve once more from scratch
    lp_.primal();
  }
  if (lp_.status() == 2) return std::numeric_limits<double>::infinity();
  if (lp_.status() == 0) return std::max(0.0, lp_.primalColumnSolution()[lambda_]);
  throw std::runtime_error("robustness LP failed (CLP status " + std::to_string(lp_.status()) + ")");
}

}  // namespace detail

namespace {

class LimitAnalysisEngine final : public RobustnessEngine {
 public:
  LimitAnalysisEngine(std::shared_ptr<const StaticsModel> model, FrictionPyramid pyramid)
      : model_(std::move(model)), pyramid_(pyramid), lp_(*model_, pyramid_) {}

  std::string name() const override { return "lp"; }

  RobustnessResult evaluate(const RobustnessQuery& q) override {
    RobustnessResult r;
    if (lp_.unstable()) {
      r.sceneUnstable = true;
      return r;
    }
    r.value = lp_.solve(q);
    return r;
  }

  std::unique_ptr<RobustnessEngine> clone() const override {
    return std::make_unique<LimitAnalysisEngine>(model_, pyramid_);
  }

 private:
  std::shared_ptr<const StaticsModel> model_;
  FrictionPyramid pyramid_;
  detail::RobustnessLp lp_;
};

}  // namespace

std::unique_ptr<RobustnessEngine> makeLimitAnalysisEngine(const StaticsModel& model, const FrictionPyramid& pyramid) {
  return std::make_unique<LimitAnalysisEngine>(std::make_shared<const StaticsModel>(model), pyramid);
}

}  // namespace poise
