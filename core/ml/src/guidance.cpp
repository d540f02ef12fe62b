#include "poise/ml/guidance.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>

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

// Gram–Schmidt on tensors (differentiable): rotation matrix with columns b1, b2, b3
torch::Tensor gramSchmidtTensor(const torch::Tensor& a1, const torch::Tensor& a2) {
  const auto b1 = a1 / a1.norm();
  const auto u = a2 - (b1 * a2).sum() * b1;
  const auto b2 = u / u.norm();
  const auto b3 = torch::cross(b1, b2, 0);
  return torch::stack({b1, b2, b3}, 1);
}

}  // namespace

GuidanceLoss::GuidanceLoss(std::vector<Eigen::Vector3d> scenePoints, std::vector<Eigen::Vector3d> sceneNormals,
                           const std::vector<double>& robustness, std::vector<Eigen::Vector3d> objectPoints,
                           std::vector<Eigen::Vector3d> objectNormals, const GuidanceOptions& options)
    : sceneP_(std::move(scenePoints)),
      sceneN_(std::move(sceneNormals)),
      objectP_(std::move(objectPoints)),
      objectN_(std::move(objectNormals)),
      options_(options),
      index_(sceneP_) {
  for (double r : robustness) weight_.push_back(std::isinf(r) ? 1.0 : std::clamp(r, 0.0, options.robustnessCap) / options.robustnessCap);
}

GuidanceLoss::~GuidanceLoss() = default;

GuidanceLoss::Value GuidanceLoss::evaluate(const Vector9d& x9) const {
  torch::NoGradGuard outer;  // only the pose gets a gradient
  auto x = torch::from_blob(const_cast<double*>(x9.data()), {9}, torch::kFloat64).clone();
  x.set_requires_grad(true);
  torch::Tensor J;
  {
    torch::AutoGradMode enable(true);
    const auto R = gramSchmidtTensor(x.slice(0, 3, 6), x.slice(0, 6, 9));
    const auto t = x.slice(0, 0, 3);
    const auto P = toTensor(objectP_), N = toTensor(objectN_);
    const auto objectW = P.matmul(R.t()) + t;  // X p_Oj
    const auto normalW = N.matmul(R.t());      // R n_Oj
    const auto S = toTensor(sceneP_), SN = toTensor(sceneN_);
    const auto w = torch::from_blob(const_cast<double*>(weight_.data()), {static_cast<long>(weight_.size())},
                                    torch::kFloat64);
    const double scale = 1.0 / static_cast<double>(sceneP_.size());
    if (options_.fullSum) {
      // every pair: [|S|, |O|] matrices
      const auto dist = (S.unsqueeze(1) - objectW.unsqueeze(0)).pow(2).sum(2).add(1e-18).sqrt();
      const auto align = SN.matmul(normalW.t()).abs();
      J = -(align * (-dist / options_.dMax).exp() * w.unsqueeze(1)).sum() * scale;
    } else {
      // each object point's k nearest scene points at this pose (indices are constants of the step)
      const Pose X = fromVector9(x9);
      std::vector<long> pairsS, pairsO;
      for (std::size_t j = 0; j < objectP_.size(); ++j) {
        for (int i : index_.nearest(X * objectP_[j], options_.k)) {
          pairsS.push_back(i);
          pairsO.push_back(static_cast<long>(j));
        }
      }
      const auto is = torch::tensor(pairsS, torch::kLong), io = torch::tensor(pairsO, torch::kLong);
      const auto d = (S.index_select(0, is) - objectW.index_select(0, io)).pow(2).sum(1).add(1e-18).sqrt();
      const auto align = (SN.index_select(0, is) * normalW.index_select(0, io)).sum(1).abs();
      J = -(align * (-d / options_.dMax).exp() * w.index_select(0, is)).sum() * scale;
    }
    J.backward();
  }
  Value v;
  v.J = J.item<double>();
  const auto g = x.grad().contiguous();
  for (int k = 0; k < 9; ++k) v.gradient[k] = g[k].item<double>();
  return v;
}

}  // namespace poise::ml
