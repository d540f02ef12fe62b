#include "poise/placement/validity.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "poise/cloud/point_cloud.h"
#include "poise/statics/scene_robustness.h"

namespace poise {
namespace {

std::string metres(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g m", v);
  return buf;
}

// a contact supports the object when its normal into the object is within ~87° of straight up
constexpr double kSupportCosine = 0.05;

bool boxesTouch(const Aabb& a, const Aabb& b, double grow) {
  return (a.min.array() <= b.max.array() + grow).all() && (b.min.array() <= a.max.array() + grow).all();
}

// the report's reasons, in the order a user reads them: penetration first, then what follows from it
void explainInvalid(ValidityReport& r, bool touchesMovable, const SceneSettings& settings) {
  if (!r.penetrationFree) {
    r.reasons.push_back("penetrates " + r.penetratedBody + " by " + metres(r.maxPenetration) + " (tolerance " +
                        metres(settings.penetrationTolerance) + ")");
  }
  // a penetrating placement is first of all that: what follows from it is said as a consequence, so that
  // the reasons never contradict each other ("penetrates top" beside "not in contact")
  const bool penetrating = !r.penetrationFree;
  if (!r.inContact) {
    if (r.contactBodies.empty() && penetrating) {
      r.reasons.push_back("so no resting contact: inside " + r.penetratedBody +
                          ", it meets no surface within the contact tolerance of " + metres(settings.contactTolerance));
    } else if (r.contactBodies.empty()) {
      r.reasons.push_back("not in contact: no body within the contact tolerance of " +
                          metres(settings.contactTolerance));
    } else if (touchesMovable) {
      r.reasons.push_back(
          "not supported by a movable body: it touches movable bodies only beside or above it "
          "(placement_on_fixed is false)");
    } else {
      r.reasons.push_back(
          "not in contact with a movable body: touches only fixed bodies (placement_on_fixed is false)");
    }
  }
  if (!r.stable) {
    r.reasons.push_back(std::string(penetrating ? "so unstable as placed" : "unstable") +
                        ": no contact forces balance " +
                        (r.unstableBody.empty() ? std::string("the assembly") : r.unstableBody));
  }
}

}  // namespace

PlacementEvaluator::PlacementEvaluator(const SceneSpec& scene, const BodySpec& object,
                                       const std::string& objectBaseDirectory)
    : scene_(scene), sceneGeometry_(makeSceneGeometry(scene)) {
  Diagnostics diag;
  auto g = makeBodyGeometry(object, objectBaseDirectory, diag, object.name, "/object");
  if (!g) throw InputError(diag);
  objectGeometry_ = *g;
  objectHull_B_ = ConvexPolyhedron::fromConvexMesh(objectGeometry_.hull_B);
  for (const TriangleMesh& part : objectGeometry_.parts_B)
    objectSolids_B_.push_back(ConvexPolyhedron::fromConvexMesh(part));
  if (objectSolids_B_.empty()) objectSolids_B_.push_back(objectHull_B_);
  objectMaterial_ = object.material;
  std::vector<std::string> materials;
  for (const auto& b : scene.bodies) materials.push_back(b.material);
  sceneModel_ = compile(sceneGeometry_, materials, scene.settings);
}

StaticsModel PlacementEvaluator::placedModel(const Pose& X_WO) const {
  StaticsModel model = sceneModel_;
  StaticsBody o;
  o.name = objectGeometry_.name;
  o.mass = objectGeometry_.mass.mass;
  o.com_W = X_WO * objectGeometry_.mass.centerOfMass;
  o.hull_W = objectHull_B_.transformed(X_WO.isometry());
  if (!objectGeometry_.parts_B.empty()) o.parts_W = objectSolids_W(X_WO);
  o.material = objectMaterial_;
  const int objectIndex = static_cast<int>(model.bodies.size());
  const double tol = scene_.settings.contactTolerance;
  const Aabb objectBox = o.hull_W.bounds();
  model.bodies.push_back(std::move(o));
  for (std::size_t i = 0; i < sceneModel_.bodies.size(); ++i) {
    if (boxesTouch(sceneModel_.bodies[i].hull_W.bounds(), objectBox, tol)) {
      addPairInteractions(model, static_cast<int>(i), objectIndex);
    }
  }
  return model;
}

std::vector<ConvexPolyhedron> PlacementEvaluator::objectSolids_W(const Pose& X_WO) const {
  std::vector<ConvexPolyhedron> out;
  for (const ConvexPolyhedron& solid : objectSolids_B_) out.push_back(solid.transformed(X_WO.isometry()));
  return out;
}

PoseClearance PlacementEvaluator::clearance(const Pose& X_WO) const {
  PoseClearance c;
  const std::vector<ConvexPolyhedron> object_W = objectSolids_W(X_WO);
  c.gap = std::numeric_limits<double>::infinity();
  // solid by solid: a compound body's parts (its hull would fill its cavities), a one-shape body's hull
  for (const StaticsBody& b : sceneModel_.bodies) {
    for (const ConvexPolyhedron* other_W : b.solids()) {
      const Aabb other = other_W->bounds();
      for (const ConvexPolyhedron& solid_W : object_W) {
        const Aabb box = solid_W.bounds();
        if (boxesTouch(other, box, 0)) {
          const double depth = penetrationDepth(solid_W, *other_W);
          if (depth > c.penetration) {
            c.penetration = depth;
            c.penetrated = b.name;
          }
        }
        // the boxes' distance bounds the solids' from below: no nearer than the nearest so far, no query
        const Eigen::Vector3d apart = (other.min - box.max).cwiseMax(box.min - other.max).cwiseMax(0.0);
        if (apart.norm() >= c.gap) continue;
        const double gap = separationDistance(solid_W, *other_W);
        if (gap < c.gap) {
          c.gap = gap;
          c.nearest = b.name;
        }
      }
    }
  }
  if (!std::isfinite(c.gap)) c.gap = 0;
  return c;
}

ValidityReport PlacementEvaluator::evaluate(const Pose& X_WO, const ValidityOptions& options) const {
  ValidityReport r;
  const StaticsModel model = placedModel(X_WO);
  const int objectIndex = static_cast<int>(model.bodies.size()) - 1;
  for (const auto& p : model.penetrations) {
    if (p.b != objectIndex && p.a != objectIndex) continue;
    r.penetrationFree = false;
    if (p.depth > r.maxPenetration) {
      r.maxPenetration = p.depth;
      r.penetratedBody = model.bodies[p.a == objectIndex ? p.b : p.a].name;
    }
  }
  // docs/statics.md: a placement must be supported by a movable body, i.e. touch one whose surface pushes the
  // object up against gravity (a vertical wall beside it does not count)
  const Eigen::Vector3d up = scene_.settings.gravity.norm() > 0 ? Eigen::Vector3d(-scene_.settings.gravity.normalized())
                                                                : Eigen::Vector3d::UnitZ();
  bool supportedByMovable = false, touchesMovable = false;
  for (const auto& c : model.interfaces) {
    if (c.a != objectIndex && c.b != objectIndex) continue;
    const StaticsBody& other = model.bodies[c.a == objectIndex ? c.b : c.a];
    const Eigen::Vector3d nIntoObject =
        c.b == objectIndex ? c.points.front().n_W : Eigen::Vector3d(-c.points.front().n_W);
    const bool supports = nIntoObject.dot(up) > kSupportCosine;
    // a body met by several parts (of a compound object or scene body) is named once
    const auto addOnce = [&](std::vector<std::string>& names) {
      if (std::find(names.begin(), names.end(), other.name) == names.end()) names.push_back(other.name);
    };
    addOnce(r.contactBodies);
    if (supports) addOnce(r.supportBodies);
    touchesMovable = touchesMovable || !other.fixed;
    supportedByMovable = supportedByMovable || (!other.fixed && supports);
  }
  r.inContact = supportedByMovable || (scene_.settings.placementOnFixed && !r.contactBodies.empty());
  const StabilityReport stability = checkStability(model, options.pyramid);
  r.stable = stability.stable;
  r.unstableBody = stability.unstableBody;
  r.valid = r.penetrationFree && r.inContact && r.stable;

  explainInvalid(r, touchesMovable, scene_.settings);

  if (options.computeRobustness && r.stable) {
    std::vector<BodyGeometry> placed = sceneGeometry_;
    placed.push_back(objectGeometry_);
    placed.back().X_WB = X_WO;
    CloudOptions cloud;
    cloud.points = options.robustnessPoints;
    cloud.seed = options.seed;
    const PointCloud pc = sampleSurfaceCloud(placed, cloud);
    SceneFieldOptions field;
    field.engine = options.engine;
    field.pyramid = options.pyramid;
    field.threads = options.threads;
    field.checkScene = false;  // stable as placed (and a penetrating one is already invalid)
    const std::vector<double> values = sceneRobustnessField(model, pc, field).values();
    const RobustnessSummary s = summarise(values);
    r.robustnessComputed = true;
    r.minRobustness = s.min;
    r.medianRobustness = s.median;
  }
  return r;
}

BatchValidity validateBatch(const PlacementEvaluator& evaluator, const std::vector<Pose>& poses,
                            const ValidityOptions& options, BatchRobustness which) {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  BatchValidity batch;
  ValidityOptions first = options;
  first.computeRobustness = which == BatchRobustness::Stable && options.computeRobustness;
  const auto tValid = Clock::now();
  for (const Pose& X : poses) batch.reports.push_back(evaluator.evaluate(X, first));
  batch.validitySeconds = since(tValid);
  if (which != BatchRobustness::Valid) return batch;
  ValidityOptions full = options;
  full.computeRobustness = true;
  const auto tRobust = Clock::now();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (batch.reports[i].valid) batch.reports[i] = evaluator.evaluate(poses[i], full);
  }
  batch.robustnessSeconds = since(tRobust);
  return batch;
}

}  // namespace poise
