// The diffusion model on this CPU (issue 7): one training step (batch 32), one epoch of 2,400 examples,
// and one sampling batch of 10 candidates × 50 steps with and without guidance, including the validity
// check of every candidate (penetration, support contact, stability; the robustness-after-placing
// metrics are a separate, optional cost). Training and the network's cost do not depend on the weights'
// values, but the guidance's KNN queries do (an untrained model's candidates wander far from the scene,
// where k-d tree queries visit more leaves): the sampling batch is measured with untrained weights and
// with the shipped models/all.pt, whose candidates end near the table as in real use.
#include <benchmark/benchmark.h>

#include "poise/ml/diffusion_model.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"
#include "poise/scene/scene_io.h"

namespace {

struct Fixture {
  std::unique_ptr<poise::Planner> planner;
  std::vector<poise::Pose> placements;
  Fixture() {
    auto scene = poise::loadScene(std::string(POISE_SOURCE_DIR) + "/scenes/table.json");
    auto cube = poise::loadObject(std::string(POISE_SOURCE_DIR) + "/scenes/objects/cube.json");
    planner = std::make_unique<poise::Planner>(*scene.value, *cube.value);
    for (std::uint64_t s = 0; placements.size() < 8; ++s) {
      poise::Rng rng(s);
      const auto r = planner->plan(rng);
      if (r.success) placements.push_back(r.X_WO);
    }
  }
  std::vector<poise::ml::TrainingExample> examples(std::size_t n) const {
    std::vector<poise::ml::TrainingExample> out;
    for (std::size_t i = 0; i < n; ++i) {
      out.push_back({&planner->sceneCloud().points, &planner->sceneCloud().normals, &planner->objectCloud().points,
                     placements[i % placements.size()]});
    }
    return out;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

poise::ml::ModelConfig config(int denoiser) {
  poise::ml::ModelConfig c;
  c.denoiser = denoiser ? "mlp" : "unet";
  c.positionScale = 2.0;
  return c;
}

void BM_TrainEpoch(benchmark::State& state) {
  const auto examples = fixture().examples(static_cast<std::size_t>(state.range(0)));
  poise::ml::DiffusionModel model(config(static_cast<int>(state.range(1))));
  poise::ml::TrainOptions options;
  options.epochs = 1;
  options.batch = 32;
  // POISE_BENCH_THREADS=1 measures one torch thread (README: a second one speeds training up by ~5 %)
  if (const char* t = std::getenv("POISE_BENCH_THREADS")) options.threads = std::atoi(t);
  poise::NullProgress quiet;
  for (auto _ : state) benchmark::DoNotOptimize(model.train(examples, options, quiet));
  state.SetLabel(std::to_string(state.range(0)) + " examples, batch 32, " + model.config().denoiser + ", " +
                 std::to_string(model.parameterCount()) + " parameters");
}
// 32 examples = one optimiser step; 2,400 = the epoch of a leave-one-out model (3 scenes × 800)
BENCHMARK(BM_TrainEpoch)->ArgsProduct({{32, 2400}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

// range(0): 0 unguided, 1 guided (the paper's: γ 0.1 every 2 on the sample), 2 guided on the estimate
// (γ 0.03 every 2 counted from the last step), 3 the same with the penetration term (W 10) and the lateral
// pull (w 30, σ 0.5 m), both beyond the paper, 4 the same with the contact step (1, beyond the paper), 5 the
// same with the contact gate at 0.2 m and the support step (1, beyond the paper), 6 the same with the drop
// (3 m), the level and the load step (1, all beyond the paper: the poise preset); range(1): 0 = untrained
// weights, 1 = the shipped models/all.pt; range(2): settled
// along gravity before the validity check (beyond the paper, `sample --settle`)
void BM_SampleBatch(benchmark::State& state) {
  const Fixture& f = fixture();
  const bool shipped = state.range(1) != 0, settle = state.range(2) != 0;
  const poise::ml::DiffusionModel model =
      shipped ? poise::ml::DiffusionModel::load(std::string(POISE_SOURCE_DIR) + "/models/all.pt")
              : poise::ml::DiffusionModel(config(0));
  const poise::ml::SceneInput scene = poise::ml::sceneInputFrom(f.planner->problem());  // with the bodies' planes
  // the paper's sampler, then beyond it one setting at a time; range(0) 6 = the poise preset
  poise::ml::SampleOptions options(poise::ml::SamplerConfig::preset("paper"));
  options.count = 10;
  options.steps = 50;
  options.guidance = state.range(0) == 1 ? 0.1 : state.range(0) >= 2 ? 0.03 : 0.0;
  options.guideCleanEstimate = state.range(0) >= 2;
  if (state.range(0) >= 3) {
    options.guidanceOptions.penetrationWeight = 10;
    options.guidanceOptions.lateralWeight = 30;
    options.guidanceOptions.lateralSigma = 0.5;
    options.guidanceOptions.contactStep = state.range(0) >= 4 ? 1.0 : 0.0;
  }
  if (state.range(0) >= 5) {
    options.guidanceOptions.contactGate = 0.2;
    options.guidanceOptions.supportStep = 1;
  }
  if (state.range(0) == 6) {
    static_cast<poise::ml::SamplerConfig&>(options) = poise::ml::SamplerConfig::preset("poise");
  }
  poise::ValidityOptions validity;
  validity.computeRobustness = false;
  std::uint64_t seed = 0;
  poise::ml::SampleTiming timing, sum;
  int runs = 0;
  for (auto _ : state) {
    options.seed = seed++;
    const auto poses = model.sample(scene, f.planner->objectCloud().points, f.planner->objectCloud().normals, options,
                                    nullptr, &timing);
    for (const auto& X : poses) {
      const poise::Pose Y = settle ? poise::settleAlongGravity(f.planner->evaluator(), X).X_WO : X;
      benchmark::DoNotOptimize(f.planner->evaluator().evaluate(Y, validity));
    }
    sum.observation += timing.observation;
    sum.network += timing.network;
    sum.guidance += timing.guidance;
    ++runs;
  }
  state.counters["observation_ms"] = 1000 * sum.observation / runs;
  state.counters["network_ms"] = 1000 * sum.network / runs;
  state.counters["guidance_ms"] = 1000 * sum.guidance / runs;
  state.SetLabel(std::string("10 candidates x 50 steps, ") +
                 (state.range(0) == 1   ? "guided (γ 0.1 every 2)"
                  : state.range(0) == 2 ? "guided on the estimate (γ 0.03 every 2)"
                  : state.range(0) == 3 ? "on the estimate + penetration + lateral pull"
                  : state.range(0) == 4 ? "the same + contact step"
                  : state.range(0) == 5 ? "the same + gate 0.2 m + support step"
                  : state.range(0) == 6 ? "the same + drop, level and load steps"
                                        : "unguided") +
                 (settle ? ", settled" : "") + ", incl. validity, " + (shipped ? "models/all.pt" : "untrained"));
}
BENCHMARK(BM_SampleBatch)
    ->ArgsProduct({{0, 1}, {0, 1}, {0}})
    ->Args({1, 1, 1})
    ->Args({2, 1, 0})
    ->Args({3, 1, 0})
    ->Args({4, 1, 0})
    ->Args({5, 1, 0})
    ->Args({6, 1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
