// export, simulate, compare-simulator: Poise's scenes in MuJoCo and ROS formats, and MuJoCo's opinion
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_input.h"
#include "cli/loading.h"
#include "cli/sim_options.h"
#include "cli/statics_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/file_io.h"
#include "poise/sim/agreement.h"
#include "poise/sim/export.h"

namespace poise::cli {
namespace {

// the scene, with the object placed when --placement is given
struct Subject {
  std::string sceneFile, objectFile;
  SceneSpec scene;
  std::optional<Pose> X_WO;
};

std::vector<OptionSpec> subjectOptions() {
  return {
      {"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
      {"placement", "FILE|POSE", "where the object is: x,y,z,qx,qy,qz,qw, or a plan/sample output or pose file", ""},
      {"candidate", "K", "with a sample output: its K-th candidate (default: its best)", ""}};
}

Subject subjectFrom(const CommandLine& cl) {
  Subject s;
  s.sceneFile = cl.positional()[0];
  s.objectFile = cl.valueOr("object", "cube");
  if (!cl.value("placement") && (cl.value("object") || cl.value("candidate"))) {
    throw UsageError("--" + std::string(cl.value("object") ? "object" : "candidate") +
                     " needs --placement (where the object is); without it only the scene is used");
  }
  const Document scene = requireKind(s.sceneFile, "poise-scene");
  s.scene = scene.scene;
  if (const auto p = cl.value("placement")) {
    const Pose X = placementFrom(cl, cl.value("candidate") ? cl.integer("candidate", 0, 0, 1000000) : -1);
    const Document object = requireKind(s.objectFile, "poise-object");
    s.scene = sim::withPlacedObject(scene.scene, object.scene.bodies.front(), object.scene.baseDirectory, X);
    s.X_WO = X;
  }
  return s;
}

}  // namespace

std::vector<OptionSpec> simulationOptions(const std::string& p) {
  return {{p + "seconds", "S", "simulated time from rest", "2"},
          {p + "time-step", "S", "MuJoCo's time step", "0.001"},
          {p + "tolerance", "M", "the most a body's centre of mass may travel and count as settled (m)", "0.02"},
          {p + "rotation-tolerance", "DEG", "the most a body may turn and count as settled (degrees)", "2"}};
}

sim::SimulationOptions simulationOptionsFrom(const CommandLine& cl, const std::string& p) {
  sim::SimulationOptions o;
  o.seconds = cl.real(p + "seconds", 2, 1e-3, 600);
  o.mujoco.timestep = cl.real(p + "time-step", 0.001, 1e-6, 0.1);
  o.displacementTolerance = cl.real(p + "tolerance", 0.02, 0, 1e3);
  o.rotationToleranceDegrees = cl.real(p + "rotation-tolerance", 2, 0, 180);
  return o;
}

std::vector<OptionSpec> simulateOptions() {
  std::vector<OptionSpec> o = {{"simulate", "", "add MuJoCo's verdict (as `simulate` gives it) to each placement", ""}};
  for (auto& s : simulationOptions("simulate-")) {
    s.help = "with --simulate: " + s.help;
    o.push_back(s);
  }
  return o;
}

std::optional<sim::SimulationOptions> simulateOptionsFrom(const CommandLine& cl) {
  const sim::SimulationOptions o = simulationOptionsFrom(cl, "simulate-");
  if (!cl.flag("simulate")) return std::nullopt;
  return o;
}

Json simulatePlacement(const SceneSpec& scene, const BodySpec& object, const std::string& objectBaseDirectory,
                       const Pose& X_WO, const sim::SimulationOptions& o) {
  return simulationJson(sim::simulate(sim::withPlacedObject(scene, object, objectBaseDirectory, X_WO), o), o);
}

Json mujocoSettingsJson(const sim::SimulationOptions& o) {
  return {{"version", sim::mujocoVersion()},
          {"time_step", o.mujoco.timestep},
          {"cone", "elliptic"},
          {"impratio", o.mujoco.impratio},
          {"solver", "Newton"},
          {"iterations", o.mujoco.iterations},
          {"tolerance", o.mujoco.tolerance},
          {"noslip_iterations", o.mujoco.noslipIterations},
          {"seconds", o.seconds},
          {"displacement_tolerance", o.displacementTolerance},
          {"rotation_tolerance_degrees", o.rotationToleranceDegrees}};
}

Json simulationJson(const sim::SimulationReport& r, const sim::SimulationOptions& o) {
  Json j;
  j["verdict"] = sim::verdictName(r.verdict);
  j["summary"] = r.summary(o);
  j["moved_body"] = r.movedBody.empty() ? Json() : Json(r.movedBody);
  j["divergence"] = r.divergence.empty() ? Json() : Json(r.divergence);
  j["warnings"] = r.warnings;
  j["simulated_s"] = r.simulatedSeconds;
  Json bodies = Json::array();
  for (const auto& b : r.bodies) {
    bodies.push_back({{"name", b.name},
                      {"displacement", vec(b.finalDisplacement)},
                      {"max_displacement", b.maxDisplacement},
                      {"rotation_degrees", b.finalRotationDegrees},
                      {"max_rotation_degrees", b.maxRotationDegrees},
                      {"moved", b.moved}});
  }
  j["bodies"] = bodies;
  if (!r.frames.empty()) {
    Json frames = Json::array();
    for (const auto& f : r.frames) {
      Json poses = Json::array();
      for (const auto& X : f.X_WB) poses.push_back(poseJson(X));
      frames.push_back({{"time", f.time}, {"poses", poses}});
    }
    j["frames"] = frames;
  }
  return j;
}

Pose placementFrom(const CommandLine& cl, long long candidate) {
  const std::string value = cl.required("placement");
  std::error_code ec;
  if (!std::filesystem::exists(value, ec) && value.find(',') != std::string::npos) {
    return poseOption(cl, "placement", "x,y,z,qx,qy,qz,qw (or a plan/sample output or pose file)");
  }
  return placementFromText(readFile(value), value, candidate);
}

int exportScene(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<OptionSpec> options = subjectOptions();
  options.push_back({"format", "mjcf|urdf", "MuJoCo's MJCF or ROS's URDF", "mjcf"});
  options.push_back({"out", "FILE", "the document (.xml / .urdf); meshes go to <stem>_meshes/ beside it", ""});
  const auto settings = simulationOptions();
  options.push_back(settings[1]);
  CommandLine cl("export <scene.json> [--object cube --placement P] [--format mjcf|urdf] --out <file>",
                 "Writes the scene (and the object at --placement) for a simulator: every body with its geometry\n"
                 "(boxes as primitives, meshes as the convex hull Poise's statics uses, as binary STL files in\n"
                 "<stem>_meshes/ beside the document), mass, centre of mass, inertia and pose; fixed bodies are\n"
                 "static, movable ones free. MJCF carries the friction of every material pair (explicit contact\n"
                 "pairs) and the MuJoCo settings `simulate` uses; URDF has one link per body, fixed bodies welded\n"
                 "to a world link, movable ones on floating joints, each link's friction as a <gazebo> mu (URDF\n"
                 "has no per-pair friction). docs/simulation.md describes both.",
                 options, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  sim::ExportFormat format;
  try {
    format = sim::exportFormatFromName(cl.valueOr("format", "mjcf"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--format: ") + e.what());
  }
  const std::string outPath = cl.output("out");
  const Subject s = subjectFrom(cl);
  sim::MujocoSettings ms;
  ms.timestep = simulationOptionsFrom(cl).mujoco.timestep;
  sim::Export e;
  try {
    e = sim::exportScene(s.scene, format, sim::meshFolderFor(outPath), ms);
  } catch (const std::invalid_argument& x) {
    throw InputError(s.sceneFile, x.what());
  }
  sim::writeExport(e, outPath);
  err << "export: " << s.scene.bodies.size() << " bodies";
  if (!e.files.empty()) err << ", " << e.files.size() << " mesh file(s) in " << sim::meshFolderFor(outPath) << "/";
  err << "; wrote " << outPath << "\n";
  return kSuccess;
}

int simulate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<OptionSpec> options = subjectOptions();
  for (const auto& o : simulationOptions()) options.push_back(o);
  options.push_back(
      {"frames", "HZ", "record every body's pose this many times a second (\"frames\" in the JSON)", "0"});
  options.push_back({"out", "FILE", "also write the report there (written atomically)", ""});
  CommandLine cl("simulate <scene.json> [--object cube --placement P] [--seconds 2] [--out report.json]",
                 "Loads the scene (and the object at --placement) into MuJoCo, exported as `export --format mjcf`\n"
                 "writes it, and runs it from rest for --seconds. Each movable body's travel (centre of mass) and\n"
                 "turn are measured at every step; the verdict is \"settled\" when every body stayed within\n"
                 "--tolerance and --rotation-tolerance, \"moved\" otherwise, and \"diverged\" when MuJoCo's\n"
                 "integration failed (a bad number in the state, a runaway velocity, a full contact list): never\n"
                 "\"stable\" then. The report (JSON, on stdout) names the settings. docs/simulation.md explains them.\n"
                 "Exit 0 when settled, 1 when moved or diverged.",
                 options, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  sim::SimulationOptions so = simulationOptionsFrom(cl);
  const double hz = cl.real("frames", 0, 0, 10000);
  so.frameInterval = hz > 0 ? 1 / hz : 0;
  if (cl.value("out")) cl.checkOutput("out");
  const Subject s = subjectFrom(cl);
  sim::SimulationReport r;
  const auto start = std::chrono::steady_clock::now();
  {
    TerminalProgress progress(err);
    try {
      r = sim::simulate(s.scene, so, progress);
    } catch (const Cancelled&) {
      progress.finish();
      err << "simulate: stopped; nothing was written\n";
      return kTaskFailed;
    }
  }
  Json j;
  j["scene"] = s.sceneFile;
  j["object"] = s.X_WO ? Json(s.objectFile) : Json();
  j["placement"] = s.X_WO ? poseJson(*s.X_WO) : Json();
  j["mujoco"] = mujocoSettingsJson(so);
  const Json details = simulationJson(r, so);
  for (const auto& [k, v] : details.items()) j[k] = v;
  j["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out << j.dump(2) << "\n";
  const bool settled = r.verdict == sim::SimulationVerdict::Settled;
  if (const auto path = cl.value("out")) {
    if (settled) {
      writeFileAtomically(*path, j.dump(2) + "\n");
      err << "wrote " << *path << "\n";
    } else {  // exit 1 writes nothing: the report is on stdout
      err << "simulate: the report is on stdout, " << *path << " was not written\n";
    }
  }
  err << "simulate: " << r.summary(so) << "\n";
  return settled ? kSuccess : kTaskFailed;
}

namespace {

// compare-simulator's agreement per scene
Json agreementPerScene(const sim::AgreementReport& r, const std::vector<std::string>& files) {
  Json perScene = Json::array();
  for (std::size_t s = 0; s < files.size(); ++s) {
    std::size_t n = 0, agree = 0, stable = 0, settled = 0, diverged = 0;
    for (const auto& c : r.cases) {
      if (c.scene != s) continue;
      ++n;
      agree += c.agree;
      stable += c.statics;
      settled += c.simulation.verdict == sim::SimulationVerdict::Settled;
      diverged += c.simulation.verdict == sim::SimulationVerdict::Diverged;
    }
    perScene.push_back({{"scene", files[s]},
                        {"placements", n},
                        {"agree", agree},
                        {"agreement", n ? static_cast<double>(agree) / static_cast<double>(n) : 0.0},
                        {"statics_stable", stable},
                        {"simulator_settled", settled},
                        {"simulator_diverged", diverged}});
  }
  return perScene;
}

// every case where Poise's verdict and MuJoCo's differ, with what explains it
Json disagreementsJson(const sim::AgreementReport& r, const std::vector<std::string>& files,
                       const sim::SimulationOptions& simulation) {
  Json disagreements = Json::array();
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    const auto& c = r.cases[i];
    if (c.agree) continue;
    disagreements.push_back(
        {{"case", i},
         {"scene", files[c.scene]},
         {"placement", poseJson(c.X_WO)},
         {"statics", c.statics ? "stable" : "unstable"},
         {"statics_unstable_body", c.staticsUnstableBody.empty() ? Json() : Json(c.staticsUnstableBody)},
         {"support_bodies", c.supportBodies},
         {"simulator", simulationJson(c.simulation, simulation)},
         {"support_margin", number(c.supportMargin)},
         {"flip_distance", c.flipDistance >= 0 ? Json(c.flipDistance) : Json()}});
  }
  return disagreements;
}

}  // namespace

int compareSimulator(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<OptionSpec> options = {
      {"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
      {"placements", "N", "placements in all, spread evenly over the scenes", "500"},
      {"seed", "S", "seed of the drops", "0"},
      {"out", "FILE", "the report as JSON (written atomically)", ""}};
  for (const auto& o : simulationOptions()) options.push_back(o);
  CommandLine cl("compare-simulator [scene.json ...] [--object cube] [--placements 500] [--seed S] [--out report.json]",
                 "Poise's stability verdict against MuJoCo's. Seeded random drops of the object onto the scenes\n"
                 "(default: the four benchmark scenes): a point above a movable body, a random turn about the\n"
                 "vertical, a small tilt for some (levelled when it lands) and a steep one for a few, settled\n"
                 "along gravity; those that land penetration-free and in contact are judged by the stability LP\n"
                 "(`validate`) and by a MuJoCo run (`simulate`). Prints the agreement per scene and lists every\n"
                 "disagreement with the bodies involved, the motion and how far the drop point must move for\n"
                 "Poise's verdict to flip (a borderline case is one that flips within a few centimetres).",
                 withPyramid(options), 0, 64);
  if (cl.helpPrinted(args, out)) return kSuccess;
  std::vector<std::string> files = cl.positional();
  if (files.empty()) files = {"table", "cantilever", "balance", "shelf"};
  if (cl.value("out")) cl.checkOutput("out");
  sim::AgreementOptions ao;
  ao.placements = static_cast<std::size_t>(cl.integer("placements", 500, 1, 100000));
  ao.seed = cl.seed("seed", 0);
  ao.simulation = simulationOptionsFrom(cl);
  ao.pyramid = pyramidFrom(cl);
  std::vector<SceneSpec> scenes;
  for (const auto& f : files) scenes.push_back(requireKind(f, "poise-scene").scene);
  const std::string objectFile = cl.valueOr("object", "cube");
  const Document object = requireKind(objectFile, "poise-object");
  sim::AgreementReport r;
  const auto start = std::chrono::steady_clock::now();
  {
    TerminalProgress progress(err);
    try {
      r = sim::compareWithSimulator(scenes, object.scene.bodies.front(), object.scene.baseDirectory, ao, progress);
    } catch (const Cancelled&) {
      progress.finish();
      err << "compare-simulator: stopped; nothing was written\n";
      return kTaskFailed;
    }
  }
  const double agreement =
      r.cases.empty() ? 0.0 : static_cast<double>(r.agreeing()) / static_cast<double>(r.cases.size());
  Json j;
  j["object"] = objectFile;
  j["seed"] = ao.seed;
  j["placements"] = r.cases.size();
  j["drops"] = r.drops;
  j["agree"] = r.agreeing();
  j["agreement"] = agreement;
  j["mujoco"] = mujocoSettingsJson(ao.simulation);
  j["scenes"] = agreementPerScene(r, files);
  j["disagreements"] = disagreementsJson(r, files, ao.simulation);
  j["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out << j.dump(2) << "\n";
  if (const auto path = cl.value("out")) {
    writeFileAtomically(*path, j.dump(2) + "\n");
    err << "wrote " << *path << "\n";
  }
  char line[160];
  std::snprintf(line, sizeof line, "compare-simulator: %zu of %zu placements agree (%.1f %%), %zu disagree\n",
                r.agreeing(), r.cases.size(), 100 * agreement, r.cases.size() - r.agreeing());
  err << line;
  return kSuccess;
}

}  // namespace poise::cli
