#pragma once
// JSON inputs shared by the line-oriented forms (validate --poses, robustness --queries) and `serve`: poses,
// robustness queries, and a bounded line reader. Errors are std::invalid_argument with the message to show.
#include <Eigen/Core>
#include <functional>
#include <istream>
#include <ostream>
#include <string>
#include <utility>

#include "cli/json_output.h"
#include "poise/geometry/geometry.h"

namespace poise::cli {

inline const char* const kPoseForms = "[x, y, z, qx, qy, qz, qw] or {\"position\": [...], \"quaternion\": [...]}";
inline const char* const kQueryForms = "[x, y, z, dx, dy, dz] or {\"point\": [...], \"direction\": [...]}";

/// a unit quaternion from (x, y, z, w), scaled first (1e200 components do not overflow); zero is refused
Eigen::Quaterniond unitQuaternion(double x, double y, double z, double w, const std::string& what);
/// `text` as JSON, or "not JSON; expected <forms>"
Json parseLine(const std::string& text, const std::string& forms);
/// [x, y, z, qx, qy, qz, qw], or an object with "position" [3] and "quaternion" [4] (other keys ignored: a
/// dataset's placements.jsonl reads as it is), or an object whose "pose" is such an object
Pose poseFromJson(Json j);
/// the pose of simulate's --placement file `file` holding `text`: a pose, plan's output, or sample's output
/// (its candidate `candidate`, or its best for -1); InputError naming the file otherwise
Pose placementFromText(const std::string& text, const std::string& file, long long candidate);
/// [x, y, z, dx, dy, dz] or {"point": [3], "direction": [3]}; the direction normalised, zero refused
std::pair<Eigen::Vector3d, Eigen::Vector3d> queryFromJson(const Json& j);
/// one line of at most `limit` bytes (without its newline); a longer one is consumed to its end and flagged
/// by `tooLong`; false at the end of the input
bool boundedLine(std::istream& in, std::string& line, std::size_t limit, bool& tooLong);

struct LineCounts {
  std::size_t answered = 0, failed = 0;
};
/// reads `in` line by line as it comes (blank lines skipped) and writes one JSON line each, flushed:
/// answer(line, number), or failure(number, message) for a line whose answer throws or that is longer than
/// `limit` bytes (message "<tooLong> <limit> bytes"); invalid UTF-8 in an answer is replaced
LineCounts answerLines(std::istream& in, std::size_t limit, const std::string& tooLong, std::ostream& out,
                       const std::function<Json(const std::string& line, std::size_t number)>& answer,
                       const std::function<Json(std::size_t number, const std::string& message)>& failure);

}  // namespace poise::cli
