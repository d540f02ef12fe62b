#include "cli/json_input.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "poise/base/diagnostics.h"

namespace poise::cli {
namespace {

std::vector<double> numbers(const Json& a, std::size_t n, const std::string& name) {
  if (!a.is_array() || a.size() != n)
    throw std::invalid_argument(name + ": expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> v;
  for (const auto& x : a) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw std::invalid_argument(name + ": expected finite numbers, got " + x.dump());
    }
    v.push_back(x.get<double>());
  }
  return v;
}

}  // namespace

Eigen::Quaterniond unitQuaternion(double x, double y, double z, double w, const std::string& what) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(w)) {
    throw std::invalid_argument(what + ": the quaternion (qx, qy, qz, qw) must be finite numbers; identity is 0,0,0,1");
  }
  const QuaternionNorm q = normalizeQuaternion(x, y, z, w);
  if (q.norm == 0)
    throw std::invalid_argument(what + ": the quaternion (qx, qy, qz, qw) is zero, no rotation; identity is 0,0,0,1");
  if (q.norm < 1e-6) {
    char norm[32];
    std::snprintf(norm, sizeof norm, "%g", q.norm);
    throw std::invalid_argument(what + ": the quaternion (qx, qy, qz, qw) has norm " + norm +
                                ", too near zero to be a rotation; give a unit quaternion (identity is 0,0,0,1)");
  }
  return q.unit;
}

Json parseLine(const std::string& text, const std::string& forms) {
  // nesting is counted before parsing: no input form needs more than a few levels
  constexpr int kDepth = 64;
  int depth = 0;
  bool inString = false, escaped = false;
  for (const char c : text) {
    if (inString) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        inString = false;
    } else if (c == '"') {
      inString = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kDepth) throw std::invalid_argument("nested deeper than " + std::to_string(kDepth) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  try {
    return Json::parse(text);
  } catch (const std::exception&) {
    throw std::invalid_argument("not JSON; expected " + forms);
  }
}

Pose poseFromJson(Json j) {
  Pose X;
  if (j.is_array()) {
    const auto v = numbers(j, 7, "the pose");
    X.position = {v[0], v[1], v[2]};
    X.orientation = unitQuaternion(v[3], v[4], v[5], v[6], "the pose");
    return X;
  }
  if (j.is_object() && j.contains("pose") && j["pose"].is_object()) j = Json(j["pose"]);
  if (!j.is_object() || !j.contains("position") || !j.contains("quaternion")) {
    throw std::invalid_argument("expected [x, y, z, qx, qy, qz, qw] or an object with \"position\" and \"quaternion\"");
  }
  const auto p = numbers(j["position"], 3, "position");
  const auto q = numbers(j["quaternion"], 4, "quaternion");
  X.position = {p[0], p[1], p[2]};
  X.orientation = unitQuaternion(q[0], q[1], q[2], q[3], "quaternion");
  return X;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> queryFromJson(const Json& j) {
  std::vector<double> v;
  if (j.is_array()) {
    v = numbers(j, 6, "the query");
  } else if (j.is_object() && j.contains("point") && j.contains("direction")) {
    v = numbers(j["point"], 3, "point");
    const auto d = numbers(j["direction"], 3, "direction");
    v.insert(v.end(), d.begin(), d.end());
  } else {
    throw std::invalid_argument("expected [x, y, z, dx, dy, dz] or an object with \"point\" and \"direction\"");
  }
  const DirectionNorm e = normalizeDirection(Eigen::Vector3d(v[3], v[4], v[5]));
  if (e.norm < 1e-12) throw std::invalid_argument("direction: must not be the zero vector");
  return {Eigen::Vector3d(v[0], v[1], v[2]), e.unit};
}

bool boundedLine(std::istream& in, std::string& line, std::size_t limit, bool& tooLong) {
  line.clear();
  tooLong = false;
  std::streambuf* sb = in.rdbuf();
  bool any = false;
  for (int c = sb->sbumpc(); c != std::char_traits<char>::eof(); c = sb->sbumpc()) {
    any = true;
    if (c == '\n') return true;
    if (line.size() < limit)
      line.push_back(static_cast<char>(c));
    else
      tooLong = true;
  }
  return any;
}

LineCounts answerLines(std::istream& in, std::size_t limit, const std::string& tooLong, std::ostream& out,
                       const std::function<Json(const std::string& line, std::size_t number)>& answer,
                       const std::function<Json(std::size_t number, const std::string& message)>& failure) {
  std::string line;
  bool overlong = false;
  std::size_t number = 0;
  LineCounts counts;
  while (boundedLine(in, line, limit, overlong)) {
    ++number;
    if (!overlong && line.find_first_not_of(" \t\r") == std::string::npos) continue;
    Json j;
    try {
      if (overlong) throw std::invalid_argument(tooLong + " " + std::to_string(limit) + " bytes");
      j = answer(line, number);
      ++counts.answered;
    } catch (const std::exception& e) {  // whatever one line causes is that line's answer
      j = failure(number, jsonErrorText(e.what()));
      ++counts.failed;
    }
    // invalid UTF-8 from a file's bytes quoted in a message is replaced, never a failure of the stream
    out << j.dump(-1, ' ', false, Json::error_handler_t::replace) << "\n" << std::flush;
  }
  return counts;
}

Pose placementFromText(const std::string& text, const std::string& file, long long candidate) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const std::exception&) {
    throw InputError(file,
                     "is not JSON; --placement expects a pose, plan's or sample's output, or x,y,z,qx,qy,qz,qw "
                     "(for plan --count's JSON Lines, give one line's file)");
  }
  try {
    if (j.is_object() && j.contains("candidates")) {
      const Json& list = j["candidates"];
      if (!list.is_array() || list.empty()) throw std::invalid_argument("\"candidates\" is empty");
      long long k = candidate;
      if (k < 0) {
        if (!j.contains("best") || !j["best"].is_number_integer()) {
          throw std::invalid_argument("no valid candidate (\"best\" is null); choose one with --candidate K");
        }
        k = j["best"].get<long long>();
        if (k < 0) throw std::invalid_argument("\"best\": " + std::to_string(k) + " is no candidate's index");
      }
      if (k >= static_cast<long long>(list.size())) {
        throw std::invalid_argument("--candidate " + std::to_string(k) + ": the file has " +
                                    std::to_string(list.size()) + " candidates (0 to " +
                                    std::to_string(list.size() - 1) + ")");
      }
      return poseFromJson(list[static_cast<std::size_t>(k)]);
    }
    if (candidate >= 0)
      throw std::invalid_argument("--candidate: the file is no sample output (it has no \"candidates\")");
    return poseFromJson(j);
  } catch (const std::invalid_argument& e) {
    throw InputError(file, std::string("--placement: ") + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file, "--placement: " + jsonErrorText(e.what()));
  }
}

}  // namespace poise::cli
