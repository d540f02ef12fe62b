// serve: JSON-lines requests on stdin, one JSON answer per line on stdout, scenes and planners cached
#include <sys/stat.h>

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <optional>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/forward.h"
#include "cli/json_input.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "cli/planner_options.h"
#include "cli/serve.h"
#include "cli/statics_options.h"
#include "poise/base/data_files.h"
#include "poise/base/diagnostics.h"
#include "poise/placement/planner.h"
#include "poise/placement/validity.h"
#include "poise/statics/robustness.h"
#include "poise/statics/stability.h"
#include "poise/version.h"

namespace poise::cli {
namespace {

constexpr std::size_t kLineLimit = 1024 * 1024;
constexpr std::size_t kCacheLimit = 16;  // loaded files kept; beyond it the cache starts afresh

}  // namespace

std::string fileSignature(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return path + "|missing";
  return path + "|" + std::to_string(st.st_size) + "|" + std::to_string(st.st_mtim.tv_sec) + "." +
         std::to_string(st.st_mtim.tv_nsec);
}

namespace {

struct LoadedScene {
  Document doc;
  StaticsModel model;
  std::unique_ptr<RobustnessEngine> engine;
  bool stable = false;
  std::string unstableBody;
};

struct LoadedPair {
  LoadedScene* scene = nullptr;  // the scene entry it was built from (cleared together)
  Document object;
  std::unique_ptr<PlacementEvaluator> evaluator;
  std::unique_ptr<Planner> planner;  // built on the first plan request
};

class Server {
 public:
  Server(PlannerOptions planner, int robustnessPoints)
      : options_(std::move(planner)), robustnessPoints_(robustnessPoints) {}

  Json answer(const Json& request) {
    if (!request.is_object())
      throw std::invalid_argument("a request is a JSON object, e.g. {\"command\": \"validate\", …}");
    const std::string command = requestText(request, "command");
    if (command == "validate") return validate(request);
    if (command == "robustness") return robustness(request);
    if (command == "plan") return plan(request);
    if (const auto it = extensions().find(command); it != extensions().end()) {
      return it->second(request, planner(pair(requestText(request, "scene"), requestText(request, "object"))).problem(),
                        options_);
    }
    if (command == "sample") {
      throw std::invalid_argument("sample: this server has no model support; start it as `poise --no-gui serve --ml`");
    }
    if (command == "ping") {
      requestFields(request, {"id", "command"});
      return {{"pong", true}};
    }
    throw std::invalid_argument("command: unknown \"" + command +
                                "\"; expected validate, robustness, plan, sample or ping");
  }

 private:
  LoadedScene& scene(const std::string& given) {
    const std::string path = resolveDataFile(given, DataKind::Scene);
    const std::string key = fileSignature(path);
    if (auto it = scenes_.find(key); it != scenes_.end()) return *it->second;
    if (scenes_.size() >= kCacheLimit) pairs_.clear(), scenes_.clear();  // the pairs first: they point into the scenes
    auto s = std::make_unique<LoadedScene>();
    s->doc = requireKind(path, "poise-scene");
    s->model = compile(s->doc.scene);
    s->engine = makeRobustnessEngine(options_.engine, s->model, options_.pyramid);
    const StabilityReport st = checkStability(s->model, options_.pyramid);
    s->stable = st.stable;
    s->unstableBody = st.unstableBody;
    return *scenes_.emplace(key, std::move(s)).first->second;
  }

  // a request's scene-object entry; no later call in the same request may drop it (only these two clear)
  LoadedPair& pair(const std::string& scenePath, const std::string& objectGiven) {
    const std::string objectPath = resolveDataFile(objectGiven, DataKind::Object);
    if (pairs_.size() >= kCacheLimit) pairs_.clear(), scenes_.clear();
    LoadedScene& s = scene(scenePath);
    const std::string key =
        fileSignature(resolveDataFile(scenePath, DataKind::Scene)) + "#" + fileSignature(objectPath);
    if (auto it = pairs_.find(key); it != pairs_.end()) return *it->second;
    auto p = std::make_unique<LoadedPair>();
    p->scene = &s;
    p->object = requireKind(objectPath, "poise-object");
    p->evaluator = std::make_unique<PlacementEvaluator>(s.doc.scene, p->object.scene.bodies.front(),
                                                        p->object.scene.baseDirectory);
    return *pairs_.emplace(key, std::move(p)).first->second;
  }

  // the pair's planner (its clouds and robustness field), built on first use from the pair's own scene
  const Planner& planner(LoadedPair& p) {
    if (!p.planner) {
      p.planner = std::make_unique<Planner>(
          p.scene->doc.scene, ObjectSpec{p.object.scene.bodies.front(), p.object.scene.baseDirectory}, options_);
    }
    return *p.planner;
  }

  Json validate(const Json& r) {
    requestFields(r, {"id", "command", "scene", "object", "pose", "robustness_points", "seed"});
    if (!r.contains("pose")) throw std::invalid_argument("missing \"pose\"");
    const Pose X = poseFromJson(r["pose"]);
    LoadedPair& p = pair(requestText(r, "scene"), requestText(r, "object"));
    ValidityOptions vo = options_.validity(
        static_cast<std::size_t>(requestInteger(r, "robustness_points", robustnessPoints_, 0, 65536)));
    vo.seed = static_cast<std::uint64_t>(requestInteger(r, "seed", 0, 0, (1LL << 53)));
    Json j = validityJson(p.evaluator->evaluate(X, vo));
    j["pose"] = poseJson(X);
    return j;
  }

  Json robustness(const Json& r) {
    requestFields(r, {"id", "command", "scene", "point", "direction"});
    if (!r.contains("point") || !r.contains("direction"))
      throw std::invalid_argument("missing \"point\" or \"direction\"");
    const auto [p_W, e_W] = queryFromJson(Json{{"point", r["point"]}, {"direction", r["direction"]}});
    LoadedScene& s = scene(requestText(r, "scene"));
    if (!s.stable) throw std::invalid_argument(sceneUnstableText(s.unstableBody));
    Json j = robustnessAnswer(s.model, *s.engine, p_W, e_W);
    j["engine"] = s.engine->name();
    return j;
  }

  Json plan(const Json& r) {
    requestFields(r, {"id", "command", "scene", "object", "seed"});
    const auto seed = static_cast<std::uint64_t>(requestInteger(r, "seed", 0, 0, (1LL << 53)));
    const Planner& placer = planner(pair(requestText(r, "scene"), requestText(r, "object")));
    Rng rng(seed);
    return seededPlanJson(seed, placer.plan(rng), placer);
  }

  PlannerOptions options_;
  int robustnessPoints_;
  std::map<std::string, std::unique_ptr<LoadedScene>> scenes_;
  std::map<std::string, std::unique_ptr<LoadedPair>> pairs_;
};

}  // namespace

std::string requestText(const Json& r, const char* key) {
  if (!r.contains(key)) throw std::invalid_argument(std::string("missing \"") + key + "\"");
  if (!r[key].is_string()) throw std::invalid_argument(std::string(key) + ": expected a string, got " + r[key].dump());
  return r[key].get<std::string>();
}

long long requestInteger(const Json& r, const char* key, long long fallback, long long lo, long long hi) {
  if (!r.contains(key)) return fallback;
  const Json& v = r[key];
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
    throw std::invalid_argument(std::string(key) + ": expected an integer from " + std::to_string(lo) + " to " +
                                std::to_string(hi) + ", got " + v.dump());
  }
  return v.get<long long>();
}

double requestReal(const Json& r, const char* key, double fallback, double lo, double hi) {
  if (!r.contains(key)) return fallback;
  const Json& v = r[key];
  if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi)) {
    throw std::invalid_argument(std::string(key) + ": expected a number from " + std::to_string(lo) + " to " +
                                std::to_string(hi) + ", got " + v.dump());
  }
  return v.get<double>();
}

void requestFields(const Json& r, const std::vector<std::string>& keys) {
  for (const auto& item : r.items()) {
    bool known = false;
    std::string list;
    for (const std::string& key : keys) {
      known = known || item.key() == key;
      list += (list.empty() ? "" : ", ") + std::string(key);
    }
    if (!known) throw std::invalid_argument("unknown field \"" + item.key() + "\" (this command takes " + list + ")");
  }
}

std::map<std::string, ServeCommand>& extensions() {
  static std::map<std::string, ServeCommand> m;
  return m;
}

LineCounts serveRequests(std::istream& in, std::ostream& out, const PlannerOptions& planner, int robustnessPoints) {
  Server server(planner, robustnessPoints);
  Json id = nullptr;  // the current request's, for its answer whether it succeeds or fails
  return answerLines(
      in, kLineLimit, "request longer than", out,
      [&](const std::string& line, std::size_t) {
        const Json request = parseLine(line, "a JSON object, e.g. {\"command\": \"ping\"}");
        if (request.is_object() && request.contains("id")) id = request["id"];
        const auto start = std::chrono::steady_clock::now();
        Json reply{{"id", id}};
        reply.update(server.answer(request));
        reply["time_ms"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        id = nullptr;
        return reply;
      },
      [&](std::size_t, const std::string& message) {
        Json reply{{"id", id}, {"error", message}};
        id = nullptr;
        return reply;
      });
}

int serve(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl(
      "serve [statics and planner options]",
      "Answers JSON-lines requests on stdin, one JSON line each on stdout, in order, until stdin\n"
      "closes: {\"id\": any, \"command\": \"validate\", \"scene\": FILE, \"object\": FILE, \"pose\": "
      "[x,y,z,qx,qy,qz,qw]},\n"
      "{\"command\": \"robustness\", \"scene\": FILE, \"point\": [3], \"direction\": [3]},\n"
      "{\"command\": \"plan\", \"scene\": FILE, \"object\": FILE, \"seed\": S}, {\"command\": \"ping\"}, and with "
      "--ml\n"
      "{\"command\": \"sample\", \"scene\": FILE, \"object\": FILE, \"model\": FILE, \"seed\": S, \"count\": K}.\n"
      "Scenes, objects and planners are loaded once and kept (reloaded when the file changes). A bad\n"
      "request gets {\"id\": …, \"error\": \"…\"} and the server goes on. Protocol: docs/serve-protocol.md.",
      plannerOptions({{"robustness-points", "N", "validate's default points for the robustness after placing", "0"},
                      {"ml", "", "answer sample requests too (loads LibTorch: ~1 s more start-up)", ""}}),
      0, 0);
  if (cl.helpPrinted(args, out)) return kSuccess;
  if (cl.flag("ml") && extensions().empty()) {
    if (!POISE_HAVE_ML)
      throw UsageError("--ml: this build has no diffusion model (it was configured with -DPOISE_BUILD_ML=OFF)");
    return forwardToFull();  // the light front end: poise-full has them
  }
  const LineCounts n = serveRequests(std::cin, out, plannerOptionsFrom(cl),
                                     static_cast<int>(cl.integer("robustness-points", 0, 0, 65536)));
  err << "serve: " << n.answered << " request(s) answered, " << n.failed << " with an error\n";
  return kSuccess;
}

}  // namespace poise::cli
