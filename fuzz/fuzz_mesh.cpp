// Mesh import through assimp (OBJ, STL, PLY, glTF, GLB, OFF by the first byte): a bad file is a
// diagnostic, a good one a closed or warned-about mesh with finite vertices.
#include <cmath>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "poise/diagnostics.h"
#include "poise/mesh_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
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
