#pragma once
// JSON forms shared by the commands: numbers with +inf as "inf", poses, validity reports.
#include <nlohmann/json.hpp>

#include "poise/geometry/geometry.h"
#include "poise/placement/validity.h"

namespace poise::cli {

using Json = nlohmann::ordered_json;

/// finite numbers as numbers, ±inf as the strings "inf"/"-inf" (JSON has no infinity), NaN as null
Json number(double v);
Json vec(const Eigen::Vector3d& v);
/// {"position": [x, y, z], "quaternion": [x, y, z, w]} (+ "vector9" when asked)
Json poseJson(const Pose& X, bool withVector9 = false);
/// the validate command's fields: valid, penetration_free, in_contact, stable, reasons, robustness, ...
Json validityJson(const ValidityReport& r);

}  // namespace poise::cli
