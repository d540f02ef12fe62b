// Mesh import through assimp (OBJ, STL, PLY, glTF, GLB, OFF by the first byte), contained as Poise runs
// it: in a child process stopped after 5 s (within libFuzzer's -timeout) and limited to 1 GiB, so an
// importer that hangs, aborts or runs out of memory is a diagnostic like any bad file; a good file is a
// closed or warned-about mesh with finite vertices. (The child's coverage does not reach libFuzzer: the
// import of each input is exercised, its paths are not learnt.)
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "poise/base/diagnostics.h"
#include "poise/base/limits.h"
#include "poise/geometry/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool limited = [] {
    poise::InputLimits limits = poise::inputLimits();
    limits.meshImportSeconds = 5;
    limits.meshImportMegabytes = 1024;
    poise::setInputLimits(limits);
    return true;
  }();
  (void)limited;
  if (size < 1) return 0;
  static const char* const kExtensions[] = {"obj", "stl", "ply", "gltf", "glb", "off"};
  const std::string path = poise::fuzz::writeInput(std::string("mesh.") + kExtensions[data[0] % 6], data + 1, size - 1);
  poise::Diagnostics diag;
  const auto mesh = poise::importMesh(path, diag, "fuzz.json", "/bodies/0/shape/file");
  if (mesh && !diag.hasErrors()) {
    for (const auto& v : mesh->mesh.vertices) {
      if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z())) std::abort();
    }
  }
  if (!mesh && !diag.hasErrors()) std::abort();  // a refusal always says why
  return 0;
}
