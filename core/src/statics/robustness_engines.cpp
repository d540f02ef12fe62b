// The robustness engines by name: the one place that knows them all.
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"

namespace poise {

std::vector<std::string> robustnessEngineNames() { return {"lp", "decoupled", "decoupled-paper"}; }

std::unique_ptr<RobustnessEngine> makeRobustnessEngine(const std::string& name, const StaticsModel& model,
                                                       const FrictionPyramid& pyramid) {
  return makeRobustnessEngine(name, model, pyramid, DecoupledOptions::Check::Off);
}

std::unique_ptr<RobustnessEngine> makeRobustnessEngine(const std::string& name, const StaticsModel& model,
                                                       const FrictionPyramid& pyramid, DecoupledOptions::Check check) {
  if (name == "lp") {
    if (check != DecoupledOptions::Check::Off) {
      throw std::invalid_argument("the lp engine is exact: a check applies to the decoupled engines only");
    }
    return makeLimitAnalysisEngine(model, pyramid);
  }
  if (name == "decoupled" || name == "decoupled-paper") {
    DecoupledOptions options;
    options.pyramid = pyramid;
    options.check = check;
    options.linkages = name == "decoupled";  // decoupled-paper: the paper's rigid-group candidates only
    options.rotationalSlip = name == "decoupled";
    options.pressedTwist = name == "decoupled";
    return makeDecoupledEngine(model, options);
  }
  std::string known;
  for (const auto& n : robustnessEngineNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown robustness engine \"" + name + "\"; available: " + known);
}

}  // namespace poise
