// Model files and training checkpoints (LibTorch archives with a JSON header): a damaged file is an
// InputError naming it; one that loads has a configuration within the documented ranges.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_support.h"
#include "poise/base/diagnostics.h"
#include "poise/ml/diffusion_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool checkpoint = data[0] & 1;
  const std::string path = poise::fuzz::writeInput(checkpoint ? "m.ckpt" : "m.pt", data + 1, size - 1);
  try {
    const poise::ml::DiffusionModel m =
        checkpoint ? poise::ml::DiffusionModel::fromCheckpoint(path) : poise::ml::DiffusionModel::load(path);
    if (m.config().latent < 1 || m.config().latent > 4096) std::abort();
  } catch (const poise::InputError&) {
  }
  return 0;
}
