// scene validate / info / vary
#include <nlohmann/json.hpp>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/loading.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"
#include "poise/scene/variation.h"
#include "poise/statics/statics_model.h"

namespace poise::cli {
namespace {
std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}
}  // namespace

int sceneValidate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("scene validate <file.json>...",
                 "Validates scene files (\"format\": \"poise-scene\") and object files (\"poise-object\"),\n"
                 "including their mesh files. Every problem is printed to stderr as\n"
                 "  <file>: <JSON pointer>: <what is wrong, the value, the fix>\n"
                 "and one summary line per file goes to stdout. Exit 0 if all files are valid, 2 otherwise.",
                 {{"quiet", "", "print only problems, no summary lines", ""}}, 1, 100000);
  if (cl.helpPrinted(args, out)) return kSuccess;
  bool allValid = true;
  for (const auto& file : cl.positional()) {
    Document doc = loadDocument(file);
    if (doc.kind == "poise-scene" && !doc.diagnostics.hasErrors()) {
      doc.diagnostics.append(interpenetrationErrors(compile(doc.scene), file));
    }
    for (const auto& d : doc.diagnostics.items()) err << d.format() << "\n";
    const bool valid = !doc.diagnostics.hasErrors();
    allValid = allValid && valid;
    if (!cl.flag("quiet")) {
      out << file << ": " << (valid ? "valid" : "invalid") << " (" << doc.kind;
      if (valid) out << ", " << counted(doc.scene.bodies.size(), "body", "bodies");
      out << ", " << counted(doc.diagnostics.errorCount(), "error", "errors") << ", "
          << counted(doc.diagnostics.warningCount(), "warning", "warnings") << ")\n";
    }
  }
  return allValid ? kSuccess : kBadInput;
}

int sceneInfo(const std::vector<std::string>& args, std::ostream& out, std::ostream&) {
  CommandLine cl("scene info <file.json>",
                 "Prints the bodies of a scene (or object) file as JSON: shape, mass (kg), volume (m^3),\n"
                 "centre of mass and axis-aligned bounding box in the world frame (m), and the total mass\n"
                 "of the movable bodies.",
                 {}, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const Document doc = requireDocument(cl.positional()[0]);
  const std::vector<BodyGeometry> geometry = makeSceneGeometry(doc.scene);
  using Json = nlohmann::ordered_json;
  auto vec = [](const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); };
  Json bodies = Json::array();
  double totalMass = 0;
  Aabb sceneBox;
  for (std::size_t i = 0; i < geometry.size(); ++i) {
    const BodyGeometry& g = geometry[i];
    const BodySpec& spec = doc.scene.bodies[i];
    const Aabb box = worldBoundingBox(g);
    sceneBox.extend(box);
    Json b;
    b["name"] = g.name;
    b["shape"] = spec.shape.kind == ShapeSpec::Kind::Box    ? "box"
                 : spec.shape.kind == ShapeSpec::Kind::Mesh ? "mesh"
                                                            : "compound";
    if (!g.parts_B.empty()) b["parts"] = g.parts_B.size();  // a compound shape, or a mesh file of several meshes
    b["fixed"] = g.fixed;
    b["material"] = spec.material;
    if (g.fixed && !spec.mass && !spec.density)
      b["mass"] = nullptr;
    else
      b["mass"] = g.mass.mass;
    b["volume"] = g.mass.volume;
    b["center_of_mass"] = vec(g.X_WB * g.mass.centerOfMass);
    b["bounding_box"] = {{"min", vec(box.min)}, {"max", vec(box.max)}};
    if (!g.closedSurface) b["mass_from_convex_hull"] = true;
    bodies.push_back(b);
    if (!g.fixed) totalMass += g.mass.mass;
  }
  Json j;
  j["file"] = cl.positional()[0];
  j["format"] = doc.kind;
  j["name"] = doc.scene.name;
  j["bodies"] = bodies;
  j["total_mass"] = totalMass;
  j["bounding_box"] = {{"min", vec(sceneBox.min)}, {"max", vec(sceneBox.max)}};
  out << j.dump(2) << "\n";
  return kSuccess;
}

int sceneVary(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl(
      "scene vary <scene.json> --seed S --out <file.json>",
      "Writes the variation of a scene drawn for seed S (docs/scene-format.md): a rotation about the gravity\n"
      "axis by a uniform angle in [0, 2pi) and a translation uniform in [-2, 2] m along x, y and\n"
      "[-0.5, 0.5] m along z; every body (the ground too) and the object move together. The same\n"
      "(scene, seed) always gives the same file. Prints the variation as JSON on stdout.",
      {{"seed", "S", "variation seed (unsigned integer)", ""},
       {"out", "FILE", "output scene file (written atomically)", ""}},
      1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::uint64_t seed = cl.seed("seed", 0);
  if (!cl.value("seed")) throw UsageError("missing --seed S");
  const std::string outPath = cl.output("out");
  Document doc = requireDocument(cl.positional()[0]);
  if (doc.kind != "poise-scene") throw UsageError(cl.positional()[0] + " is an object file; vary needs a scene");
  const SceneVariation v = drawVariation(seed);
  SceneSpec varied = applyVariation(doc.scene, v);
  varied.name = doc.scene.name;
  saveScene(varied, outPath);
  nlohmann::ordered_json j;
  j["seed"] = seed;
  j["yaw_deg"] = v.yaw * 180.0 / M_PI;
  j["translation"] = {v.translation.x(), v.translation.y(), v.translation.z()};
  j["out"] = outPath;
  out << j.dump() << "\n";
  err << "wrote " << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli
