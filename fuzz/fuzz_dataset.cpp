// Dataset folders: the first byte picks the file the rest of the input replaces (manifest.json,
// config.json or a unit file) in a copy of a small valid dataset (POISE_FUZZ_DATASET, made by the
// hardening script); a damaged dataset is an InputError naming the file.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "fuzz_support.h"
#include "poise/base/diagnostics.h"
#include "poise/placement/dataset.h"

namespace fs = std::filesystem;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const char* seed = std::getenv("POISE_FUZZ_DATASET");
  const fs::path dir = fs::path(poise::fuzz::scratch()) / "dataset";
  fs::remove_all(dir);
  if (seed) fs::copy(seed, dir, fs::copy_options::recursive);
  fs::create_directories(dir / "units");
  std::string target = "manifest.json";
  if (data[0] % 3 == 1) target = "config.json";
  if (data[0] % 3 == 2) {
    target = "units/fuzz.jsonl";
    for (const auto& e : fs::directory_iterator(dir / "units")) {
      if (e.path().extension() == ".jsonl") target = "units/" + e.path().filename().string();
    }
  }
  poise::fuzz::writeInput("dataset/" + target, data + 1, size - 1);
  try {
    const poise::Dataset d = poise::readDataset(dir.string());
    (void)d;
  } catch (const poise::InputError&) {
  }
  return 0;
}
