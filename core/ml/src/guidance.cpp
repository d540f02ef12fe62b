#include "poise/ml/guidance.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <thread>

namespace poise::ml {
namespace {

torch::Tensor toTensor(const std::vector<Eigen::Vector3d>& v) {
  auto t = torch::empty({static_cast<long>(v.size()), 3}, torch::kFloat64);
  auto a = t.accessor<double, 2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int k = 0; k < 3; ++k) a[static_cast<long>(i)][k] = v[i][k];
  }
  return t;
}

// batched Gram–Schmidt: [K, 3] × 2 -> [K, 3, 3] with columns b1, b2, b3
torch::Tensor gramSchmidtBatch(const torch::Tensor& a1, const torch::Tensor& a2) {
  const auto b1 = a1 / a1.norm(2, 1, true);
  const auto u = a2 - (b1 * a2).sum(1, true) * b1;
  const auto b2 = u / u.norm(2, 1, true);
  const auto b3 = torch::cross(b1, b2, 1);
  return torch::stack({b1, b2, b3}, 2);
}

}  // namespace

GuidanceLoss::GuidanceLoss(std::vector<Eigen::Vector3d> scenePoints, std::vector<Eigen::Vector3d> sceneNormals,
                           const std::vector<double>& robustness, std::vector<Eigen::Vector3d> objectPoints,
                           std::vector<Eigen::Vector3d> objectNormals, const GuidanceOptions& options,
                           std::vector<ConvexPlanes> bodies)
    : sceneP_(std::move(scenePoints)),
      sceneN_(std::move(sceneNormals)),
      objectP_(std::move(objectPoints)),
      objectN_(std::move(objectNormals)),
      options_(options),
      bodies_(std::move(bodies)),
      index_(sceneP_) {
  for (double r : robustness) weight_.push_back(std::isinf(r) ? 1.0 : std::clamp(r, 0.0, options.robustnessCap) / options.robustnessCap);
}

GuidanceLoss::~GuidanceLoss() = default;

GuidanceLoss::Value GuidanceLoss::evaluate(const Vector9d& x9) const { return evaluate(std::vector<Vector9d>{x9}).front(); }

std::vector<GuidanceLoss::Value> GuidanceLoss::evaluate(const std::vector<Vector9d>& xs, int threads) const {
  torch::NoGradGuard outer;  // only the poses get a gradient
  const long K = static_cast<long>(xs.size());
  if (K == 0) return {};
  auto x = torch::empty({K, 9}, torch::kFloat64);
  for (long c = 0; c < K; ++c) {
    for (int k = 0; k < 9; ++k) x[c][k] = xs[static_cast<std::size_t>(c)][k];
  }
  x.set_requires_grad(true);
  const long N = static_cast<long>(objectP_.size());
  torch::Tensor perCandidate;  // [K]
  {
    torch::AutoGradMode enable(true);
    const auto R = gramSchmidtBatch(x.slice(1, 3, 6), x.slice(1, 6, 9));  // [K, 3, 3]
    const auto t = x.slice(1, 0, 3);                                        // [K, 3]
    const auto P = toTensor(objectP_), N3 = toTensor(objectN_);
    const auto objectW = torch::matmul(P.unsqueeze(0), R.transpose(1, 2)) + t.unsqueeze(1);  // [K, N, 3] X p_Oj
    const auto normalW = torch::matmul(N3.unsqueeze(0), R.transpose(1, 2));                   // [K, N, 3] R n_Oj
    const auto S = toTensor(sceneP_), SN = toTensor(sceneN_);
    const auto w = torch::from_blob(const_cast<double*>(weight_.data()), {static_cast<long>(weight_.size())},
                                    torch::kFloat64);
    const double scale = 1.0 / static_cast<double>(sceneP_.size());
    if (options_.fullSum) {
      // every pair, one candidate at a time: [|S|, |O|] matrices
      std::vector<torch::Tensor> js;
      for (long c = 0; c < K; ++c) {
        const auto dist = (S.unsqueeze(1) - objectW[c].unsqueeze(0)).pow(2).sum(2).add(1e-18).sqrt();
        const auto align = SN.matmul(normalW[c].t()).abs();
        js.push_back(-(align * (-dist / options_.dMax).exp() * w.unsqueeze(1)).sum() * scale);
      }
      perCandidate = torch::stack(js);
    } else {
      // each object point's k nearest scene points at its candidate's pose (indices are constants of the step)
      std::vector<std::vector<long>> pairsS(static_cast<std::size_t>(K)), pairsO(static_cast<std::size_t>(K));
      auto work = [&](long c) {
        const Pose X = fromVector9(xs[static_cast<std::size_t>(c)]);
        auto& ps = pairsS[static_cast<std::size_t>(c)];
        auto& po = pairsO[static_cast<std::size_t>(c)];
        for (long j = 0; j < N; ++j) {
          for (int i : index_.nearest(X * objectP_[static_cast<std::size_t>(j)], options_.k)) {
            ps.push_back(i);
            po.push_back(c * N + j);
          }
        }
      };
      std::vector<std::thread> pool;
      const int workers = std::max(1, std::min<int>(threads, static_cast<int>(K)));
      for (int w0 = 0; w0 < workers; ++w0) {
        pool.emplace_back([&, w0] {
          for (long c = w0; c < K; c += workers) work(c);
        });
      }
      for (auto& th : pool) th.join();
      std::vector<long> allS, allO, owner;
      for (long c = 0; c < K; ++c) {
        const auto& ps = pairsS[static_cast<std::size_t>(c)];
        allS.insert(allS.end(), ps.begin(), ps.end());
        const auto& po = pairsO[static_cast<std::size_t>(c)];
        allO.insert(allO.end(), po.begin(), po.end());
        owner.insert(owner.end(), ps.size(), c);
      }
      const auto is = torch::tensor(allS, torch::kLong), io = torch::tensor(allO, torch::kLong);
      const auto ic = torch::tensor(owner, torch::kLong);
      const auto oW = objectW.reshape({K * N, 3}), nW = normalW.reshape({K * N, 3});
      const auto d = (S.index_select(0, is) - oW.index_select(0, io)).pow(2).sum(1).add(1e-18).sqrt();
      const auto align = (SN.index_select(0, is) * nW.index_select(0, io)).sum(1).abs();
      const auto terms = -(align * (-d / options_.dMax).exp() * w.index_select(0, is)) * scale;
      perCandidate = torch::zeros({K}, torch::kFloat64).index_add(0, ic, terms);
    }
    if (options_.penetrationWeight > 0 && !bodies_.empty()) {
      // signed distance to each convex body = max over its planes; penalise the depth inside, squared
      auto penalty = torch::zeros({K}, torch::kFloat64);
      for (const auto& body : bodies_) {
        if (body.normals.empty()) continue;
        const auto n = toTensor(body.normals);  // [F, 3]
        const auto off = torch::tensor(body.offsets, torch::kFloat64);
        const auto sd = std::get<0>((torch::matmul(objectW, n.t()) - off).max(2));  // [K, N]
        penalty = penalty + torch::relu(-sd).pow(2).sum(1) / static_cast<double>(N);
      }
      perCandidate = perCandidate + options_.penetrationWeight * penalty;
    }
    perCandidate.sum().backward();
  }
  std::vector<Value> out(static_cast<std::size_t>(K));
  const auto g = x.grad().contiguous();
  const auto ga = g.accessor<double, 2>();
  for (long c = 0; c < K; ++c) {
    out[static_cast<std::size_t>(c)].J = perCandidate[c].item<double>();
    for (int k = 0; k < 9; ++k) out[static_cast<std::size_t>(c)].gradient[k] = ga[c][k];
  }
  return out;
}

}  // namespace poise::ml
