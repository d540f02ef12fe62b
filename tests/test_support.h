#pragma once
// Shared helpers for the Qt Test suites: paths to shipped data and temporary files.
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <string>

// built with AddressSanitizer (clang spells it __has_feature, gcc __SANITIZE_ADDRESS__): its allocator
// reports instead of throwing std::bad_alloc, and it cannot start under a small RLIMIT_AS
#if defined(__SANITIZE_ADDRESS__)
#define POISE_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define POISE_TEST_ASAN 1
#endif
#endif
#ifndef POISE_TEST_ASAN
#define POISE_TEST_ASAN 0
#endif

namespace poise::test {

inline std::string sourcePath(const std::string& relative) { return std::string(POISE_SOURCE_DIR) + "/" + relative; }

/// Writes `text` to `dir/name` and returns the full path.
inline std::string writeText(const QTemporaryDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.path().toStdString() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace poise::test
