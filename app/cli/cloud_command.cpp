// cloud: the surface point cloud of a scene or object
#include <chrono>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/loading.h"
#include "poise/base/limits.h"
#include "poise/cloud/cloud_io.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/body_geometry.h"

namespace poise::cli {

int cloud(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("cloud <scene.json> [--points N] [--seed S] --out <file.ply|file.pcd>",
                 "Samples N points uniformly by area over the surfaces of the scene's movable bodies\n"
                 "(all bodies with --all-bodies; the object for an object file), each with its outward unit\n"
                 "normal and body index, and writes PLY or PCD by the extension (binary unless --ascii).\n"
                 "The same seed gives the same cloud. Layout: docs/point-cloud-format.md.",
                 {{"points", "N", "number of points", "1024"},
                  {"seed", "S", "random seed", "0"},
                  {"all-bodies", "", "sample fixed bodies (the ground) too", ""},
                  {"ascii", "", "write ASCII instead of binary", ""},
                  {"out", "FILE", "output .ply or .pcd file (written atomically)", ""}},
                 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  CloudOptions options;
  options.points = cl.limited("points", 1024, 1, inputLimits().cloudPoints, raisedInputLimits().cloudPoints, "points");
  options.seed = cl.seed("seed", 0);
  options.movableOnly = !cl.flag("all-bodies");
  const std::string outPath = cl.output("out");
  const Document doc = requireDocument(cl.positional()[0]);
  for (const auto& d : doc.diagnostics.items()) err << d.format() << "\n";
  const auto start = std::chrono::steady_clock::now();
  const std::vector<BodyGeometry> geometry = makeSceneGeometry(doc.scene);
  PointCloud c;
  try {
    c = sampleSurfaceCloud(geometry, options);
  } catch (const std::invalid_argument& e) {
    throw InputError(cl.positional()[0], std::string(e.what()) + " (try --all-bodies)");
  }
  writeCloud(c, outPath, cl.flag("ascii") ? CloudEncoding::Ascii : CloudEncoding::Binary);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  err << "wrote " << c.size() << " points to " << outPath << " in " << ms << " ms\n";
  return kSuccess;
}

}  // namespace poise::cli
