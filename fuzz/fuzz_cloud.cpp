// PLY and PCD point clouds: the first byte picks the format; a bad file is an InputError.
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "poise/base/diagnostics.h"
#include "poise/cloud/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool pcd = data[0] & 1;
  const std::string path = poise::fuzz::writeInput(pcd ? "cloud.pcd" : "cloud.ply", data + 1, size - 1);
  try {
    const poise::PointCloud c = pcd ? poise::readPcd(path) : poise::readPly(path);
    if (c.normals.size() != c.points.size() && !c.normals.empty()) std::abort();
  } catch (const poise::InputError&) {
  }
  return 0;
}
