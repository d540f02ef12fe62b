#pragma once
// The paper's evaluation protocol on a set of scenes, one leave-one-scene-out model per scene: every model
// on every scene (Table I: ALL and its unseen scene US), the planner and the model's robustness after
// placing on each unseen scene (Tables II, III), and the time per placement (Table IV) — each as sampled
// and settled along gravity. runReproduction does the work; tabulate turns it into the tables.
#include <cmath>
#include <string>
#include <vector>

#include "poise/ml/evaluation.h"

namespace poise::ml {

struct ReproductionOptions {
  EvaluationOptions evaluation;  ///< variations, count, seed, γ, settling, tolerances, planner placements
  int timingRepetitions = 5;     ///< Table IV: the first N variations' guided batches on the unseen scene
};

struct ReproductionRun {
  std::vector<std::string> scenes;  ///< scene names; model m left scenes[m] out
  /// evaluations[m][s]: model m on scene s (planner placements only where s == m)
  std::vector<std::vector<std::vector<VariationResult>>> evaluations;
  double seconds = 0;  ///< wall time of the whole run
};

/// scenes[m] is model m's unseen scene; every model is evaluated on every scene with the same seeds, so
/// that each scene's variations are the same for every model and for the planner.
ReproductionRun runReproduction(const std::vector<SceneSpec>& scenes, const ObjectSpec& object,
                                const std::vector<const DiffusionModel*>& models, const ReproductionOptions& options,
                                Progress& progress);

/// Counts of one set of candidates.
struct Rates {
  int candidates = 0, valid = 0, penetrationFree = 0;
  double validity() const { return candidates ? static_cast<double>(valid) / candidates : std::nan(""); }
  /// |stable ∩ penetration-free| / |penetration-free|; NaN when nothing is penetration-free
  double validOverPenetrationFree() const {
    return penetrationFree ? static_cast<double>(valid) / penetrationFree : std::nan("");
  }
  Rates& operator+=(const Rates& o);
};

/// Mean and sample standard deviation over the variations that had a value; n of them.
struct MeanStd {
  double mean = std::nan(""), std = std::nan("");
  int n = 0;
};
MeanStd meanStd(const std::vector<double>& values);

/// Which candidates: as sampled or settled; without or with guidance.
enum Settling { kAsSampled = 0, kSettled = 1 };
enum Guidance { kUnguided = 0, kGuided = 1 };

struct ReproductionTables {
  struct Validity {  ///< Table I: one model (named by its unseen scene)
    std::string model;
    Rates all[2][2], unseen[2][2];                               ///< [Settling][Guidance]
    std::vector<Rates> allAtTolerance[2], unseenAtTolerance[2];  ///< as sampled, [Guidance], per tolerance
  };
  struct Robustness {  ///< Tables II and III: one unseen scene
    std::string scene;
    /// per variation: the median over its valid placements of each placement's minimum (Table II) and
    /// median (Table III) robustness after placing; mean ± std over the variations
    MeanStd plannerMin, plannerMedian;
    MeanStd modelMin[2][2], modelMedian[2][2];  ///< [Settling][Guidance]
    int plannerValid = 0, plannerPlacements = 0;
    std::vector<double> plannerMinAll, modelMinAll[2][2];  ///< every valid placement's minimum (charts)
  };
  struct Timing {  ///< Table IV: one unseen scene, seconds per placement
    std::string scene;
    MeanStd planner;  ///< (field + the variation's plans) / plans, over the variations
    double plannerValidFraction = 0;
    MeanStd model[2];  ///< [Settling]: (field + guided batch + validity + robustness) / count
    double modelValidFraction[2] = {0, 0};
    /// component means per placement: field, inference, settling, validity, robustness after placing
    double field = 0, inference = 0, settling = 0, validity[2] = {0, 0}, robustness[2] = {0, 0};
    int repetitions = 0;
  };
  std::vector<Validity> validity;
  std::vector<Robustness> robustness;
  std::vector<Timing> timing;
};

ReproductionTables tabulate(const ReproductionRun& run, const ReproductionOptions& options);

}  // namespace poise::ml
