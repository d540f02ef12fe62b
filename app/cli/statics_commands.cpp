// stability / robustness / validate: the statics core from the command line (issue contract forms)
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_input.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "cli/statics_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/limits.h"
#include "poise/cloud/cloud_io.h"
#include "poise/cloud/point_cloud.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"
#include "poise/statics/stability.h"

namespace poise::cli {
namespace {

Json pyramidJson(const FrictionPyramid& p) {
  return {{"sides", p.sides}, {"type", p.circumscribed ? "circumscribed" : "inscribed"}};
}

// requireKind has refused an interpenetrating scene already
StaticsModel compileScene(const std::string& file) { return compile(requireKind(file, "poise-scene").scene); }

std::string describeBody(const StaticsModel& m, int i) {
  return i >= 0 ? m.bodies[static_cast<std::size_t>(i)].name : "";
}

// the robustness engine --engine names (validated by pyramidFrom)
std::unique_ptr<RobustnessEngine> engineFrom(const CommandLine& cl, const StaticsModel& model,
                                             const FrictionPyramid& pyramid) {
  return makeRobustnessEngine(cl.valueOr("engine", "lp"), model, pyramid, checkFrom(cl));
}

// the decoupled engine enumerates at most DecoupledOptions::maxGroupsPerBody toppling groups per body
void warnTruncated(std::ostream& err) {
  err << "warning: the decoupled engine stopped enumerating toppling groups at " << DecoupledOptions{}.maxGroupsPerBody
      << " per body; toppling values may be too high\n";
}

void warnIfTruncated(const RobustnessEngine& engine, std::ostream& err) {
  const auto* decoupled = dynamic_cast<const DecoupledEngine*>(&engine);
  if (decoupled && decoupled->groupsTruncated()) warnTruncated(err);
}

Json bodyNames(const StaticsModel& m, const std::vector<int>& bodies) {
  Json names = Json::array();
  for (int b : bodies) names.push_back(describeBody(m, b));
  return names;
}

// what governs a decoupled evaluation: the mode, both capacities, the bodies and the hinge axis or the
// sliding interfaces; with a check, its verdict and what it proved
void explainDecoupled(const StaticsModel& m, const DecoupledExplanation& x, Json& j) {
  j["mode"] = x.result.mode.empty() ? Json(nullptr) : Json(x.result.mode);
  // unchecked unless --check: then certified, uncertified, or exact (solved by the LP)
  j["certainty"] = certaintyName(x.result.certainty);
  if (x.result.certainty != RobustnessResult::Certainty::Unchecked) {
    j["decoupled"] = number(x.unchecked);
    j["proven_lower_bound"] =
        std::isinf(x.provenLowerBound) && x.provenLowerBound < 0 ? Json(nullptr) : number(x.provenLowerBound);
  }
  j["slip"] = number(x.slip);
  j["topple"] = number(x.topple);
  j["rotational_slip"] = number(x.rotation);
  if (x.result.mode == "rotational slip") {
    j["bodies"] = bodyNames(m, x.rotationBodies);
    j["axis"] = {{"point", vec(x.rotationCentre)}, {"direction", vec(x.rotationAxis)}, {"kind", "rotational slip"}};
  } else if (x.result.mode == "slip") {
    j["bodies"] = bodyNames(m, x.slipBodies);
    Json sliding = Json::array();
    for (int i : x.slidingInterfaces) {
      const ContactInterface& c = m.interfaces[static_cast<std::size_t>(i)];
      sliding.push_back({describeBody(m, c.a), describeBody(m, c.b)});
    }
    j["sliding_interfaces"] = sliding;
  } else if (x.result.mode == "topple") {
    j["bodies"] = bodyNames(m, x.toppleBodies);
    // a four-bar linkage's coupler translates when its two supports are alike: it has no axis of its own
    const bool translates = x.axisDirection.isZero();
    j["axis"] = {{"point", translates ? Json(nullptr) : vec(x.axisPoint)},
                 {"direction", translates ? Json(nullptr) : vec(x.axisDirection)},
                 {"kind", x.axisKind}};
    j["sliding_contacts"] = x.slidingContacts;
    j["dragging_contacts"] = x.draggingContacts;
    j["upper_bound"] = x.upperBound();  // admissible for the LP too: R_lp <= this value
  }
}

// --poses / --queries: {"line": n, ...answer(line)} per line, {"line": n, "error": "..."} and the same on
// stderr for a bad one
LineCounts answerNumberedLines(std::istream& in, const std::string& name, std::ostream& out, std::ostream& err,
                               const std::function<Json(const std::string&)>& answer) {
  return answerLines(
      in, 64 * 1024, "longer than", out,
      [&](const std::string& line, std::size_t number) {
        Json j{{"line", number}};
        j.update(answer(line));
        return j;
      },
      [&](std::size_t number, const std::string& message) {
        err << name << ": line " << number << ": " << message << "\n";
        return Json{{"line", number}, {"error", message}};
      });
}

// --poses / --queries: stdin for "-", else the file (a missing one named as scenes are)
std::istream& openLines(const std::string& path, std::ifstream& file) {
  if (path == "-") return std::cin;
  file.open(path, std::ios::binary);
  if (!file) throw InputError(path, std::string("cannot read: ") + std::strerror(errno) + ". Check the path.");
  return file;
}

}  // namespace

Pose poseOption(const CommandLine& cl, const std::string& name, const std::string& form) {
  const auto v = cl.numbers(name, 7, form);
  Pose X;
  X.position = {v[0], v[1], v[2]};
  try {
    X.orientation = unitQuaternion(v[3], v[4], v[5], v[6], "--" + name);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return X;
}

Json robustnessAnswer(const StaticsModel& model, RobustnessEngine& engine, const Eigen::Vector3d& p_W,
                      const Eigen::Vector3d& e_W) {
  const int body = bodyAtPoint(model, p_W, 1e-6);
  if (body < 0) throw std::invalid_argument("point: not on the surface of any movable body (within 1e-6 m)");
  // the decoupled engine says what governs each answer, as the single-point form does
  if (auto* decoupled = dynamic_cast<DecoupledEngine*>(&engine)) {
    const DecoupledExplanation x = decoupled->explain({body, p_W, e_W});
    Json j = {{"robustness", number(x.result.value)},
              {"body", describeBody(model, body)},
              {"point", vec(p_W)},
              {"direction", vec(e_W)}};
    explainDecoupled(model, x, j);
    return j;
  }
  const RobustnessResult r = engine.evaluate({body, p_W, e_W});
  return {{"robustness", number(r.value)},
          {"body", describeBody(model, body)},
          {"point", vec(p_W)},
          {"direction", vec(e_W)}};
}

std::vector<OptionSpec> pyramidOptions() {
  return {
      {"engine", "NAME",
       "robustness engine: lp (limit-analysis LP), decoupled (Nadeau & Kelly + four-bar linkages and rotational slip),"
       " decoupled-paper (Nadeau & Kelly's candidates only)",
       "lp"},
      {"pyramid-sides", "N", "edges of the linearised friction cone", "8"},
      {"circumscribed", "", "use the circumscribed pyramid (default: inscribed, inside the exact cone)", ""}};
}

std::vector<OptionSpec> withPyramid(std::vector<OptionSpec> options) {
  auto p = pyramidOptions();
  options.insert(options.end(), p.begin(), p.end());
  return options;
}

DecoupledOptions::Check checkFrom(const CommandLine& cl) {
  const auto check = cl.value("check");
  if (!check) return DecoupledOptions::Check::Off;
  const std::string engine = cl.valueOr("engine", "lp");
  if (engine == "lp")
    throw UsageError("--check: the lp engine is exact; --check applies to --engine decoupled or decoupled-paper");
  if (*check == "flag") return DecoupledOptions::Check::Flag;
  if (*check == "lp") return DecoupledOptions::Check::LpFallback;
  throw UsageError("--check: unknown check \"" + *check + "\"; available: flag, lp");
}

FrictionPyramid pyramidFrom(const CommandLine& cl) {
  FrictionPyramid p;
  p.sides = static_cast<int>(cl.integer("pyramid-sides", 8, 3, 64));
  p.circumscribed = cl.flag("circumscribed");
  const std::string engine = cl.valueOr("engine", "lp");
  const auto names = robustnessEngineNames();
  if (std::find(names.begin(), names.end(), engine) == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw UsageError("--engine: unknown engine \"" + engine + "\"; available: " + known);
  }
  return p;
}

int stability(const std::vector<std::string>& args, std::ostream& out, std::ostream&) {
  CommandLine cl("stability <scene.json>",
                 "Tests static equilibrium: is there a set of contact forces inside the friction pyramids that\n"
                 "balances gravity on every movable body (an LP solved with COIN-OR CLP)? Prints JSON with the\n"
                 "verdict, the equilibrium residual (max over bodies of |sum of wrenches| / weight), the number of\n"
                 "point contacts and the contact interfaces. Exit 0 whenever the test ran (stable or not).",
                 withPyramid({}), 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const FrictionPyramid pyramid = pyramidFrom(cl);
  const StaticsModel model = compileScene(cl.positional()[0]);
  const auto start = std::chrono::steady_clock::now();
  const StabilityReport r = checkStability(model, pyramid);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  Json j;
  j["stable"] = r.stable;
  j["residual"] = r.stable ? Json(r.maxResidual) : Json(nullptr);
  j["contacts"] = model.pointContactCount();
  if (!r.stable) j["unstable_body"] = r.unstableBody;
  Json interfaces = Json::array();
  for (const auto& c : model.interfaces) {
    const char* kind = c.kind == ContactInterface::Kind::Polygon   ? "polygon"
                       : c.kind == ContactInterface::Kind::Segment ? "segment"
                                                                   : "point";
    interfaces.push_back({{"bodies", {model.bodies[c.a].name, model.bodies[c.b].name}},
                          {"kind", kind},
                          {"points", c.points.size()},
                          {"mu", c.points.empty() ? 0.0 : c.points.front().mu}});
  }
  j["interfaces"] = interfaces;
  j["pyramid"] = pyramidJson(pyramid);
  j["time_ms"] = ms;
  out << j.dump(2) << "\n";
  return kSuccess;
}

namespace {

// robustness --queries: one answer line per query line
int robustnessQueries(const CommandLine& cl, const FrictionPyramid& pyramid, const std::string& file, std::ostream& out,
                      std::ostream& err) {
  const std::string queriesFile = *cl.value("queries");
  if (cl.value("point") || cl.value("direction") || cl.value("out")) {
    throw UsageError("--queries: without --point, --direction and --out (one result line per query on stdout)");
  }
  std::ifstream queriesIn;
  std::istream& in = openLines(queriesFile, queriesIn);
  const StaticsModel model = compileScene(file);
  auto engine = engineFrom(cl, model, pyramid);
  warnIfTruncated(*engine, err);
  const StabilityReport stability = checkStability(model, pyramid);
  if (!stability.stable) {
    err << file << ": " << sceneUnstableText(stability.unstableBody) << "\n";
    return kTaskFailed;
  }
  const LineCounts n =
      answerNumberedLines(in, queriesFile == "-" ? "stdin" : queriesFile, out, err, [&](const std::string& line) {
        const auto [p_W, e_W] = queryFromJson(parseLine(line, kQueryForms));
        return robustnessAnswer(model, *engine, p_W, e_W);
      });
  err << "robustness: " << n.answered << " quer(ies) answered, " << n.failed << " bad line(s)\n";
  return n.failed ? kBadInput : kSuccess;
}

// robustness --point --direction: one push, explained when the engine is a decoupled one
int robustnessAtPoint(const CommandLine& cl, const FrictionPyramid& pyramid, const std::string& file, std::ostream& out,
                      std::ostream& err) {
  const auto p = cl.numbers("point", 3, "x,y,z");
  const auto d = cl.numbers("direction", 3, "dx,dy,dz");
  const Eigen::Vector3d p_W(p[0], p[1], p[2]);
  // scaled norms: 1.7e308,1.7e308,0 is the direction (1, 1, 0)/√2, not an overflow to 0
  const DirectionNorm direction = normalizeDirection(Eigen::Vector3d(d[0], d[1], d[2]));
  if (direction.norm < 1e-12)
    throw UsageError("--direction: must not be the zero vector, got \"" + *cl.value("direction") + "\"");
  const Eigen::Vector3d e_W = direction.unit;
  const StaticsModel model = compileScene(file);
  const int body = bodyAtPoint(model, p_W, 1e-6);
  if (body < 0) {
    throw UsageError("--point " + *cl.value("point") +
                     ": not on the surface of any movable body (within 1e-6 m); pick a point on a face, "
                     "e.g. from `poise --no-gui cloud`");
  }
  auto engine = engineFrom(cl, model, pyramid);
  warnIfTruncated(*engine, err);
  auto* decoupled = dynamic_cast<DecoupledEngine*>(engine.get());
  const DecoupledExplanation x = decoupled ? decoupled->explain({body, p_W, e_W}) : DecoupledExplanation{};
  const RobustnessResult r = decoupled ? x.result : engine->evaluate({body, p_W, e_W});
  Json j;
  if (r.sceneUnstable) {
    j["robustness"] = nullptr;
    j["scene_unstable"] = true;
    out << j.dump(2) << "\n";
    err << file << ": " << sceneUnstableText(checkStability(model, pyramid).unstableBody) << "\n";
    return kTaskFailed;
  }
  j["robustness"] = number(r.value);
  j["body"] = describeBody(model, body);
  j["unit"] = "N";
  j["point"] = vec(p_W);
  j["direction"] = vec(e_W);
  j["engine"] = engine->name();
  if (decoupled) explainDecoupled(model, x, j);
  j["pyramid"] = pyramidJson(pyramid);
  out << j.dump(2) << "\n";
  return kSuccess;
}

// --direction or --tilt: the pushes of the field (default: into the surface)
PushField pushFieldFrom(const CommandLine& cl) {
  PushField push;
  if (cl.value("direction") && cl.value("tilt")) throw UsageError("--direction and --tilt: give one of them, not both");
  if (cl.value("direction")) {
    const auto d = cl.numbers("direction", 3, "dx,dy,dz");
    push.kind = PushField::Kind::Fixed;
    const DirectionNorm direction = normalizeDirection(Eigen::Vector3d(d[0], d[1], d[2]));
    if (direction.norm < 1e-12)
      throw UsageError("--direction: must not be the zero vector, got \"" + *cl.value("direction") + "\"");
    push.direction = direction.unit;
  } else if (cl.value("tilt")) {
    push.kind = PushField::Kind::Tilted;
    push.tiltDegrees = cl.real("tilt", 0, 0, 180, "degrees");
    push.seed = cl.seed("seed", 0);
  }
  return push;
}

// robustness --points N --out: the heatmap field, into the surface or along a push field
int robustnessHeatmap(const CommandLine& cl, const FrictionPyramid& pyramid, const std::string& file,
                      std::ostream& err) {
  const PushField push = pushFieldFrom(cl);
  const std::string outPath = cl.output("out");
  const Document doc = requireKind(file, "poise-scene");
  const StaticsModel model = compile(doc.scene);
  CloudOptions co;
  co.points = cl.limited("points", 1024, 1, inputLimits().fieldPoints, raisedInputLimits().fieldPoints, "points");
  co.seed = cl.seed("seed", 0);
  PointCloud cloud = sampleSurfaceCloud(makeSceneGeometry(doc.scene), co);
  SceneFieldOptions fo;
  fo.engine = cl.valueOr("engine", "lp");
  fo.pyramid = pyramid;
  fo.check = checkFrom(cl);
  fo.push = push;
  fo.threads = static_cast<int>(cl.integer("threads", 0, 0, 256));
  const auto start = std::chrono::steady_clock::now();
  SceneField computed;
  {
    TerminalProgress progress(err);
    try {
      computed = sceneRobustnessField(model, cloud, fo, &progress);
    } catch (const SceneUnstable& e) {
      progress.finish();
      err << file << ": " << e.what() << "\n";
      return kTaskFailed;
    } catch (const Cancelled&) {
      progress.finish();
      err << "robustness: stopped; nothing was written\n";
      return kTaskFailed;
    }
  }
  if (computed.groupsTruncated) warnTruncated(err);
  const std::vector<RobustnessQuery>& queries = computed.queries;
  const std::vector<RobustnessResult>& results = computed.results;
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  auto& field = cloud.addScalar("robustness");
  for (std::size_t i = 0; i < results.size(); ++i) field.values[i] = results[i].value;
  const RobustnessSummary s = summarise(field.values);  // before more scalars move `field`
  if (push.kind != PushField::Kind::Inward) {
    for (int k = 0; k < 3; ++k) {
      auto& component = cloud.addScalar(std::string("push_") + "xyz"[k]);
      for (std::size_t i = 0; i < queries.size(); ++i) component.values[i] = queries[i].e_W[k];
    }
  }
  // with a check: 1 where the value is certified or the LP's, 0 where it is not certified
  std::size_t counts[4] = {0, 0, 0, 0};
  for (const auto& r : results) ++counts[static_cast<int>(r.certainty)];
  const bool checked = checkFrom(cl) != DecoupledOptions::Check::Off;
  if (checked) {
    auto& certified = cloud.addScalar("certified");
    for (std::size_t i = 0; i < results.size(); ++i) {
      certified.values[i] = results[i].certainty == RobustnessResult::Certainty::Uncertified ? 0.0 : 1.0;
    }
  }
  writeCloud(cloud, outPath, cl.flag("ascii") ? CloudEncoding::Ascii : CloudEncoding::Binary);
  char line[256];
  std::snprintf(line, sizeof line,
                "robustness field: %zu points in %.1f ms; min %.6g N, median %s N, max finite %.6g N, %zu infinite\n",
                cloud.size(), ms, s.min, std::isinf(s.median) ? "inf" : std::to_string(s.median).c_str(), s.maxFinite,
                s.infinite);
  err << line;
  if (push.kind != PushField::Kind::Inward) err << "pushed " << push.describe() << "\n";
  if (checked) {
    err << "checked: " << counts[static_cast<int>(RobustnessResult::Certainty::Certified)] << " certified, "
        << counts[static_cast<int>(RobustnessResult::Certainty::Uncertified)] << " not certified (may overestimate), "
        << counts[static_cast<int>(RobustnessResult::Certainty::Exact)] << " solved by the LP\n";
  }
  err << "wrote " << outPath << "\n";
  return kSuccess;
}
}  // namespace

int robustness(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl(
      "robustness <scene.json> (--point x,y,z --direction dx,dy,dz | --queries <file.jsonl|-> |\n"
      "                         --points N [--seed S] [--direction dx,dy,dz | --tilt DEG] --out field.ply)",
      "R(p, e): the largest force (N) along the unit direction e at the surface point p of a movable body\n"
      "before any body of the scene moves; \"inf\" when no such force moves it. With --point, prints JSON.\n"
      "Without it, evaluates the heatmap field e = -n(p) (a push into the surface) on N seeded surface\n"
      "points of the movable bodies and writes them as a PLY/PCD cloud with a \"robustness\" scalar\n"
      "(+inf stored as IEEE inf); timing and min/median/max-finite go to stderr. The field may push along\n"
      "one --direction at every point instead, or along -n turned by a seeded random angle up to --tilt\n"
      "degrees about a random axis in the face; the cloud then carries the push as push_x/y/z scalars.\n"
      "--queries answers many\n"
      "points in one process: one per line, [x,y,z,dx,dy,dz] or {\"point\": [...], \"direction\": [...]}, '-' for\n"
      "stdin; one JSON result line each as it goes, an \"error\" object for a bad line (then exit 2).",
      withPyramid({{"point", "x,y,z", "application point on a movable body's surface (m, world frame)", ""},
                   {"direction", "dx,dy,dz",
                    "force direction (normalised; must not be zero); with --points, of every point", ""},
                   {"tilt", "DEG", "field: push along -n turned by up to DEG degrees (seeded by --seed)", ""},
                   {"queries", "FILE", "many points and directions, one per line ('-' = stdin)", ""},
                   {"points", "N", "field: number of surface points", "1024"},
                   {"seed", "S", "field: seed of the surface cloud", "0"},
                   {"threads", "T", "field: worker threads (0 = all cores)", "0"},
                   {"ascii", "", "field: write an ASCII file", ""},
                   {"out", "FILE", "field: output .ply or .pcd (written atomically)", ""},
                   {"check", "MODE",
                    "decoupled engines: check each value against equilibria of the LP on the same pyramid: flag "
                    "(say per point whether it is certified, at most 2 % above the LP) or lp (solve uncertified "
                    "points by the LP)",
                    ""}}),
      1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const FrictionPyramid pyramid = pyramidFrom(cl);
  const std::string file = cl.positional()[0];
  if (cl.value("queries")) return robustnessQueries(cl, pyramid, file, out, err);
  if (cl.value("point")) return robustnessAtPoint(cl, pyramid, file, out, err);
  return robustnessHeatmap(cl, pyramid, file, err);
}

int validate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl(
      "validate <scene.json> [--object cube] (--pose x,y,z,qx,qy,qz,qw | --poses <file.jsonl|->)",
      "Is the object valid at this pose? Penetration-free (no scene body deeper than\n"
      "penetration_tolerance), in contact (touching a movable body, or a fixed one if the scene allows),\n"
      "and stable (the stability LP with the object added). Also the min and median robustness of the\n"
      "scene after placing over a seeded surface cloud (+inf counted). Quaternion (x, y, z, w), metres,\n"
      "world frame of the scene file. Exit 0 whenever the evaluation ran, valid or not.\n"
      "--poses checks many poses in one process: one per line, [x,y,z,qx,qy,qz,qw] or an object with\n"
      "\"position\" and \"quaternion\" (a dataset's placements.jsonl as it is), '-' for stdin; it prints\n"
      "one JSON result per line as it goes, with the input's \"line\" number, and for a bad line an\n"
      "object with \"error\" (then exit 2 after the last line).",
      withPyramid({{"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
                   {"pose", "x,y,z,qx,qy,qz,qw", "pose of the object in the scene", ""},
                   {"poses", "FILE", "many poses, one per line ('-' = stdin); one result line each", ""},
                   {"robustness-points", "N", "points for the post-placement robustness (0: skip)", "1024"},
                   {"seed", "S", "seed of that cloud", "0"}}),
      1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const FrictionPyramid pyramid = pyramidFrom(cl);
  const std::string objectFile = cl.valueOr("object", "cube");
  const auto posesFile = cl.value("poses");
  if (posesFile && cl.value("pose")) throw UsageError("--pose and --poses: give one of them, not both");
  if (!posesFile && !cl.value("pose")) throw UsageError("missing --pose x,y,z,qx,qy,qz,qw (or --poses <file.jsonl>)");
  Pose X_WO;
  if (!posesFile) X_WO = poseOption(cl, "pose");
  std::ifstream posesIn;
  std::istream& in = posesFile ? openLines(*posesFile, posesIn) : std::cin;
  const Document object = requireKind(objectFile, "poise-object");
  const std::string file = cl.positional()[0];
  const Document scene = requireKind(file, "poise-scene");
  const PlacementEvaluator evaluator(scene.scene, object.scene.bodies.front(), object.scene.baseDirectory);
  ValidityOptions vo;
  vo.pyramid = pyramid;
  vo.robustnessPoints =
      cl.limited("robustness-points", 1024, 0, inputLimits().fieldPoints, raisedInputLimits().fieldPoints, "points");
  vo.engine = cl.valueOr("engine", "lp");
  vo.computeRobustness = vo.robustnessPoints > 0;
  vo.seed = cl.seed("seed", 0);
  const auto check = [&](const Pose& X) {
    const auto start = std::chrono::steady_clock::now();
    const ValidityReport r = evaluator.evaluate(X, vo);
    Json j = validityJson(r);
    j["pose"] = poseJson(X);
    j["time_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return j;
  };
  if (!posesFile) {
    out << check(X_WO).dump(2) << "\n";
    return kSuccess;
  }
  const LineCounts n =
      answerNumberedLines(in, *posesFile == "-" ? "stdin" : *posesFile, out, err,
                          [&](const std::string& line) { return check(poseFromJson(parseLine(line, kPoseForms))); });
  err << "validate: " << n.answered << " pose(s) checked, " << n.failed << " bad line(s)\n";
  return n.failed ? kBadInput : kSuccess;
}

}  // namespace poise::cli
