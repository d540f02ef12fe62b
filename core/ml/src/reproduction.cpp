#include "poise/ml/reproduction.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace poise::ml {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];  // the upper median, as `evaluate` reports it
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (const double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

const BatchResult& batchOf(const VariationResult& v, int settling, int guidance) {
  if (settling == kSettled) return guidance == kGuided ? v.guidedSettled : v.unguidedSettled;
  return guidance == kGuided ? v.guided : v.unguided;
}

Rates ratesOf(const BatchResult& b) {
  Rates r;
  r.candidates = static_cast<int>(b.candidates.size());
  r.valid = b.valid();
  r.penetrationFree = b.penetrationFree();
  return r;
}

// as-sampled candidates judged at tolerance k (penetration-free is not re-judged: the sweep is of validity)
Rates ratesAtTolerance(const BatchResult& b, std::size_t k) {
  Rates r;
  for (const auto& c : b.candidates) {
    ++r.candidates;
    r.valid += c.validAtTolerance.at(k) ? 1 : 0;
  }
  return r;
}

}  // namespace

Rates& Rates::operator+=(const Rates& o) {
  candidates += o.candidates;
  valid += o.valid;
  penetrationFree += o.penetrationFree;
  return *this;
}

MeanStd meanStd(const std::vector<double>& values) {
  MeanStd m;
  m.n = static_cast<int>(values.size());
  if (values.empty()) return m;
  m.mean = mean(values);
  double ss = 0;
  for (const double x : values) ss += (x - m.mean) * (x - m.mean);
  m.std = values.size() > 1 ? std::sqrt(ss / static_cast<double>(values.size() - 1)) : 0.0;
  return m;
}

ReproductionRun runReproduction(const std::vector<SceneSpec>& scenes, const ObjectSpec& object,
                                const std::vector<const DiffusionModel*>& models, const ReproductionOptions& options,
                                Progress& progress) {
  if (models.size() != scenes.size()) throw std::invalid_argument("runReproduction: one model per scene");
  const auto start = Clock::now();
  ReproductionRun run;
  for (const auto& s : scenes) run.scenes.push_back(s.name);
  // the unseen scene's evaluation also runs the planner: weigh it more in the progress
  const double unit = 1.0 / static_cast<double>(scenes.size() * scenes.size() + scenes.size());
  double done = 0;
  run.evaluations.resize(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    for (std::size_t s = 0; s < scenes.size(); ++s) {
      EvaluationOptions eo = options.evaluation;
      const bool unseen = s == m;
      eo.robustnessAfterPlacing = unseen;  // Tables II-IV use the unseen scenes only
      if (!unseen) eo.plannerPlacements = 0;
      const double share = unseen ? 2 * unit : unit;
      run.evaluations[m].push_back(evaluateModel(scenes[s], object, *models[m], eo, progress, done, done + share));
      done += share;
    }
  }
  run.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return run;
}

namespace {

// Table I's row of model m: its validity on every scene and on its unseen one, as sampled and settled,
// and as sampled at each extra tolerance
ReproductionTables::Validity validityRow(const ReproductionRun& run, const ReproductionOptions& options,
                                         std::size_t m) {
  const std::size_t tolerances = options.evaluation.tolerances.size();
  ReproductionTables::Validity row;
  row.model = run.scenes[m];
  for (int g = 0; g < 2; ++g) {
    row.allAtTolerance[g].assign(tolerances, Rates());
    row.unseenAtTolerance[g].assign(tolerances, Rates());
  }
  for (std::size_t s = 0; s < run.evaluations[m].size(); ++s) {
    for (const auto& v : run.evaluations[m][s]) {
      for (int st = 0; st < 2; ++st) {
        if (st == kSettled && !options.evaluation.settle) continue;
        for (int g = 0; g < 2; ++g) {
          const Rates r = ratesOf(batchOf(v, st, g));
          row.all[st][g] += r;
          if (s == m) row.unseen[st][g] += r;
        }
      }
      for (int g = 0; g < 2; ++g) {
        for (std::size_t k = 0; k < tolerances; ++k) {
          const Rates r = ratesAtTolerance(batchOf(v, kAsSampled, g), k);
          row.allAtTolerance[g][k] += r;
          if (s == m) row.unseenAtTolerance[g][k] += r;
        }
      }
    }
  }
  return row;
}

// Table II's row of an unseen scene: the planner's and the model's robustness after placing (per variation
// the median over the valid placements, then mean ± std over the variations)
ReproductionTables::Robustness robustnessRow(const std::string& scene, const std::vector<VariationResult>& unseen,
                                             const ReproductionOptions& options) {
  ReproductionTables::Robustness rob;
  rob.scene = scene;
  std::vector<double> plannerMin, plannerMedian, modelMin[2][2], modelMedian[2][2];
  for (const auto& v : unseen) {
    std::vector<double> mins, medians;
    for (const auto& p : v.plans) {
      ++rob.plannerPlacements;
      if (!p.result.success) continue;
      ++rob.plannerValid;
      mins.push_back(p.minRobustness);
      medians.push_back(p.medianRobustness);
      rob.plannerMinAll.push_back(p.minRobustness);
    }
    if (!mins.empty()) {
      plannerMin.push_back(median(mins));
      plannerMedian.push_back(median(medians));
    }
    for (int st = 0; st < 2; ++st) {
      if (st == kSettled && !options.evaluation.settle) continue;
      for (int g = 0; g < 2; ++g) {
        std::vector<double> cMins, cMedians;
        for (const auto& c : batchOf(v, st, g).candidates) {
          if (!c.valid || !c.robustnessComputed) continue;
          cMins.push_back(c.minRobustness);
          cMedians.push_back(c.medianRobustness);
          rob.modelMinAll[st][g].push_back(c.minRobustness);
        }
        if (cMins.empty()) continue;
        modelMin[st][g].push_back(median(cMins));
        modelMedian[st][g].push_back(median(cMedians));
      }
    }
  }
  rob.plannerMin = meanStd(plannerMin);
  rob.plannerMedian = meanStd(plannerMedian);
  for (int st = 0; st < 2; ++st) {
    for (int g = 0; g < 2; ++g) {
      rob.modelMin[st][g] = meanStd(modelMin[st][g]);
      rob.modelMedian[st][g] = meanStd(modelMedian[st][g]);
    }
  }
  return rob;
}

// Tables III-IV's row of an unseen scene: time per placement of the planner and of the model, by step
ReproductionTables::Timing timingRow(const std::string& scene, const std::vector<VariationResult>& unseen,
                                     const ReproductionOptions& options, const ReproductionTables::Validity& row) {
  ReproductionTables::Timing time;
  time.scene = scene;
  std::vector<double> planner, model[2], field, inference, settling, validity[2], robustness[2];
  int attempts = 0, successes = 0;
  for (const auto& v : unseen) {
    if (v.plans.empty()) continue;
    double total = v.fieldSeconds;
    for (const auto& p : v.plans) {
      total += p.result.samplingSeconds + p.result.validationSeconds;
      ++attempts;
      successes += p.result.success ? 1 : 0;
    }
    planner.push_back(total / static_cast<double>(v.plans.size()));
  }
  time.planner = meanStd(planner);
  time.plannerValidFraction = attempts ? static_cast<double>(successes) / attempts : std::nan("");
  const std::size_t reps = std::min(unseen.size(), static_cast<std::size_t>(std::max(0, options.timingRepetitions)));
  time.repetitions = static_cast<int>(reps);
  for (std::size_t r = 0; r < reps; ++r) {
    const VariationResult& v = unseen[r];
    const double count = static_cast<double>(std::max<std::size_t>(1, v.guided.candidates.size()));
    field.push_back(v.fieldSeconds / count);
    inference.push_back(v.guided.sampleSeconds / count);
    for (int st = 0; st < 2; ++st) {
      if (st == kSettled && !options.evaluation.settle) continue;
      const BatchResult& b = batchOf(v, st, kGuided);
      if (st == kSettled) settling.push_back(b.settleSeconds / count);
      validity[st].push_back(b.validitySeconds / count);
      robustness[st].push_back(b.robustnessSeconds / count);
      model[st].push_back(
          (v.fieldSeconds + b.sampleSeconds + b.settleSeconds + b.validitySeconds + b.robustnessSeconds) / count);
    }
  }
  time.field = mean(field);
  time.inference = mean(inference);
  time.settling = mean(settling);
  for (int st = 0; st < 2; ++st) {
    time.model[st] = meanStd(model[st]);
    time.validity[st] = mean(validity[st]);
    time.robustness[st] = mean(robustness[st]);
    time.modelValidFraction[st] = row.unseen[st][kGuided].validity();
  }
  return time;
}

}  // namespace

ReproductionTables tabulate(const ReproductionRun& run, const ReproductionOptions& options) {
  ReproductionTables t;
  for (std::size_t m = 0; m < run.evaluations.size(); ++m) {
    t.validity.push_back(validityRow(run, options, m));
    const std::vector<VariationResult>& unseen = run.evaluations[m][m];
    t.robustness.push_back(robustnessRow(run.scenes[m], unseen, options));
    t.timing.push_back(timingRow(run.scenes[m], unseen, options, t.validity.back()));
  }
  return t;
}

}  // namespace poise::ml
