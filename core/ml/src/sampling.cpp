// Sampling: K candidates denoised in one batch, the observation updated every step, the guidance, the
// trace; the network on the CPU kernels with packed weights.
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "model_internal.h"
#include "poise/ml/guidance.h"
#include "parallel_for.h"

namespace poise::ml {

using namespace internal;


std::vector<Pose> DiffusionModel::sample(const SceneInput& scene, const std::vector<Eigen::Vector3d>& objectPoints,
                                         const std::vector<Eigen::Vector3d>& objectNormals,
                                         const SampleOptions& options, SampleTrace* trace,
                                         SampleTiming* timing) const {
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  const auto t0 = Clock::now();
  SampleTiming time;
  const Impl& m = *impl_;
  torch::NoGradGuard noGrad;
  torch::set_num_threads(std::max(1, options.threads));
  Rng rng(options.seed);
  // the observation's seeded choices (query points, context cap) belong to the model: the same as in
  // training, whatever the sampling seed (a different subset shifts the centroid the network was trained on)
  const ObservationProcessor processor(scene.points, objectPoints, m.observationOptions());
  m.requireRobustness(&scene.robustness, scene.points.size(), "sampling");
  std::unique_ptr<GuidanceLoss> guidance;
  if (options.guidance > 0) {
    if (scene.robustness.size() != scene.points.size() || scene.normals.size() != scene.points.size()) {
      throw std::invalid_argument("guided sampling needs a normal and a robustness value per scene point");
    }
    guidance = std::make_unique<GuidanceLoss>(scene.points, scene.normals, scene.robustness, objectPoints,
                                              objectNormals, options.guidanceOptions, scene.bodies);
  }
  const double scale = m.config.positionScale;
  const long K = options.count;
  std::vector<Vector9d> x(static_cast<std::size_t>(K));
  for (auto& v : x) {
    for (int k = 0; k < 9; ++k) v[k] = rng.normal();
  }
  auto metric = [scale](Vector9d v) {
    v.head<3>() *= scale;
    return v;
  };
  if (trace) {
    *trace = SampleTrace{};
    for (const auto& v : x) trace->start.push_back(metric(v));
  }
  const std::vector<int> steps = m.schedule.stridedSteps(options.steps);
  PackedWeights packed;  // built at the first step, on the network's device
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const int t = steps[s];
    const int prev = s + 1 < steps.size() ? steps[s + 1] : 0;
    auto tObs = Clock::now();
    auto xt = torch::zeros({K, 9}, torch::kFloat32);
    auto xa = xt.accessor<float, 2>();
    std::vector<Tensor> points(static_cast<std::size_t>(K));
    std::vector<Eigen::Vector3d> centroids(static_cast<std::size_t>(K));
    std::vector<std::uint64_t> seeds(static_cast<std::size_t>(K));
    for (auto& sd : seeds) sd = rng.next();
    parallelFor(K, options.threads, [&](long i) {
      const auto iu = static_cast<std::size_t>(i);
      Rng cr(seeds[iu]);
      const Observation obs = processor.observe(toPose(x[iu], scale));
      Vector9d centred = x[iu];
      centred.head<3>() -= obs.centroid_W / scale;
      for (int k = 0; k < 9; ++k) xa[i][k] = static_cast<float>(centred[k]);
      points[iu] = m.pointsFor(obs, cr, &scene.robustness);
      centroids[iu] = obs.centroid_W;
    });
    time.observation += since(tObs);
    const auto tNet = Clock::now();
    Net net = m.net;  // the holder shares the module; sampling does not change it
    if (s == 0 && options.cpuKernels) packed = net->packed();
    const PackedWeights* kernels = options.cpuKernels ? &packed : nullptr;  // none: every layer on its module
    Tensor pred;
    {
      c10::InferenceMode inference;  // no autograd bookkeeping at all for the network
      const auto xIn = xt.to(m.device), tIn = torch::full({K}, static_cast<float>(t)).to(m.device);
      const auto pIn = torch::stack(points).to(m.device);
      const int threads = std::max(1, options.threads);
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
    time.network += since(tNet);
    const auto post = options.eta == 1 ? m.schedule.posterior(t, prev) : m.schedule.ddimPosterior(t, prev, options.eta);
    // every n-th step: from the first (the paper's), or on the estimate from the last, whose estimate is the output
    const std::size_t every = static_cast<std::size_t>(std::max(1, options.guidanceEvery));
    const bool guide = guidance && (options.guideCleanEstimate ? (steps.size() - 1 - s) % every : s % every) == 0;
    std::vector<Vector9d> x0(static_cast<std::size_t>(K)), next(static_cast<std::size_t>(K));
    std::vector<double> denoiseMoves(static_cast<std::size_t>(K)), guidanceMoves(static_cast<std::size_t>(K), 0.0);
    std::vector<Vector9d> guidanceChange(static_cast<std::size_t>(K), Vector9d::Zero());
    for (long i = 0; i < K; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      for (int k = 0; k < 9; ++k) x0[iu][k] = pa[i][k];
      x0[iu].head<3>() += centroids[iu] / scale;
    }
    std::vector<GuidanceLoss::Value> values;
    // `steps` guidance steps on `target` (normalised units); records how far they move the sample, the
    // target's move scaled by `weight` (the posterior's coefficient of x̂0 when the target is the estimate)
    const auto guideSteps = [&](std::vector<Vector9d>& target, int steps, double weight) {
      const auto tGuide = Clock::now();
      const std::vector<Vector9d> before = target;
      for (int k = 0; k < steps; ++k) {
        std::vector<Vector9d> at;
        for (const auto& v : target) at.push_back(metric(v));
        values = guidance->evaluate(at, options.threads);
        for (std::size_t i = 0; i < target.size(); ++i) {
          Vector9d g = values[i].gradient;
          g.head<3>() *= scale;  // d/d(normalised position)
          target[i] -= options.guidance * g;
        }
      }
      if (options.guideCleanEstimate && options.guidanceOptions.contactStep > 0) {
        for (auto& v : target) v.head<3>() += guidance->contactMove(metric(v)) / scale;
      }
      for (std::size_t i = 0; i < target.size(); ++i) {
        guidanceChange[i] = weight * (target[i] - before[i]);
        guidanceChange[i].head<3>() *= scale;
        guidanceMoves[i] = guidanceChange[i].head<3>().norm();
      }
      time.guidance += since(tGuide);
    };
    if (guide && options.guideCleanEstimate) guideSteps(x0, std::max(1, options.guidanceIterations), post.coefX0);
    for (long i = 0; i < K; ++i) {
      const auto iu = static_cast<std::size_t>(i);
      next[iu] = post.coefX0 * x0[iu] + post.coefXt * x[iu];
      denoiseMoves[iu] = (next[iu] - x[iu]).head<3>().norm() * scale;  // with the guided x̂0, if so guided
    }
    if (guide && !options.guideCleanEstimate) guideSteps(next, 1, 1.0);
    for (long i = 0; i < K; ++i) {
      auto& v = next[static_cast<std::size_t>(i)];
      if (prev > 0) {
        const double sigma = std::sqrt(post.variance);
        for (int k = 0; k < 9; ++k) v[k] += sigma * rng.normal();
      }
      // back onto the rotation manifold after every step
      const Eigen::Matrix3d R = gramSchmidt(v.segment<3>(3), v.segment<3>(6));
      v.segment<3>(3) = R.col(0);
      v.segment<3>(6) = R.col(1);
    }
    x = std::move(next);
    if (trace) {
      trace->timesteps.push_back(t);
      trace->guided.push_back(guide ? 1 : 0);
      std::vector<Vector9d> poses;
      std::vector<double> J;
      std::vector<Vector9d> grads;
      for (long i = 0; i < K; ++i) {
        poses.push_back(metric(x[static_cast<std::size_t>(i)]));
        J.push_back(guide ? values[static_cast<std::size_t>(i)].J : std::nan(""));
        grads.push_back(guide ? values[static_cast<std::size_t>(i)].gradient : Vector9d::Zero());
      }
      trace->poses.push_back(std::move(poses));
      trace->J.push_back(std::move(J));
      trace->gradients.push_back(std::move(grads));
      trace->denoiseMoves.push_back(denoiseMoves);
      trace->guidanceMoves.push_back(guidanceMoves);
      trace->guidanceSteps.push_back(guidanceChange);
      trace->noiseSigma.push_back(prev > 0 ? std::sqrt(post.variance) * scale : 0.0);
    }
  }
  std::vector<Pose> poses;
  for (const auto& v : x) poses.push_back(toPose(v, scale));
  time.total = since(t0);
  if (timing) *timing = time;
  return poses;
}

}  // namespace poise::ml
