#include "cli/json_output.h"

#include <cmath>

#include "poise/placement/planner.h"

namespace poise::cli {

Json number(double v) {
  if (std::isinf(v)) return v > 0 ? Json("inf") : Json("-inf");
  if (std::isnan(v)) return Json(nullptr);
  return Json(v);
}

Json vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json poseJson(const Pose& X, bool withVector9) {
  const auto& q = X.orientation;
  Json j = {{"position", vec(X.position)}, {"quaternion", {q.x(), q.y(), q.z(), q.w()}}};
  if (withVector9) j["vector9"] = poseVector(X);
  return j;
}

Json validityJson(const ValidityReport& r) {
  Json j;
  j["valid"] = r.valid;
  j["penetration_free"] = r.penetrationFree;
  j["in_contact"] = r.inContact;
  j["stable"] = r.stable;
  j["reasons"] = r.reasons;
  j["min_robustness"] = r.robustnessComputed ? number(r.minRobustness) : Json(nullptr);
  j["median_robustness"] = r.robustnessComputed ? number(r.medianRobustness) : Json(nullptr);
  j["contact_bodies"] = r.contactBodies;
  j["support_bodies"] = r.supportBodies;
  j["max_penetration"] = r.maxPenetration;
  return j;
}

}  // namespace poise::cli
