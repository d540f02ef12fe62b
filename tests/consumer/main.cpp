// Loads a scene, tests its stability and asks R(p, e) at one point, through the installed poise_core only.
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"
#include "poise/version.h"

int main(int argc, char** argv) {
  if (argc != 8) {
    std::cerr << "usage: poise_consumer <scene.json> x y z ex ey ez\n";
    return 2;
  }
  const auto loaded = poise::loadScene(argv[1]);
  if (!loaded.ok()) {
    std::cerr << argv[1] << ": " << loaded.diagnostics.errorCount() << " error(s)\n";
    return 2;
  }
  const poise::StaticsModel model = poise::compile(*loaded.value);
  const poise::StabilityReport stability = poise::checkStability(model);
  const Eigen::Vector3d p_W(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4]));
  const Eigen::Vector3d e_W(std::atof(argv[5]), std::atof(argv[6]), std::atof(argv[7]));
  const int body = poise::bodyAtPoint(model, p_W);
  if (body < 0) {
    std::cerr << "the point is on no movable body\n";
    return 2;
  }
  auto engine = poise::makeRobustnessEngine("lp", model);
  const poise::RobustnessResult r = engine->evaluate({body, p_W, e_W.normalized()});
  std::printf("poise %s: %s, %s, R = %.12g N\n", poise::kVersion, stability.stable ? "stable" : "unstable",
              model.bodies[static_cast<std::size_t>(body)].name.c_str(), r.value);
  return 0;
}
