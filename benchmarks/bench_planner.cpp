// Expert planner, both variants side by side on the four scenes (issue 5): median time per valid
// placement, success rate within 500 iterations, iterations used. Each benchmark iteration plans one
// placement with the next seed; counters report the statistics over all of them.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <numeric>

#include "poise/placement/planner.h"
#include "poise/scene/scene_io.h"

namespace {

const char* kScenes[] = {"table", "cantilever", "balance", "shelf"};

void BM_Plan(benchmark::State& state) {
  const std::string name = kScenes[state.range(0)];
  auto scene = poise::loadScene(std::string(POISE_SOURCE_DIR) + "/scenes/" + name + ".json");
  auto cube = poise::loadObject(std::string(POISE_SOURCE_DIR) + "/scenes/objects/cube.json");
  poise::PlannerOptions options;
  options.variant = state.range(1) ? poise::PlannerOptions::Variant::Uniform : poise::PlannerOptions::Variant::Robust;
  const poise::Planner planner(*scene.value, *cube.value, options);
  std::vector<double> iterations, milliseconds;
  std::uint64_t seed = 0;
  int successes = 0;
  for (auto _ : state) {
    poise::Rng rng(seed++);
    const auto start = std::chrono::steady_clock::now();
    const poise::PlanResult r = planner.plan(rng);
    milliseconds.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    iterations.push_back(r.iterations);
    successes += r.success ? 1 : 0;
  }
  std::sort(milliseconds.begin(), milliseconds.end());
  state.counters["median_ms"] = milliseconds[milliseconds.size() / 2];
  std::sort(iterations.begin(), iterations.end());
  state.counters["median_iterations"] = iterations[iterations.size() / 2];
  state.counters["mean_iterations"] =
      std::accumulate(iterations.begin(), iterations.end(), 0.0) / static_cast<double>(iterations.size());
  state.counters["success_rate"] = static_cast<double>(successes) / static_cast<double>(iterations.size());
  state.SetLabel(name + ", " + poise::variantName(options.variant) + " (field " +
                 std::to_string(static_cast<int>(planner.robustnessSeconds() * 1000)) + " ms, once per scene)");
}
BENCHMARK(BM_Plan)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Iterations(200)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
