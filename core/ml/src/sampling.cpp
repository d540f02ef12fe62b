// Sampling: K candidates denoised in one batch, the observation updated every step, the guidance, the
// trace; the network on the CPU kernels with packed weights.
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "guidance_geometry.h"
#include "model_internal.h"
#include "parallel_for.h"
#include "poise/ml/corrections.h"
#include "poise/ml/guidance.h"

namespace poise::ml {

using namespace internal;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

std::vector<Vector9d> metricAll(const std::vector<Vector9d>& v, double scale) {
  std::vector<Vector9d> out;
  for (const auto& x : v) out.push_back(inMetres(x, scale));
  return out;
}

// the network's inputs for the current samples: each observed at its pose, centred on its context's centroid
struct ObservedBatch {
  Tensor xt;
  std::vector<Tensor> points;
  std::vector<Eigen::Vector3d> centroids;
};

ObservedBatch observeBatch(const ModelCore& m, const ObservationProcessor& processor, const std::vector<Vector9d>& x,
                           const std::vector<double>& robustness, const std::vector<std::uint64_t>& seeds,
                           int threads) {
  const double scale = m.config.positionScale;
  const long K = static_cast<long>(x.size());
  ObservedBatch batch{torch::zeros({K, 9}, torch::kFloat32), std::vector<Tensor>(x.size()),
                      std::vector<Eigen::Vector3d>(x.size())};
  auto xa = batch.xt.accessor<float, 2>();
  parallelFor(K, threads, [&](long i) {
    const auto iu = static_cast<std::size_t>(i);
    Rng cr(seeds[iu]);
    const Observation obs = processor.observe(toPose(x[iu], scale));
    Vector9d centred = x[iu];
    centred.head<3>() -= obs.centroid_W / scale;
    for (int k = 0; k < 9; ++k) xa[i][k] = static_cast<float>(centred[k]);
    batch.points[iu] = m.pointsFor(obs, cr, &robustness);
    batch.centroids[iu] = obs.centroid_W;
  });
  return batch;
}

// the network's clean estimates x̂0 at step t, back in the world frame (normalised units)
std::vector<Vector9d> predictClean(const ModelCore& m, const ObservedBatch& batch, int t, const PackedWeights* kernels,
                                   int threads) {
  const long K = batch.xt.size(0);
  Net net = m.net;  // the holder shares the module; sampling does not change it
  Tensor pred;
  {
    c10::InferenceMode inference;  // no autograd bookkeeping at all for the network
    const auto xIn = batch.xt.to(m.device), tIn = torch::full({K}, static_cast<float>(t)).to(m.device);
    const auto pIn = torch::stack(batch.points).to(m.device);
    if (m.device.is_cpu() && threads > 1 && K > 1) {
      // on the CPU one forward pass keeps one core busy (OpenBLAS at one thread, small operators):
      // the candidates are split between the threads, a pass each
      pred = torch::empty({K, 9}, torch::kFloat32);
      at::parallel_for(0, K, (K + threads - 1) / threads, [&](std::int64_t begin, std::int64_t end) {
        c10::InferenceMode worker;  // thread-local: the worker's own
        pred.slice(0, begin, end)
            .copy_(net->forward(xIn.slice(0, begin, end), tIn.slice(0, begin, end), pIn.slice(0, begin, end), kernels));
      });
    } else {
      pred = net->forward(xIn, tIn, pIn, kernels);
    }
    pred = pred.to(torch::kCPU, torch::kFloat64).contiguous();
  }
  const auto pa = pred.accessor<double, 2>();
  std::vector<Vector9d> x0(static_cast<std::size_t>(K));
  for (long i = 0; i < K; ++i) {
    const auto iu = static_cast<std::size_t>(i);
    for (int k = 0; k < 9; ++k) x0[iu][k] = pa[i][k];
    x0[iu].head<3>() += batch.centroids[iu] / m.config.positionScale;
  }
  return x0;
}

// what one step's guidance did to each sample (metres and the 9-vector change), and the loss it saw
struct GuidanceEffect {
  std::vector<GuidanceLoss::Value> values;
  std::vector<double> moves;
  std::vector<Vector9d> change;
};

// `iterations` guidance steps on `target` (normalised units), then the corrections (on the estimate); records
// how far they move the sample: the target's move scaled by `weight` (the posterior's coefficient of x̂0
// when the target is the estimate)
void guideSteps(const GuidanceLoss& guidance, const CorrectionChain* corrections, const SampleOptions& options,
                double scale, std::vector<Vector9d>& target, int iterations, double weight, GuidanceEffect& effect) {
  const std::vector<Vector9d> before = target;
  // γ = 0 with the corrections on: no gradient step, the loss is still evaluated once for the trace's J
  if (!(options.guidance > 0)) effect.values = guidance.evaluate(metricAll(target, scale), options.threads);
  for (int k = 0; options.guidance > 0 && k < iterations; ++k) {
    effect.values = guidance.evaluate(metricAll(target, scale), options.threads);
    for (std::size_t i = 0; i < target.size(); ++i) {
      Vector9d g = effect.values[i].gradient;
      g.head<3>() *= scale;  // d/d(normalised position)
      target[i] -= options.guidance * g;
    }
  }
  if (corrections) {
    for (auto& v : target) corrections->apply(v, scale);
  }
  for (std::size_t i = 0; i < target.size(); ++i) {
    effect.change[i] = weight * (target[i] - before[i]);
    effect.change[i].head<3>() *= scale;
    effect.moves[i] = effect.change[i].head<3>().norm();
  }
}

// the posterior's noise (none at the last step, noise = false), then back onto the rotation manifold
void addNoiseAndOrthonormalise(std::vector<Vector9d>& next, bool noise, double sigma, Rng& rng) {
  for (auto& v : next) {
    if (noise) {
      for (int k = 0; k < 9; ++k) v[k] += sigma * rng.normal();
    }
    const Eigen::Matrix3d R = gramSchmidt(v.segment<3>(3), v.segment<3>(6));
    v.segment<3>(3) = R.col(0);
    v.segment<3>(6) = R.col(1);
  }
}

void recordStep(SampleTrace& trace, const std::vector<Vector9d>& x, double scale, int t, bool guided,
                const GuidanceEffect& effect, const std::vector<double>& denoiseMoves, double noiseSigma) {
  trace.timesteps.push_back(t);
  trace.guided.push_back(guided ? 1 : 0);
  std::vector<Vector9d> poses;
  std::vector<double> J;
  std::vector<Vector9d> grads;
  for (std::size_t i = 0; i < x.size(); ++i) {
    poses.push_back(inMetres(x[i], scale));
    J.push_back(guided ? effect.values[i].J : std::nan(""));
    grads.push_back(guided ? effect.values[i].gradient : Vector9d::Zero());
  }
  trace.poses.push_back(std::move(poses));
  trace.J.push_back(std::move(J));
  trace.gradients.push_back(std::move(grads));
  trace.denoiseMoves.push_back(denoiseMoves);
  trace.guidanceMoves.push_back(effect.moves);
  trace.guidanceSteps.push_back(effect.change);
  trace.noiseSigma.push_back(noiseSigma);
}

// the guidance loss of a guided run (none when γ = 0 and no correction is on)
std::unique_ptr<GuidanceLoss> guidanceFor(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                                          const std::vector<Eigen::Vector3d>& objectNormals,
                                          const SampleOptions& options) {
  if (!(options.guidance > 0) && !options.corrections()) return nullptr;
  if (scene.robustness.size() != scene.points.size() || scene.normals.size() != scene.points.size()) {
    throw std::invalid_argument("guided sampling needs a normal and a robustness value per scene point");
  }
  return std::make_unique<GuidanceLoss>(scene.points, scene.normals, scene.robustness, objectPoints, objectNormals,
                                        options.guidanceOptions, scene.bodies, scene.objectCom_O, scene.loads);
}

}  // namespace

std::vector<Pose> DiffusionModel::sample(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                                         const std::vector<Eigen::Vector3d>& objectNormals,
                                         const SampleOptions& options, SampleTrace* trace, SampleTiming* timing) const {
  const auto t0 = Clock::now();
  SampleTiming time;
  const ModelCore& m = *impl_;
  options.validate();  // a correction the rules would leave idle is an error, not silently nothing
  torch::NoGradGuard noGrad;
  torch::set_num_threads(std::max(1, options.threads));
  Rng rng(options.seed);
  // the observation's seeded choices (query points, context cap) belong to the model: the same as in
  // training, whatever the sampling seed (a different subset shifts the centroid the network was trained on)
  const ObservationProcessor processor(scene.points, objectPoints, m.observationOptions());
  m.requireRobustness(&scene.robustness, scene.points.size(), "sampling");
  const std::unique_ptr<GuidanceLoss> guidance = guidanceFor(scene, objectPoints, objectNormals, options);
  // the corrections move the network's estimate (validate() refuses them on the sample)
  const auto corrections = guidance && options.guideCleanEstimate
                               ? std::make_unique<CorrectionChain>(*guidance, options.guidanceOptions)
                               : nullptr;
  const double scale = m.config.positionScale;
  const auto K = static_cast<std::size_t>(options.count);
  std::vector<Vector9d> x(K);
  for (auto& v : x) {
    for (int k = 0; k < 9; ++k) v[k] = rng.normal();
  }
  if (trace) {
    *trace = SampleTrace{};
    for (const auto& v : x) trace->start.push_back(inMetres(v, scale));
  }
  const std::vector<int> steps = m.schedule.stridedSteps(options.steps);
  PackedWeights packed;  // built at the first step, on the network's device
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const int t = steps[s];
    const int prev = s + 1 < steps.size() ? steps[s + 1] : 0;
    const auto tObs = Clock::now();
    std::vector<std::uint64_t> seeds(K);
    for (auto& sd : seeds) sd = rng.next();
    const ObservedBatch observed = observeBatch(m, processor, x, scene.robustness, seeds, options.threads);
    time.observation += since(tObs);
    const auto tNet = Clock::now();
    if (s == 0 && options.cpuKernels) {
      Net net = m.net;  // the holder shares the module; packing reads it
      packed = net->packed();
    }
    const PackedWeights* kernels = options.cpuKernels ? &packed : nullptr;  // none: every layer on its module
    std::vector<Vector9d> x0 = predictClean(m, observed, t, kernels, std::max(1, options.threads));
    time.network += since(tNet);
    const auto post = options.eta == 1 ? m.schedule.posterior(t, prev) : m.schedule.ddimPosterior(t, prev, options.eta);
    // every n-th step: from the first (the paper's), or on the estimate from the last, whose estimate is the output
    const std::size_t every = static_cast<std::size_t>(std::max(1, options.guidanceEvery));
    const bool guide = guidance && (options.guideCleanEstimate ? (steps.size() - 1 - s) % every : s % every) == 0;
    GuidanceEffect effect{{}, std::vector<double>(K, 0.0), std::vector<Vector9d>(K, Vector9d::Zero())};
    const auto tGuide = Clock::now();
    if (guide && options.guideCleanEstimate) {
      guideSteps(*guidance, corrections.get(), options, scale, x0, std::max(1, options.guidanceIterations), post.coefX0,
                 effect);
      time.guidance += since(tGuide);
    }
    std::vector<Vector9d> next(K);
    std::vector<double> denoiseMoves(K);
    for (std::size_t i = 0; i < K; ++i) {
      next[i] = post.coefX0 * x0[i] + post.coefXt * x[i];
      denoiseMoves[i] = (next[i] - x[i]).head<3>().norm() * scale;  // with the guided x̂0, if so guided
    }
    if (guide && !options.guideCleanEstimate) {
      const auto tStep = Clock::now();
      guideSteps(*guidance, nullptr, options, scale, next, 1, 1.0, effect);
      time.guidance += since(tStep);
    }
    const double sigma = prev > 0 ? std::sqrt(post.variance) : 0.0;
    addNoiseAndOrthonormalise(next, prev > 0, sigma, rng);
    x = std::move(next);
    if (trace) recordStep(*trace, x, scale, t, guide, effect, denoiseMoves, sigma * scale);
  }
  std::vector<Pose> poses;
  for (const auto& v : x) poses.push_back(toPose(v, scale));
  time.total = since(t0);
  if (timing) *timing = time;
  return poses;
}

}  // namespace poise::ml
