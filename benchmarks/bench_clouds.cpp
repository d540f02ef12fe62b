// Surface sampling and PLY I/O on the benchmark scenes.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "poise/cloud/cloud_io.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"

namespace {

std::vector<poise::BodyGeometry> tableGeometry() {
  auto r = poise::loadScene(std::string(POISE_SOURCE_DIR) + "/scenes/table.json");
  return poise::makeSceneGeometry(*r.value);
}

void BM_SampleCloud(benchmark::State& state) {
  const auto geometry = tableGeometry();
  poise::CloudOptions options;
  options.points = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(poise::sampleSurfaceCloud(geometry, options));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_SampleCloud)->Arg(1024)->Arg(65536);

void BM_WriteReadPly(benchmark::State& state) {
  const auto geometry = tableGeometry();
  poise::CloudOptions options;
  options.points = static_cast<std::size_t>(state.range(0));
  const auto cloud = poise::sampleSurfaceCloud(geometry, options);
  const std::string path = "/tmp/poise-bench-cloud.ply";
  for (auto _ : state) {
    poise::writePly(cloud, path);
    benchmark::DoNotOptimize(poise::readPly(path));
  }
  std::remove(path.c_str());
}
BENCHMARK(BM_WriteReadPly)->Arg(1024)->Arg(65536);

}  // namespace

BENCHMARK_MAIN();
