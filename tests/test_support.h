#pragma once
// Shared helpers for the Qt Test suites: paths to shipped data and temporary files.
#include <QTemporaryDir>
#include <QtTest>
#include <fstream>
#include <string>

namespace poise::test {

inline std::string sourcePath(const std::string& relative) { return std::string(POISE_SOURCE_DIR) + "/" + relative; }

/// Writes `text` to `dir/name` and returns the full path.
inline std::string writeText(const QTemporaryDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.path().toStdString() + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace poise::test
