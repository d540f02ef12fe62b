// plan: one placement by the expert planner
#include <chrono>
#include <limits>
#include <optional>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "cli/planner_options.h"
#include "cli/sim_options.h"
#include "cli/statics_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/placement/planner.h"

namespace poise::cli {

std::vector<OptionSpec> plannerOptions(std::vector<OptionSpec> options) {
  std::vector<OptionSpec> planner = {
      {"variant", "robust|uniform", "sample scene points by robustness (capped, drifting to uniform) or uniformly",
       "robust"},
      {"max-iterations", "N", "poses validated before giving up", "500"},
      {"scene-points", "N", "scene surface points (and their robustness field)", "1024"},
      {"object-points", "N", "object surface points", "1024"},
      {"cloud-seed", "S", "seed of the scene and object clouds", "0"}};
  options.insert(options.end(), planner.begin(), planner.end());
  return withPyramid(options);
}

PlannerOptions plannerOptionsFrom(const CommandLine& cl) {
  PlannerOptions o;
  const std::string variant = cl.valueOr("variant", "robust");
  if (variant == "robust")
    o.variant = PlannerOptions::Variant::Robust;
  else if (variant == "uniform")
    o.variant = PlannerOptions::Variant::Uniform;
  else
    throw UsageError("--variant: expected robust or uniform, got \"" + variant + "\"");
  o.maxIterations = static_cast<int>(cl.integer("max-iterations", 500, 1, 1000000));
  o.scenePoints =
      cl.limited("scene-points", 1024, 2, inputLimits().networkPoints, raisedInputLimits().networkPoints, "points");
  o.objectPoints =
      cl.limited("object-points", 1024, 2, inputLimits().networkPoints, raisedInputLimits().networkPoints, "points");
  o.cloudSeed = cl.seed("cloud-seed", 0);
  o.pyramid = pyramidFrom(cl);
  o.engine = cl.valueOr("engine", "lp");
  return o;
}

Json planJson(const PlanResult& r, const Planner& planner) {
  Json j;
  j["success"] = r.success;
  j["pose"] = poseJson(r.X_WO, true);
  j["validity"] = validityJson(r.report);
  j["iterations"] = r.iterations;
  j["failures"] = {{"penetrating", r.penetrating}, {"no_contact", r.noContact}, {"unstable", r.unstable}};
  j["time_s"] = {{"robustness_field", planner.robustnessSeconds()},
                 {"sampling", r.samplingSeconds},
                 {"validation", r.validationSeconds}};
  return j;
}

Json seededPlanJson(std::uint64_t seed, const PlanResult& r, const Planner& planner) {
  Json j{{"seed", seed}};
  const Json details = planJson(r, planner);
  for (const auto& [k, v] : details.items()) j[k] = v;
  return j;
}

// `plan`'s declaration: its usage, summary and options (--help, the manual, completion)
CommandLine planCommandLine() {
  return CommandLine(
      "plan <scene.json> [--object cube] [--seed S] [--count N] [--variant robust|uniform] --out <file>",
      "Runs the expert planner (Nadeau & Kelly, T-RO 2025; docs/planner.md): each iteration draws two\n"
      "scene surface points weighted by their robustness (capped, the cap falling so that sampling\n"
      "drifts to uniform), two object points whose joining line passes closest to the centre of mass,\n"
      "mates them with opposing normals and validates the pose; it stops at the first valid pose.\n"
      "Writes the pose (position, quaternion x, y, z, w, the 9-D vector), its validity report and the\n"
      "planner statistics as JSON (also to stdout). Exit 0 with a valid pose, 1 if none was found: then\n"
      "the report is on stdout only and --out is not written (a file already there is kept).\n"
      "--count N runs the planner N times in one process, with seeds S, S+1, …: one JSON line per run\n"
      "(its \"seed\" and \"success\" included) on stdout as each finishes, and all of them in --out as\n"
      "JSON Lines; exit 0 when every run ended, found or not (the summary on stderr).\n"
      "--simulate adds MuJoCo's verdict on each pose found (`simulate`) as \"simulation\".",
      plannerOptions([] {
        std::vector<OptionSpec> o = {
            {"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
            {"seed", "S", "planner seed", "0"},
            {"count", "N", "runs with seeds S, S+1, …, as JSON Lines", "1"},
            {"out", "FILE", "output JSON (written atomically)", ""}};
        for (const auto& s : simulateOptions()) o.push_back(s);
        return o;
      }()),
      1, 1);
}

int plan(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl = planCommandLine();
  if (cl.helpPrinted(args, out)) return kSuccess;
  const PlannerOptions options = plannerOptionsFrom(cl);
  const std::optional<sim::SimulationOptions> simulation = simulateOptionsFrom(cl);
  const auto seed = cl.seed("seed", 0);
  const auto count = cl.limited("count", 1, 1, inputLimits().candidates, raisedInputLimits().candidates, "runs");
  if (seed > std::numeric_limits<std::uint64_t>::max() - (count - 1)) {  // before the field is built
    throw UsageError("--seed " + std::to_string(seed) + " --count " + std::to_string(count) +
                     ": the seeds would pass 2^64 - 1; use a smaller --seed");
  }
  const std::string outPath = cl.output("out");
  const std::string sceneFile = cl.positional()[0], objectFile = cl.valueOr("object", "cube");
  const Document scene = requireKind(sceneFile, "poise-scene");
  const Document object = requireKind(objectFile, "poise-object");
  const ObjectSpec objectSpec{object.scene.bodies.front(), object.scene.baseDirectory};
  std::optional<Planner> made;
  {
    TerminalProgress progress(err);
    try {
      namingScene(sceneFile, [&] { made.emplace(scene.scene, objectSpec, options, &progress); });
    } catch (const Cancelled&) {
      progress.finish();
      err << "plan: stopped; nothing was written\n";
      return kTaskFailed;
    }
  }
  const Planner& planner = *made;
  const auto simulated = [&](Json j, const PlanResult& r) {
    if (simulation && r.success) {
      j["simulation"] = simulatePlacement(scene.scene, objectSpec.body, objectSpec.baseDirectory, r.X_WO, *simulation);
    }
    return j;
  };
  if (cl.value("count")) {
    std::string lines;
    std::size_t found = 0;
    for (std::size_t i = 0; i < count; ++i) {
      Rng rng(seed + i);
      const PlanResult r = planner.plan(rng);
      const std::string line = simulated(seededPlanJson(seed + i, r, planner), r).dump();
      out << line << "\n" << std::flush;
      lines += line + "\n";
      found += r.success ? 1 : 0;
    }
    writeFileAtomically(outPath, lines);
    err << "plan: " << found << " of " << count << " runs found a valid pose (seeds " << seed << " to "
        << seed + count - 1 << "); wrote " << outPath << "\n";
    return kSuccess;
  }
  Rng rng(seed);
  const PlanResult r = planner.plan(rng);
  Json j;
  j["scene"] = sceneFile;
  j["object"] = objectFile;
  j["variant"] = variantName(options.variant);
  j["seed"] = seed;
  const Json details = planJson(r, planner);
  for (const auto& [k, v] : details.items()) j[k] = v;
  j = simulated(j, r);
  out << j.dump(2) << "\n";
  // a failure keeps whatever --out held: the report of the last pose tried goes to stdout only
  if (!r.success) {
    err << "plan: no valid pose in " << r.iterations << " iterations (" << r.penetrating << " penetrating, "
        << r.noContact << " without support, " << r.unstable << " unstable); the last pose tried is on stdout, "
        << outPath << " was not written\n";
    return kTaskFailed;
  }
  writeFileAtomically(outPath, j.dump(2) + "\n");
  err << "plan: valid pose after " << r.iterations << " iterations; wrote " << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli
