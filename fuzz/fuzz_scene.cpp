// Scene and object JSON: every input is either refused with diagnostics or parsed into a spec whose
// saved form parses again to the same saved form (round trip).
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_support.h"
#include "poise/scene/scene_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // mesh files are not opened: the mesh importer has its own target
  const auto scene = poise::parseScene(text, "fuzz.json", poise::fuzz::scratch(), /*checkMeshFiles=*/false);
  if (scene.ok()) {
    const std::string saved = poise::sceneToJson(*scene.value);
    const auto again = poise::parseScene(saved, "saved.json", poise::fuzz::scratch(), false);
    if (!again.ok() || poise::sceneToJson(*again.value) != saved) std::abort();
  }
  const auto object = poise::parseObject(text, "fuzz.json", poise::fuzz::scratch(), false);
  if (object.ok()) {
    const std::string saved = poise::objectToJson(*object.value);
    const auto again = poise::parseObject(saved, "saved.json", poise::fuzz::scratch(), false);
    if (!again.ok() || poise::objectToJson(*again.value) != saved) std::abort();
  }
  return 0;
}
