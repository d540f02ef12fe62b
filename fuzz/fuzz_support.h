#pragma once
// Shared by the libFuzzer targets: the input written to a temporary file (for parsers that read files)
// and the exceptions a parser may throw for bad input. Anything else escaping, or any sanitizer report,
// is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace poise::fuzz {

// one temporary folder per process; the file is rewritten for every input
inline const std::string& scratch() {
  static const std::string dir = [] {
    char pattern[] = "/tmp/poise-fuzz-XXXXXX";
    const char* made = ::mkdtemp(pattern);
    if (!made) std::abort();
    return std::string(made);
  }();
  return dir;
}

inline std::string writeInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratch() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace poise::fuzz
