// serve's whole request handler: the input is request lines, answered over a scratch folder that holds a
// scene, an object and a damaged scene (the fuzzer's file system); every line gets one answer line, an
// error or a result, and nothing escapes.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>

#include "cli/serve.h"
#include "fuzz_support.h"

namespace fs = std::filesystem;

namespace {

// the scratch folder, once: table.json, cube.json, bad.json and a mesh scene, and the working folder there
void layFiles() {
  static const bool laid = [] {
    const fs::path dir = fs::path(poise::fuzz::scratch()) / "files";
    fs::create_directories(dir / "meshes");
    const fs::path source = POISE_SOURCE_DIR;
    fs::copy_file(source / "scenes/table.json", dir / "table.json", fs::copy_options::overwrite_existing);
    fs::copy_file(source / "scenes/objects/cube.json", dir / "cube.json", fs::copy_options::overwrite_existing);
    fs::copy_file(source / "scenes/objects/bracket.json", dir / "bracket.json", fs::copy_options::overwrite_existing);
    fs::copy_file(source / "scenes/meshes/bracket.obj", dir / "meshes/bracket.obj",
                  fs::copy_options::overwrite_existing);
    std::FILE* f = std::fopen((dir / "bad.json").c_str(), "wb");
    if (!f) std::abort();
    std::fputs("{\"format\": \"poise-scene\", \"version\": 1, \"bodies\": [{\"name\": 3}]}", f);
    std::fclose(f);
    if (::chdir(dir.c_str()) != 0) std::abort();
    return true;
  }();
  (void)laid;
}

// the largest number after "robustness_points" in the input: validate's cost grows with it
bool cheap(const std::string& text) {
  for (auto at = text.find("robustness_points"); at != std::string::npos; at = text.find("robustness_points", at + 1)) {
    std::size_t i = at + 17;
    while (i < text.size() && (text[i] == '"' || text[i] == ':' || text[i] == ' ')) ++i;
    if (std::atof(text.c_str() + i) > 256) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  layFiles();
  const std::string text(reinterpret_cast<const char*>(data), size);
  if (!cheap(text)) return 0;
  std::istringstream in(text);
  std::ostringstream out;
  poise::PlannerOptions planner;
  planner.scenePoints = planner.objectPoints = 128;  // the planner's clouds and field: a few ms each
  planner.maxIterations = 200;
  const poise::cli::LineCounts n = poise::cli::serveRequests(in, out, planner, 0);
  // one answer line for each request line answered or failed
  std::size_t lines = 0;
  for (const char c : out.str()) lines += c == '\n';
  if (lines != n.answered + n.failed) std::abort();
  return 0;
}
