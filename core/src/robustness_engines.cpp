// The robustness engines by name: the one place that knows them all.
#include "poise/robustness.h"
#include "poise/robustness_decoupled.h"

namespace poise {

std::vector<std::string> robustnessEngineNames() { return {"lp", "decoupled", "decoupled-paper"}; }

std::unique_ptr<RobustnessEngine> makeRobustnessEngine(const std::string& name, const StaticsModel& model,
                                                       const FrictionPyramid& pyramid) {
  if (name == "lp") return makeLimitAnalysisEngine(model, pyramid);
  if (name == "decoupled" || name == "decoupled-paper") {
    DecoupledOptions options;
    options.pyramid = pyramid;
    options.linkages = name == "decoupled";  // decoupled-paper: the paper's rigid-group candidates only
    options.rotationalSlip = name == "decoupled";
    return makeDecoupledEngine(model, options);
  }
  std::string known;
  for (const auto& n : robustnessEngineNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown robustness engine \"" + name + "\"; available: " + known);
}

}  // namespace poise
