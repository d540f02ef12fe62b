// Statics targets of issue 3: robustness heatmap of 1,024 points per benchmark scene (≤ 50 ms median on
// the 2-core machine) and the validity of one cube pose (≤ 0.5 ms).
#include <benchmark/benchmark.h>

#include <cmath>

#include "poise/cloud/point_cloud.h"
#include "poise/placement/validity.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"

namespace {

const char* kScenes[] = {"table", "cantilever", "balance", "shelf"};

poise::SceneSpec scene(int i) {
  auto r = poise::loadScene(std::string(POISE_SOURCE_DIR) + "/scenes/" + kScenes[i] + ".json");
  return *r.value;
}

void BM_Heatmap1024(benchmark::State& state) {
  const poise::SceneSpec s = scene(static_cast<int>(state.range(0)));
  const poise::StaticsModel model = poise::compile(s);
  poise::CloudOptions co;
  const poise::PointCloud cloud = poise::sampleSurfaceCloud(poise::makeSceneGeometry(s), co);
  std::vector<poise::RobustnessQuery> queries;
  for (std::size_t i = 0; i < cloud.size(); ++i)
    queries.push_back({cloud.bodyIds[i], cloud.points[i], -cloud.normals[i]});
  auto engine = poise::makeLimitAnalysisEngine(model);
  poise::RobustnessFieldOptions options;
  options.threads = static_cast<int>(state.range(1));
  poise::RobustnessField field(*engine, options);
  for (auto _ : state) benchmark::DoNotOptimize(field.evaluate(queries));
  state.SetLabel(std::string(kScenes[state.range(0)]) + ", " + std::to_string(state.range(1)) + " threads");
  state.SetItemsProcessed(state.iterations() * 1024);
}
BENCHMARK(BM_Heatmap1024)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ValidityCubePose(benchmark::State& state) {
  const poise::SceneSpec s = scene(0);
  auto cube = poise::loadObject(std::string(POISE_SOURCE_DIR) + "/scenes/objects/cube.json");
  const poise::PlacementEvaluator evaluator(s, cube.value->body, cube.value->baseDirectory);
  poise::Pose X_WO;
  X_WO.position = {1.2, 0.3, 2.3 + std::cbrt(2.0) / 2};
  poise::ValidityOptions options;
  options.computeRobustness = false;
  for (auto _ : state) benchmark::DoNotOptimize(evaluator.evaluate(X_WO, options));
  state.SetLabel("table, cube at x = 1.2 (no robustness metrics)");
}
BENCHMARK(BM_ValidityCubePose)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
