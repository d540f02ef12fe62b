#include "poise/scene/scene_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/base/parameters.h"
#include "poise/geometry/mesh_import.h"

namespace poise {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

std::string pointerEscape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

std::string child(const std::string& path, const std::string& key) { return path + "/" + pointerEscape(key); }
std::string child(const std::string& path, std::size_t index) { return path + "/" + std::to_string(index); }

std::string joinKeys(const std::vector<std::string>& keys) {
  std::string out;
  for (std::size_t i = 0; i < keys.size(); ++i) out += (i ? ", " : "") + keys[i];
  return out;
}

constexpr double kMaxLength = 1e4;   // m: box sizes and positions
constexpr double kMaxMass = 1e9;     // kg
constexpr double kMaxDensity = 1e5;  // kg/m^3 (osmium: 2.26e4)
constexpr double kMaxGravity = 1e3;  // m/s^2 per component (about 100 g)
constexpr double kMaxScale = 1e4;    // mesh scale factors

std::string typeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "an object";
    case Json::value_t::array:
      return "an array";
    case Json::value_t::string:
      return "a string";
    case Json::value_t::boolean:
      return "a boolean";
    case Json::value_t::binary:
      return "binary data";
    case Json::value_t::discarded:
      return "nothing";
    default:
      return "a number";
  }
}

// JSON text of j, stopping once `out` passes `limit` characters or the nesting passes 16 levels: a
// value nested 100,000 deep must not overflow the stack when it is quoted in a message
void dumpBounded(const Json& j, std::string& out, std::size_t limit, int depth) {
  if (out.size() > limit) return;
  if (depth > 16) {
    out += "...";
    return;
  }
  if (j.is_object() || j.is_array()) {
    out += j.is_object() ? '{' : '[';
    bool first = true;
    for (auto it = j.begin(); it != j.end() && out.size() <= limit; ++it) {
      if (!first) out += ',';
      first = false;
      if (j.is_object()) out += Json(it.key()).dump() + ":";
      dumpBounded(*it, out, limit, depth + 1);
    }
    out += j.is_object() ? '}' : ']';
    return;
  }
  out += j.dump();
}

std::string shortDump(const Json& j) {
  std::string s;
  dumpBounded(j, s, 60, 0);
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// "an array [1,2]", "a string \"x\"", but plain "null" for null
std::string typedDump(const Json& j) { return j.is_null() ? std::string("null") : typeName(j) + " " + shortDump(j); }

std::string numberText(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // integers print without ".0" so messages read "got -1", as users wrote them
  if (std::floor(v) == v && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  return Json(v).dump();
}

// the SAX interface reports every failure (syntax or number overflow) with its byte position
struct Sax : nlohmann::detail::json_sax_dom_parser<Json> {
  explicit Sax(Json& j) : json_sax_dom_parser(j, false) {}
  // nesting beyond the limit stops the parse: no document of the format comes close
  bool start_object(std::size_t n) { return deeper() && json_sax_dom_parser::start_object(n); }
  bool start_array(std::size_t n) { return deeper() && json_sax_dom_parser::start_array(n); }
  bool end_object() {
    --depth;
    return json_sax_dom_parser::end_object();
  }
  bool end_array() {
    --depth;
    return json_sax_dom_parser::end_array();
  }
  bool deeper() {
    if (++depth <= inputLimits().jsonDepth) return true;
    failed = tooDeep = true;
    return false;
  }
  std::size_t depth = 0;
  bool tooDeep = false;
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& lastToken, const Exception& ex) {
    failed = true;
    // a number overflow is reported at the end of the number: point at its start
    const bool atTokenEnd = ex.id == 406 && position >= lastToken.size() && !lastToken.empty();
    byte = atTokenEnd ? position - lastToken.size() + 1 : position;
    what = ex.what();
    overflow = ex.id == 406;
    return false;
  }
  bool failed = false, overflow = false;
  std::size_t byte = 0;
  std::string what;
};

// one parse of one document; collects every problem instead of stopping at the first
class Reader {
 public:
  Reader(std::string file, std::string baseDirectory, bool checkMeshes)
      : file_(std::move(file)), base_(std::move(baseDirectory)), checkMeshes_(checkMeshes) {}

  Diagnostics diag;

  void error(const std::string& path, const std::string& msg) { diag.error(file_, path, msg); }
  void warning(const std::string& path, const std::string& msg) { diag.warning(file_, path, msg); }

  bool checkObject(const Json& j, const std::string& path, const std::string& what) {
    if (j.is_object()) return true;
    error(path, "must be " + what + " (a JSON object), got " + typedDump(j));
    return false;
  }

  void checkKeys(const Json& j, const std::string& path, const std::vector<std::string>& known) {
    for (const auto& [key, value] : j.items()) {
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        error(child(path, key),
              "unknown key \"" + key + "\"; known keys here: " + joinKeys(known) + ". Remove it or fix its spelling.");
      }
    }
  }

  // reads a finite number; reports wrong type and NaN/inf
  std::optional<double> number(const Json& j, const std::string& path, const std::string& unit) {
    if (!j.is_number()) {
      error(path, "must be a number" + (unit.empty() ? std::string() : " in " + unit) + ", got " + typedDump(j));
      return std::nullopt;
    }
    const double v = j.get<double>();
    if (!std::isfinite(v)) {
      error(path, "must be a finite number, got " + numberText(v));
      return std::nullopt;
    }
    return v;
  }

  std::optional<double> positive(const Json& j, const std::string& path, const std::string& unit) {
    auto v = number(j, path, unit);
    if (v && *v <= 0) {
      error(path, "must be > 0 " + unit + ", got " + numberText(*v));
      return std::nullopt;
    }
    return v;
  }

  // physical inputs are bounded (docs/scene-format.md, "Limits"): beyond these the statics lose every digit
  // (a 1e308 kg body gave a null residual) and no scene of a placement task needs them
  bool withinLimit(double v, double limit, const std::string& path, const std::string& unit) {
    if (std::abs(v) <= limit) return true;
    error(path, "must be at most " + numberText(limit) + " " + unit + " in magnitude, got " + numberText(v) +
                    " (Poise's limit for this field; check the units)");
    return false;
  }

  std::optional<Eigen::VectorXd> vector(const Json& j, const std::string& path, int n, const std::string& unit,
                                        const std::string& meaning) {
    if (!j.is_array() || static_cast<int>(j.size()) != n) {
      error(path, "must be an array of " + std::to_string(n) + " numbers (" + meaning + "), got " + shortDump(j));
      return std::nullopt;
    }
    Eigen::VectorXd v(n);
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      auto x = number(j[i], child(path, i), unit);
      if (x)
        v[i] = *x;
      else
        ok = false;
    }
    if (!ok) return std::nullopt;
    return v;
  }

  std::optional<std::string> string(const Json& j, const std::string& path) {
    if (!j.is_string()) {
      error(path, "must be a string, got " + typedDump(j));
      return std::nullopt;
    }
    return j.get<std::string>();
  }

  std::optional<bool> boolean(const Json& j, const std::string& path) {
    if (!j.is_boolean()) {
      error(path, "must be true or false, got " + shortDump(j));
      return std::nullopt;
    }
    return j.get<bool>();
  }

  void header(const Json& root, const std::string& expectedFormat) {
    if (!root.contains("format")) {
      error("/format", "missing required field \"format\"; add \"format\": \"" + expectedFormat + "\"");
    } else if (!root["format"].is_string() || root["format"].get<std::string>() != expectedFormat) {
      error("/format", "must be \"" + expectedFormat + "\", got " + shortDump(root["format"]));
    }
    if (!root.contains("version")) {
      error("/version", "missing required field \"version\"; add \"version\": " + std::to_string(kSceneFormatVersion));
    } else if (!root["version"].is_number_integer()) {
      error("/version", "must be an integer, got " + shortDump(root["version"]));
    } else if (root["version"].get<long long>() != kSceneFormatVersion) {
      error("/version", "unsupported version " + root["version"].dump() + "; this Poise reads version " +
                            std::to_string(kSceneFormatVersion) + ". Use a newer Poise or convert the file.");
    }
  }

  // a body's shape; `inPart`: one part of a compound shape (a box or a mesh with an optional "pose")
  void shape(const Json& j, const std::string& path, ShapeSpec& out, bool inPart = false) {
    if (!checkObject(j, path, "a shape {\"type\": \"box\" | \"mesh\", ...}")) return;
    if (!j.contains("type")) {
      error(path, "missing required field \"type\"; use \"box\" (with \"size\") or \"mesh\" (with \"file\")");
      return;
    }
    auto type = string(j["type"], child(path, "type"));
    if (!type) return;
    if (*type == "box") {
      out.kind = ShapeSpec::Kind::Box;
      checkKeys(j, path,
                inPart ? std::vector<std::string>{"type", "size", "pose"} : std::vector<std::string>{"type", "size"});
      if (!j.contains("size")) {
        error(path, "missing required field \"size\" (full box size [x, y, z] in m)");
        return;
      }
      const std::string sp = child(path, "size");
      if (auto v = vector(j["size"], sp, 3, "m", "full size x, y, z in m")) {
        for (int i = 0; i < 3; ++i) {
          if ((*v)[i] <= 0) {
            error(child(sp, i), "must be > 0 m, got " + numberText((*v)[i]));
          } else {
            withinLimit((*v)[i], kMaxLength, child(sp, i), "m");
          }
        }
        out.size = v->head<3>();
      }
    } else if (*type == "mesh") {
      out.kind = ShapeSpec::Kind::Mesh;
      checkKeys(j, path,
                inPart ? std::vector<std::string>{"type", "file", "scale", "pose"}
                       : std::vector<std::string>{"type", "file", "scale"});
      if (!j.contains("file")) {
        error(path, "missing required field \"file\" (mesh file path, relative to the scene file)");
      } else if (auto f = string(j["file"], child(path, "file"))) {
        out.meshFile = *f;
        if (f->empty()) {
          error(child(path, "file"), "must name a mesh file, got \"\"");
        } else if (checkMeshes_) {
          const std::string resolved = resolvePath(base_, *f);
          Diagnostics meshDiag;
          importMesh(resolved, meshDiag, file_, child(path, "file"));
          diag.append(meshDiag);
        }
      }
      if (j.contains("scale")) {
        const std::string sp = child(path, "scale");
        const Json& s = j["scale"];
        if (s.is_number()) {
          if (auto v = positive(s, sp, ""); v && withinLimit(*v, kMaxScale, sp, ""))
            out.scale = Eigen::Vector3d::Constant(*v);
        } else if (auto v = vector(s, sp, 3, "", "scale along x, y, z")) {
          for (int i = 0; i < 3; ++i) {
            if ((*v)[i] <= 0) {
              error(child(sp, i), "must be > 0, got " + numberText((*v)[i]));
            } else {
              withinLimit((*v)[i], kMaxScale, child(sp, i), "");
            }
          }
          out.scale = v->head<3>();
        }
      }
    } else if (*type == "compound" && !inPart) {
      out.kind = ShapeSpec::Kind::Compound;
      checkKeys(j, path, {"type", "parts"});
      compoundParts(j, path, out);
    } else if (inPart) {
      error(child(path, "type"), "unknown part type \"" + *type + "\"; a part is a \"box\" or a (convex) \"mesh\"");
    } else {
      error(child(path, "type"), "unknown shape type \"" + *type + "\"; use \"box\", \"mesh\" or \"compound\"");
    }
  }

  // "parts": two or more boxes or convex meshes, each with an optional "pose" in the body frame
  void compoundParts(const Json& j, const std::string& path, ShapeSpec& out) {
    const std::string pp = child(path, "parts");
    if (!j.contains("parts")) {
      error(path,
            "missing required field \"parts\" (two or more boxes or convex meshes, each with a \"pose\" in the "
            "body frame)");
      return;
    }
    if (!j["parts"].is_array() || j["parts"].size() < 2) {
      error(pp, "expected an array of two or more parts, got " + j["parts"].dump() +
                    "; a body of one part is a \"box\" or a \"mesh\"");
      return;
    }
    for (std::size_t i = 0; i < j["parts"].size(); ++i) {
      const Json& item = j["parts"][i];
      const std::string ip = child(pp, i);
      ShapeSpec one;
      shape(item, ip, one, true);
      ShapePart part = partFromShape(one);
      if (item.is_object() && item.contains("pose")) pose(item["pose"], child(ip, "pose"), part.X_BP);
      out.parts.push_back(part);
    }
  }

  void pose(const Json& j, const std::string& path, Pose& out) {
    if (!checkObject(j, path, "a pose {\"position\": [x, y, z], \"quaternion\": [x, y, z, w]}")) return;
    checkKeys(j, path, {"position", "quaternion", "rpy_deg"});
    if (!j.contains("position")) {
      error(path, "missing required field \"position\" ([x, y, z] in m)");
    } else if (auto v = vector(j["position"], child(path, "position"), 3, "m", "x, y, z in m")) {
      for (int i = 0; i < 3; ++i) withinLimit((*v)[i], kMaxLength, child(child(path, "position"), i), "m");
      out.position = v->head<3>();
    }
    if (j.contains("quaternion") && j.contains("rpy_deg")) {
      error(path, "give either \"quaternion\" or \"rpy_deg\", not both");
      return;
    }
    if (j.contains("quaternion")) {
      const std::string qp = child(path, "quaternion");
      if (auto v = vector(j["quaternion"], qp, 4, "", "x, y, z, w")) {
        const QuaternionNorm qn = normalizeQuaternion((*v)[0], (*v)[1], (*v)[2], (*v)[3]);  // no overflow at 1e308
        const double norm = qn.norm;
        if (norm < 1e-6) {
          error(qp, "quaternion has norm " + numberText(norm) +
                        " (near zero) and is no rotation; give a unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]");
          return;
        }
        Eigen::Quaterniond q((*v)[3], (*v)[0], (*v)[1], (*v)[2]);
        if (std::abs(norm - 1) > 1e-9) {
          q = qn.unit;
          const std::string normText = std::isinf(norm) ? std::string("above 1.8e308") : Json(norm).dump();
          warning(qp, "quaternion has norm " + normText + "; normalised to [" + Json(q.x()).dump() + ", " +
                          Json(q.y()).dump() + ", " + Json(q.z()).dump() + ", " + Json(q.w()).dump() + "]");
        }
        out.orientation = q;
      }
    } else if (j.contains("rpy_deg")) {
      if (auto v = vector(j["rpy_deg"], child(path, "rpy_deg"), 3, "degrees", "roll, pitch, yaw in degrees")) {
        out.orientation = quaternionFromRpyDegrees(v->head<3>());
      }
    }
  }

  void color(const Json& j, const std::string& path, Eigen::Vector3d& out) {
    if (j.is_string()) {
      const std::string s = j.get<std::string>();
      bool ok = s.size() == 7 && s[0] == '#' && s.find_first_not_of("0123456789abcdefABCDEF", 1) == std::string::npos;
      if (!ok) {
        error(path, "must be [r, g, b] in [0, 1] or \"#rrggbb\", got " + shortDump(j));
        return;
      }
      for (int i = 0; i < 3; ++i) out[i] = std::stoi(s.substr(1 + 2 * i, 2), nullptr, 16) / 255.0;
      return;
    }
    if (auto v = vector(j, path, 3, "", "r, g, b in [0, 1]")) {
      for (int i = 0; i < 3; ++i) {
        if ((*v)[i] < 0 || (*v)[i] > 1) error(child(path, i), "must be in [0, 1], got " + numberText((*v)[i]));
      }
      out = v->head<3>();
    }
  }

  std::optional<BodySpec> body(const Json& j, const std::string& path) {
    if (!checkObject(j, path, "a body")) return std::nullopt;
    BodySpec b;
    const std::size_t errorsBefore = diag.errorCount();
    checkKeys(j, path, {"name", "shape", "pose", "mass", "density", "material", "fixed", "color"});
    if (!j.contains("name")) {
      error(path, "missing required field \"name\" (a unique string)");
    } else if (auto n = string(j["name"], child(path, "name"))) {
      if (n->empty()) error(child(path, "name"), "must not be empty; give the body a unique name");
      b.name = *n;
    }
    if (!j.contains("shape")) {
      error(path, "missing required field \"shape\" ({\"type\": \"box\", \"size\": [x, y, z]} or a mesh)");
    } else {
      shape(j["shape"], child(path, "shape"), b.shape);
    }
    if (!j.contains("pose")) {
      error(path, "missing required field \"pose\" ({\"position\": [x, y, z], \"quaternion\": [0, 0, 0, 1]})");
    } else {
      pose(j["pose"], child(path, "pose"), b.X_WB);
    }
    if (j.contains("fixed")) {
      if (auto f = boolean(j["fixed"], child(path, "fixed"))) b.fixed = *f;
    }
    if (j.contains("mass")) {
      if (auto m = positive(j["mass"], child(path, "mass"), "kg")) {
        withinLimit(*m, kMaxMass, child(path, "mass"), "kg");
        b.mass = *m;  // kept even beyond the limit: one error, not a second "missing mass"
      } else
        b.mass = 0;  // keep "present" for the mass/density check below
    }
    if (j.contains("density")) {
      if (auto d = positive(j["density"], child(path, "density"), "kg/m^3")) {
        withinLimit(*d, kMaxDensity, child(path, "density"), "kg/m^3");
        b.density = *d;
      } else
        b.density = 0;
    }
    if (b.mass && b.density) {
      error(path, "give either \"mass\" (kg) or \"density\" (kg/m^3), not both");
    } else if (!b.mass && !b.density && !b.fixed) {
      error(path,
            "missing \"mass\" (kg) or \"density\" (kg/m^3); every movable body needs one. "
            "Set \"mass\" or \"density\", or mark the body \"fixed\": true.");
    }
    if (j.contains("material")) {
      if (auto m = string(j["material"], child(path, "material"))) {
        if (m->empty()) error(child(path, "material"), "must not be empty; use \"default\" or a material name");
        b.material = *m;
      }
    }
    if (j.contains("color")) color(j["color"], child(path, "color"), b.color);
    if (diag.errorCount() != errorsBefore) return std::nullopt;
    return b;
  }

  void settings(const Json& j, const std::string& path, SceneSettings& s) {
    if (!checkObject(j, path, "the scene settings")) return;
    std::vector<std::string> known = {"gravity", "friction_pairs", "placement_on_fixed"};
    for (const auto& p : sceneParameters()) known.emplace_back(p.key);
    checkKeys(j, path, known);
    if (j.contains("gravity")) {
      if (auto v = vector(j["gravity"], child(path, "gravity"), 3, "m/s^2", "acceleration x, y, z in m/s^2")) {
        for (int i = 0; i < 3; ++i) withinLimit((*v)[i], kMaxGravity, child(child(path, "gravity"), i), "m/s^2");
        s.gravity = v->head<3>();
      }
    }
    for (const auto& p : sceneParameters()) {
      if (!j.contains(p.key)) continue;
      const std::string pp = child(path, p.key);
      auto v = number(j[p.key], pp, p.unit);
      if (!v) continue;
      const std::string unit = *p.unit ? std::string(" ") + p.unit : std::string();
      if (p.minExclusive ? *v <= p.minValue : *v < p.minValue) {
        error(pp, std::string("must be ") + (p.minExclusive ? "> " : ">= ") + numberText(p.minValue) + unit + ", got " +
                      numberText(*v) + " (" + p.help + ")");
        continue;
      }
      if (*v > p.maxValue) {
        error(pp, "must be <= " + numberText(p.maxValue) + unit + ", got " + numberText(*v) + " (" + p.help + ")");
        continue;
      }
      const std::string key = p.key;
      if (key == "default_friction")
        s.defaultFriction = *v;
      else if (key == "contact_tolerance")
        s.contactTolerance = *v;
      else if (key == "penetration_tolerance")
        s.penetrationTolerance = *v;
    }
    if (j.contains("placement_on_fixed")) {
      if (auto b = boolean(j["placement_on_fixed"], child(path, "placement_on_fixed"))) s.placementOnFixed = *b;
    }
    if (j.contains("friction_pairs")) {
      const std::string fp = child(path, "friction_pairs");
      const Json& pairs = j["friction_pairs"];
      if (!pairs.is_array()) {
        error(fp, "must be an array of {\"materials\": [a, b], \"mu\": x}, got " + shortDump(pairs));
        return;
      }
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const std::string ip = child(fp, i);
        if (!checkObject(pairs[i], ip, "a friction pair {\"materials\": [a, b], \"mu\": x}")) continue;
        checkKeys(pairs[i], ip, {"materials", "mu"});
        FrictionPair pair;
        bool ok = true;
        const Json& m = pairs[i].contains("materials") ? pairs[i]["materials"] : Json();
        if (!m.is_array() || m.size() != 2 || !m[0].is_string() || !m[1].is_string()) {
          error(child(ip, "materials"), "must be two material names [\"a\", \"b\"], got " + shortDump(m));
          ok = false;
        } else {
          pair.materialA = m[0].get<std::string>();
          pair.materialB = m[1].get<std::string>();
        }
        if (!pairs[i].contains("mu")) {
          error(ip, "missing required field \"mu\" (friction coefficient >= 0)");
          ok = false;
        } else if (auto mu = number(pairs[i]["mu"], child(ip, "mu"), "")) {
          if (*mu < 0) {
            error(child(ip, "mu"), "must be >= 0, got " + numberText(*mu));
            ok = false;
          }
          pair.mu = *mu;
        } else {
          ok = false;
        }
        if (ok) s.frictionPairs.push_back(pair);
      }
    }
  }

  std::optional<Json> parse(const std::string& text) {
    // the JSON reader stops at a NUL as at the end of the text ("unexpected end of input"): say what it is
    if (const auto nul = text.find('\0'); nul != std::string::npos) {
      diag.error(file_, "",
                 "is not a JSON text: it holds a NUL byte at byte " + std::to_string(nul + 1) +
                     " (a binary or damaged file?)");
      return std::nullopt;
    }
    Json root;
    Sax sax(root);
    Json::sax_parse(text, &sax);
    if (!sax.failed) return root;
    if (sax.tooDeep) {
      const InputLimits& l = inputLimits();
      const std::size_t raised = raisedInputLimits().jsonDepth;
      diag.error(file_, "",
                 "invalid file: nested more than " + std::to_string(l.jsonDepth) +
                     " levels deep (the limit; the format needs 5)" +
                     (l.jsonDepth < raised ? "; pass --raise-limits to allow up to " + std::to_string(raised)
                                           : std::string()));
      return std::nullopt;
    }
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < sax.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string what = sax.what;
    if (what.rfind("[json.exception.", 0) == 0) what = what.substr(what.find(']') + 2);
    const auto pos = what.find("syntax error");
    if (pos != std::string::npos) what = what.substr(pos);
    if (sax.overflow) what += "; numbers must be finite (JSON has no NaN or infinity)";
    diag.error(file_, "",
               "line " + std::to_string(line) + ", column " + std::to_string(col) + ": invalid JSON: " + what);
    return std::nullopt;
  }

 private:
  std::string file_;
  std::string base_;
  bool checkMeshes_;
};

OrderedJson vec(const Eigen::VectorXd& v) {
  OrderedJson a = OrderedJson::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

OrderedJson poseToJson(const Pose& X) {
  const auto& q = X.orientation;
  return {{"position", vec(X.position)}, {"quaternion", {q.x(), q.y(), q.z(), q.w()}}};
}

OrderedJson partToJson(const ShapePart& part) {
  OrderedJson j;
  if (part.mesh) {
    j["type"] = "mesh";
    j["file"] = part.meshFile;
    j["scale"] = vec(part.scale);
  } else {
    j["type"] = "box";
    j["size"] = vec(part.size);
  }
  j["pose"] = poseToJson(part.X_BP);
  return j;
}

OrderedJson bodyToJson(const BodySpec& b) {
  OrderedJson j;
  j["name"] = b.name;
  OrderedJson shape;
  if (b.shape.kind == ShapeSpec::Kind::Box) {
    shape["type"] = "box";
    shape["size"] = vec(b.shape.size);
  } else if (b.shape.kind == ShapeSpec::Kind::Mesh) {
    shape["type"] = "mesh";
    shape["file"] = b.shape.meshFile;
    shape["scale"] = vec(b.shape.scale);
  } else {
    shape["type"] = "compound";
    shape["parts"] = OrderedJson::array();
    for (const ShapePart& part : b.shape.parts) shape["parts"].push_back(partToJson(part));
  }
  j["shape"] = shape;
  const auto& q = b.X_WB.orientation;
  j["pose"] = {{"position", vec(b.X_WB.position)}, {"quaternion", {q.x(), q.y(), q.z(), q.w()}}};
  if (b.mass) j["mass"] = *b.mass;
  if (b.density) j["density"] = *b.density;
  j["material"] = b.material;
  j["fixed"] = b.fixed;
  j["color"] = vec(b.color);
  return j;
}

std::string readForParse(const std::string& path, Diagnostics& diag) {
  try {
    return readFile(path, FileKind::Document);
  } catch (const InputError& e) {
    diag.append(e.diagnostics());
    return {};
  }
}

}  // namespace

namespace {

// a parsed document as a scene (root empty: the text did not parse, its diagnostics are in r)
LoadResult<SceneSpec> sceneFrom(Reader& r, std::optional<Json>& root, const std::string& baseDirectory) {
  LoadResult<SceneSpec> result;
  if (root && r.checkObject(*root, "", "a scene")) {
    SceneSpec scene;
    scene.baseDirectory = baseDirectory;
    r.header(*root, "poise-scene");
    r.checkKeys(*root, "", {"format", "version", "name", "description", "settings", "bodies", "object"});
    if (root->contains("name")) {
      if (auto n = r.string((*root)["name"], "/name")) {
        // the name labels the scene's files in a dataset: nothing that is read as a path or a line
        const bool control =
            std::any_of(n->begin(), n->end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
        if (*n == "." || *n == ".." || n->find_first_of("/\\") != std::string::npos || control) {
          r.error(
              "/name",
              Json(*n).dump() +
                  ": a scene's name may not be \".\" or \"..\" nor hold \"/\", \"\\\" or control "
                  "characters (it labels the scene's files in a dataset); give a plain name such as \"kitchen-table\"");
        } else {
          scene.name = *n;
        }
      }
    }
    if (root->contains("description")) {
      if (auto d = r.string((*root)["description"], "/description")) scene.description = *d;
    }
    if (root->contains("settings")) r.settings((*root)["settings"], "/settings", scene.settings);
    if (!root->contains("bodies")) {
      r.error("/bodies", "missing required field \"bodies\" (an array of bodies)");
    } else if (!(*root)["bodies"].is_array()) {
      r.error("/bodies", "must be an array of bodies, got " + typeName((*root)["bodies"]));
    } else {
      const Json& bodies = (*root)["bodies"];
      if (bodies.empty()) r.error("/bodies", "a scene needs at least one body, got an empty array");
      const std::size_t limit = inputLimits().bodies;
      if (bodies.size() > limit) {
        r.error("/bodies", aboveLimit(bodies.size(), limit, raisedInputLimits().bodies, "bodies"));
      }
      std::map<std::string, std::string> firstUse;
      for (std::size_t i = 0; i < bodies.size() && i < limit; ++i) {
        const std::string bp = child("/bodies", i);
        // names are checked for duplicates even when the rest of the body has errors
        if (bodies[i].is_object() && bodies[i].contains("name") && bodies[i]["name"].is_string()) {
          const std::string n = bodies[i]["name"].get<std::string>();
          auto [it, inserted] = firstUse.emplace(n, child(bp, "name"));
          if (!inserted) {
            r.error(child(bp, "name"),
                    "duplicate body name \"" + n + "\" (also at " + it->second + "); body names must be unique");
          }
        }
        if (auto b = r.body(bodies[i], bp)) scene.bodies.push_back(*b);
      }
    }
    if (root->contains("object")) {
      if (auto o = r.body((*root)["object"], "/object")) {
        if (o->fixed) r.error("/object/fixed", "the object to place cannot be fixed; set \"fixed\": false");
        scene.object = *o;
      }
    }
    if (!r.diag.hasErrors()) result.value = std::move(scene);
  }
  result.diagnostics = std::move(r.diag);
  return result;
}

// a parsed document as an object file
LoadResult<ObjectSpec> objectFrom(Reader& r, std::optional<Json>& root, const std::string& baseDirectory) {
  LoadResult<ObjectSpec> result;
  if (root && r.checkObject(*root, "", "an object file")) {
    r.header(*root, "poise-object");
    r.checkKeys(*root, "", {"format", "version", "description", "object"});
    if (root->contains("description")) r.string((*root)["description"], "/description");
    std::optional<BodySpec> body;
    if (!root->contains("object")) {
      r.error("/object", "missing required field \"object\" (the body to place)");
    } else if ((body = r.body((*root)["object"], "/object"))) {
      if (body->fixed) r.error("/object/fixed", "the object to place cannot be fixed; set \"fixed\": false");
    }
    if (!r.diag.hasErrors() && body) result.value = ObjectSpec{*body, baseDirectory};
  }
  result.diagnostics = std::move(r.diag);
  return result;
}

}  // namespace

LoadResult<SceneSpec> parseScene(const std::string& text, const std::string& file, const std::string& baseDirectory,
                                 bool checkMeshFiles) {
  Reader r(file, baseDirectory, checkMeshFiles);
  auto root = r.parse(text);
  return sceneFrom(r, root, baseDirectory);
}

LoadResult<SceneSpec> loadScene(const std::string& path, bool checkMeshFiles) {
  LoadResult<SceneSpec> result;
  const std::string text = readForParse(path, result.diagnostics);
  if (result.diagnostics.hasErrors()) return result;
  return parseScene(text, path, parentDirectory(path), checkMeshFiles);
}

LoadResult<ObjectSpec> parseObject(const std::string& text, const std::string& file, const std::string& baseDirectory,
                                   bool checkMeshFiles) {
  Reader r(file, baseDirectory, checkMeshFiles);
  auto root = r.parse(text);
  return objectFrom(r, root, baseDirectory);
}

LoadResult<ObjectSpec> loadObject(const std::string& path, bool checkMeshFiles) {
  LoadResult<ObjectSpec> result;
  const std::string text = readForParse(path, result.diagnostics);
  if (result.diagnostics.hasErrors()) return result;
  return parseObject(text, path, parentDirectory(path), checkMeshFiles);
}

SceneOrObject loadSceneOrObject(const std::string& path, bool checkMeshFiles) {
  SceneOrObject out;
  out.format = "poise-scene";
  const std::string text = readForParse(path, out.scene.diagnostics);
  if (out.scene.diagnostics.hasErrors()) return out;
  Reader r(path, parentDirectory(path), checkMeshFiles);
  auto root = r.parse(text);
  if (root && root->is_object() && root->contains("format") && (*root)["format"] == "poise-object") {
    out.format = "poise-object";
    out.object = objectFrom(r, root, parentDirectory(path));
  } else {
    out.scene = sceneFrom(r, root, parentDirectory(path));
  }
  return out;
}

std::string detectFormat(const std::string& path) {
  std::ifstream in(path);
  if (!in) return {};
  try {
    const Json j = Json::parse(in);
    if (j.is_object() && j.contains("format") && j["format"].is_string()) {
      const auto f = j["format"].get<std::string>();
      if (f == "poise-scene" || f == "poise-object") return f;
    }
  } catch (const std::exception&) {
  }
  return {};
}

std::string sceneToJson(const SceneSpec& scene) {
  OrderedJson j;
  j["format"] = "poise-scene";
  j["version"] = kSceneFormatVersion;
  j["name"] = scene.name;
  if (!scene.description.empty()) j["description"] = scene.description;
  const auto& s = scene.settings;
  OrderedJson settings;
  settings["gravity"] = vec(s.gravity);
  settings["default_friction"] = s.defaultFriction;
  settings["contact_tolerance"] = s.contactTolerance;
  settings["penetration_tolerance"] = s.penetrationTolerance;
  settings["placement_on_fixed"] = s.placementOnFixed;
  OrderedJson pairs = OrderedJson::array();
  for (const auto& p : s.frictionPairs) pairs.push_back({{"materials", {p.materialA, p.materialB}}, {"mu", p.mu}});
  settings["friction_pairs"] = pairs;
  j["settings"] = settings;
  OrderedJson bodies = OrderedJson::array();
  for (const auto& b : scene.bodies) bodies.push_back(bodyToJson(b));
  j["bodies"] = bodies;
  if (scene.object) j["object"] = bodyToJson(*scene.object);
  return j.dump(2) + "\n";
}

std::string objectToJson(const ObjectSpec& object) {
  OrderedJson j;
  j["format"] = "poise-object";
  j["version"] = kSceneFormatVersion;
  j["object"] = bodyToJson(object.body);
  return j.dump(2) + "\n";
}

void saveScene(const SceneSpec& scene, const std::string& path) {
  SceneSpec copy = scene;
  std::vector<BodySpec*> bodies;
  for (auto& b : copy.bodies) bodies.push_back(&b);
  if (copy.object) bodies.push_back(&*copy.object);
  rebaseMeshPaths(bodies, scene.baseDirectory, parentDirectory(path));
  writeFileAtomically(path, sceneToJson(copy));
}

void saveObject(const ObjectSpec& object, const std::string& path) {
  ObjectSpec copy = object;
  rebaseMeshPaths({&copy.body}, object.baseDirectory, parentDirectory(path));
  writeFileAtomically(path, objectToJson(copy));
}

}  // namespace poise
