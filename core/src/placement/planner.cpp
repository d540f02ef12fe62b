#include "poise/placement/planner.h"
#include "poise/statics/scene_robustness.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace poise {
namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// quantile of the robustness values with +inf sorted last
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

// index drawn with probability proportional to weights (cumulative sums given)
std::size_t draw(const std::vector<double>& cumulative, Rng& rng) {
  const double u = rng.uniform() * cumulative.back();
  const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), u);
  return std::min<std::size_t>(static_cast<std::size_t>(it - cumulative.begin()), cumulative.size() - 1);
}

}  // namespace

const char* variantName(PlannerOptions::Variant v) {
  return v == PlannerOptions::Variant::Robust ? "robust" : "uniform";
}

std::array<double, 9> poseVector(const Pose& X) {
  const Eigen::Matrix3d R = X.orientation.normalized().toRotationMatrix();
  return {X.position.x(), X.position.y(), X.position.z(), R(0, 0), R(1, 0), R(2, 0), R(0, 1), R(1, 1), R(2, 1)};
}

Pose Planner::matePose(const Eigen::Vector3d& a_O, const Eigen::Vector3d& na_O, const Eigen::Vector3d& b_O,
                       const Eigen::Vector3d& p_W, const Eigen::Vector3d& np_W, const Eigen::Vector3d& q_W) {
  // turn the object normal at a against the scene normal at p
  const Eigen::Quaterniond R1 = Eigen::Quaterniond::FromTwoVectors(na_O, -np_W);
  // then about the contact normal so that a→b points along p→q in the contact plane
  auto inPlane = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - v.dot(np_W) * np_W); };
  const Eigen::Vector3d dObject = inPlane(R1 * (b_O - a_O));
  const Eigen::Vector3d dScene = inPlane(q_W - p_W);
  Eigen::Quaterniond R = R1;
  if (dObject.norm() > 1e-9 && dScene.norm() > 1e-9) {
    const double angle = std::atan2(dObject.cross(dScene).dot(np_W), dObject.dot(dScene));
    R = Eigen::Quaterniond(Eigen::AngleAxisd(angle, np_W)) * R1;
  }
  Pose X;
  X.orientation = R.normalized();
  X.position = p_W - X.orientation * a_O;
  return X;
}

ValidityOptions PlannerOptions::validity(std::size_t robustnessPoints, int threads) const {
  ValidityOptions v;
  v.pyramid = pyramid;
  v.engine = engine;
  v.robustnessPoints = robustnessPoints;
  v.computeRobustness = robustnessPoints > 0;
  v.threads = threads;
  return v;
}

PlacementProblem::PlacementProblem(const SceneSpec& scene, const ObjectSpec& object, const PlannerOptions& options,
                                   Progress* progress)
    : options_(options), evaluator_(scene, object.body, object.baseDirectory) {
  CloudOptions sceneCloud;
  sceneCloud.points = options.scenePoints;
  sceneCloud.seed = options.cloudSeed;
  sceneCloud_ = sampleSurfaceCloud(evaluator_.sceneGeometry(), sceneCloud);
  BodyGeometry object_O = evaluator_.objectGeometry();
  object_O.X_WB = Pose();
  object_O.fixed = false;
  CloudOptions objectCloud;
  objectCloud.points = options.objectPoints;
  objectCloud.seed = Rng(options.cloudSeed).derive(1).next();
  objectCloud_ = sampleSurfaceCloud({object_O}, objectCloud);
  objectCom_O_ = object_O.mass.centerOfMass;

  // the scene's robustness field R(p, -n(p)), once
  const auto start = Clock::now();
  SceneFieldOptions field;
  field.engine = options.engine;
  field.pyramid = options.pyramid;
  field.unstableConsequence = "nothing can be placed on it";
  std::vector<double> robustness = sceneRobustnessField(evaluator_.sceneModel(), sceneCloud_, field, progress).values();
  robustnessSeconds_ = seconds(start, Clock::now());
  sceneCloud_.addScalar("robustness").values = std::move(robustness);
}

Planner::Planner(const SceneSpec& scene, const ObjectSpec& object, const PlannerOptions& options, Progress* progress)
    : Planner(std::make_shared<const PlacementProblem>(scene, object, options, progress)) {}

Planner::Planner(std::shared_ptr<const PlacementProblem> problem) : problem_(std::move(problem)) {
  const PlannerOptions& options = problem_->options();
  const std::vector<double>& robustness = problem_->robustness();
  // cap schedule bounds: quantiles of the field (+inf above every finite value)
  double maxFinite = 0, minPositive = std::numeric_limits<double>::infinity();
  for (double r : robustness) {
    if (std::isfinite(r)) maxFinite = std::max(maxFinite, r);
    if (r > 0) minPositive = std::min(minPositive, r);
  }
  if (maxFinite <= 0) maxFinite = 1;  // everything infinite (or zero): the weights are uniform anyway
  capHigh_ = std::min(quantile(robustness, options.capHighQuantile), maxFinite);
  capLow_ = std::min(std::max(quantile(robustness, options.capLowQuantile), std::min(minPositive, capHigh_)), capHigh_);
  if (!(capLow_ > 0)) capLow_ = capHigh_;
}

PlanResult Planner::plan(Rng& rng) const {
  const PointCloud& sceneCloud = problem_->sceneCloud();
  const PointCloud& objectCloud = problem_->objectCloud();
  const std::vector<double>& robustness = problem_->robustness();
  const PlacementEvaluator& evaluator = problem_->evaluator();
  const PlannerOptions& options = problem_->options();
  const Eigen::Vector3d& objectCom_O = problem_->objectCom_O();
  PlanResult result;
  const std::size_t n = sceneCloud.size(), m = objectCloud.size();
  std::vector<double> cumulative(n);
  const ValidityOptions validity = options.validity();
  for (int k = 0; k < options.maxIterations; ++k) {
    const auto t0 = Clock::now();
    // scene points: weights min(R, cap_k), the cap falling geometrically towards the low quantile
    const double f = options.maxIterations > 1 ? static_cast<double>(k) / (options.maxIterations - 1) : 1.0;
    const double cap = capHigh_ * std::pow(capLow_ / capHigh_, f);
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      total += options.variant == PlannerOptions::Variant::Uniform ? 1.0 : std::min(robustness[i], cap);
      cumulative[i] = total;
    }
    if (!(total > 0)) {  // no robust point at all: fall back to uniform
      for (std::size_t i = 0; i < n; ++i) cumulative[i] = static_cast<double>(i + 1);
    }
    const std::size_t p = draw(cumulative, rng);
    std::size_t q = draw(cumulative, rng);
    for (int retry = 0; q == p && retry < 8; ++retry) q = draw(cumulative, rng);
    // object points: a at random, b the one (of the candidates) whose line with a passes closest to the COM
    const std::size_t a = static_cast<std::size_t>(rng.below(m));
    const Eigen::Vector3d& pa = objectCloud.points[a];
    std::size_t b = a;
    double best = std::numeric_limits<double>::infinity();
    const std::size_t candidates = options.pairCandidates == 0 ? m : options.pairCandidates;
    for (std::size_t c = 0; c < candidates; ++c) {
      const std::size_t j = options.pairCandidates == 0 ? c : static_cast<std::size_t>(rng.below(m));
      const Eigen::Vector3d d = objectCloud.points[j] - pa;
      if (d.norm() < 1e-6) continue;
      const double distance = (objectCom_O - pa).cross(d).norm() / d.norm();
      if (distance < best) {
        best = distance;
        b = j;
      }
    }
    const Pose X = matePose(pa, objectCloud.normals[a], objectCloud.points[b], sceneCloud.points[p],
                            sceneCloud.normals[p], sceneCloud.points[q]);
    const auto t1 = Clock::now();
    const ValidityReport report = evaluator.evaluate(X, validity);
    const auto t2 = Clock::now();
    result.samplingSeconds += seconds(t0, t1);
    result.validationSeconds += seconds(t1, t2);
    result.iterations = k + 1;
    result.X_WO = X;
    result.report = report;
    if (report.valid) {
      result.success = true;
      return result;
    }
    result.penetrating += report.penetrationFree ? 0 : 1;
    result.noContact += report.inContact ? 0 : 1;
    result.unstable += report.stable ? 0 : 1;
  }
  return result;
}

}  // namespace poise
