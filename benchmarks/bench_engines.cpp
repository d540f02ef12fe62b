// The two robustness engines side by side (issue 4): a 1,024-point heatmap field per benchmark scene with
// the limit-analysis LP and with the decoupled method, in one run, and their ratio.
//   ./build/benchmarks/bench_engines --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>

#include "poise/cloud/point_cloud.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"

namespace {

const char* kScenes[] = {"table", "cantilever", "balance", "shelf"};

struct Field {
  poise::StaticsModel model;
  std::vector<poise::RobustnessQuery> queries;
};

Field field(int scene) {
  auto r = poise::loadScene(std::string(POISE_SOURCE_DIR) + "/scenes/" + kScenes[scene] + ".json");
  Field f{poise::compile(*r.value), {}};
  poise::CloudOptions co;  // 1,024 points, seed 0: the field of the application and of the report
  const poise::PointCloud cloud = poise::sampleSurfaceCloud(poise::makeSceneGeometry(*r.value), co);
  for (std::size_t i = 0; i < cloud.size(); ++i)
    f.queries.push_back({cloud.bodyIds[i], cloud.points[i], -cloud.normals[i]});
  return f;
}

std::unique_ptr<poise::RobustnessEngine> engine(bool decoupled, const poise::StaticsModel& model) {
  return decoupled ? poise::makeDecoupledEngine(model) : poise::makeLimitAnalysisEngine(model);
}

// one engine, one field; range(0): scene, range(1): 0 = lp, 1 = decoupled, range(2): threads
void BM_Field1024(benchmark::State& state) {
  const Field f = field(static_cast<int>(state.range(0)));
  auto e = engine(state.range(1) == 1, f.model);
  poise::RobustnessFieldOptions options;
  options.threads = static_cast<int>(state.range(2));
  poise::RobustnessField robustnessField(*e, options);
  for (auto _ : state) benchmark::DoNotOptimize(robustnessField.evaluate(f.queries));
  state.SetLabel(std::string(kScenes[state.range(0)]) + ", " + e->name() + ", " + std::to_string(state.range(2)) +
                 " thread" + (state.range(2) > 1 ? "s" : ""));
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(f.queries.size()));
}
BENCHMARK(BM_Field1024)->ArgsProduct({{0, 1, 2, 3}, {0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// both engines in each iteration, one thread each: the counters are the mean time of each and their ratio
void BM_BothEngines1024(benchmark::State& state) {
  const Field f = field(static_cast<int>(state.range(0)));
  auto lp = engine(false, f.model);
  auto decoupled = engine(true, f.model);
  poise::RobustnessFieldOptions one;
  one.threads = 1;
  poise::RobustnessField lpField(*lp, one), decoupledField(*decoupled, one);
  double lpSeconds = 0, decoupledSeconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(lpField.evaluate(f.queries));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(decoupledField.evaluate(f.queries));
    const auto t2 = std::chrono::steady_clock::now();
    lpSeconds += std::chrono::duration<double>(t1 - t0).count();
    decoupledSeconds += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["lp_ms"] = 1e3 * lpSeconds / n;
  state.counters["decoupled_ms"] = 1e3 * decoupledSeconds / n;
  state.counters["lp_over_decoupled"] = lpSeconds / decoupledSeconds;
  state.SetLabel(std::string(kScenes[state.range(0)]) + ", lp then decoupled, 1 thread");
}
BENCHMARK(BM_BothEngines1024)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseManualTime();

// what the decoupled engine pays once per model: minimum-norm forces and the toppling candidates;
// range(1): 1 = with the four-bar linkages (the default), 0 = the paper's rigid groups only
void BM_DecoupledPrepare(benchmark::State& state) {
  const Field f = field(static_cast<int>(state.range(0)));
  poise::DecoupledOptions options;
  options.linkages = state.range(1) == 1;
  for (auto _ : state) benchmark::DoNotOptimize(poise::makeDecoupledEngine(f.model, options));
  state.SetLabel(std::string(kScenes[state.range(0)]) + (options.linkages ? ", with linkages" : ", rigid groups only"));
}
BENCHMARK(BM_DecoupledPrepare)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
