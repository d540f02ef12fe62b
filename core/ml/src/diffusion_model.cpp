// The diffusion model's facade: construction, configuration, devices. Its parts: networks (model_internal.h,
// networks.cpp), training.cpp, sampling.cpp and the model file (model_file.cpp).
#include "poise/ml/diffusion_model.h"

#include "model_internal.h"

namespace poise::ml {

using namespace internal;

DiffusionModel::DiffusionModel(const ModelConfig& config) : impl_(std::make_unique<Impl>(config)) {}
DiffusionModel::~DiffusionModel() = default;
DiffusionModel::DiffusionModel(DiffusionModel&&) noexcept = default;
DiffusionModel& DiffusionModel::operator=(DiffusionModel&&) noexcept = default;
const ModelConfig& DiffusionModel::config() const { return impl_->config; }
const ModelMetadata& DiffusionModel::metadata() const { return impl_->metadata; }

std::size_t DiffusionModel::parameterCount() const {
  std::size_t n = 0;
  for (const auto& p : impl_->net->parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

void DiffusionModel::setDevice(const std::string& device) {
  if (device == "cpu") {
    impl_->device = torch::Device(torch::kCPU);
  } else if (device == "cuda") {
    if (!torch::cuda::is_available()) {
      throw std::invalid_argument(
          "device \"cuda\" is not available: this Poise's LibTorch has no CUDA support or "
          "no GPU is visible; use --device cpu");
    }
    impl_->device = torch::Device(torch::kCUDA);
  } else {
    throw std::invalid_argument("unknown device \"" + device + "\"; expected cpu or cuda");
  }
  impl_->net->to(impl_->device);
}

std::string DiffusionModel::device() const { return impl_->device.is_cuda() ? "cuda" : "cpu"; }
bool DiffusionModel::cudaAvailable() { return torch::cuda::is_available(); }

}  // namespace poise::ml
