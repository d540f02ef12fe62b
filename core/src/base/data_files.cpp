#include "poise/base/data_files.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "poise/base/diagnostics.h"
#include "poise/version.h"

namespace poise {
namespace fs = std::filesystem;
namespace {

bool isFolder(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

std::string executableFolder() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return {};
  return fs::path(std::string(self, static_cast<std::size_t>(n))).parent_path().string();
}

struct Place {
  const char* folder;     // below the data folder
  const char* extension;  // of its files
};

std::vector<Place> placesOf(DataKind kind) {
  switch (kind) {
    case DataKind::Scene:
      return {{"scenes", ".json"}};
    case DataKind::Object:
      return {{"scenes/objects", ".json"}};
    case DataKind::SceneOrObject:
      return {{"scenes", ".json"}, {"scenes/objects", ".json"}};
    case DataKind::Model:
      return {{"models", ".pt"}};
  }
  return {};
}

const char* kindName(DataKind kind) {
  switch (kind) {
    case DataKind::Scene:
      return "scene";
    case DataKind::Object:
      return "object";
    case DataKind::SceneOrObject:
      return "scene or object";
    case DataKind::Model:
      return "model";
  }
  return "file";
}

}  // namespace

std::string dataDirectory() {
  if (const char* env = std::getenv("POISE_DATA_DIR"); env != nullptr && *env != '\0') return env;
  const std::string exe = executableFolder();
  if (!exe.empty()) {
    const fs::path installed = fs::path(exe) / ".." / "share" / "poise";
    if (isFolder(installed / "scenes")) return fs::weakly_canonical(installed).string();
  }
  if (isFolder(fs::path(kSourceDirectory) / "scenes")) return kSourceDirectory;
  return {};
}

std::vector<std::string> shippedNames(DataKind kind) {
  std::vector<std::string> names;
  const std::string data = dataDirectory();
  if (data.empty()) return names;
  for (const Place& place : placesOf(kind)) {
    std::error_code ec;
    for (fs::directory_iterator it(fs::path(data) / place.folder, ec), end; !ec && it != end; it.increment(ec)) {
      std::error_code fileEc;
      if (it->path().extension() == place.extension && it->is_regular_file(fileEc)) {
        names.push_back(it->path().stem().string());
      }
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string resolveDataFile(const std::string& given, DataKind kind) {
  std::error_code ec;
  // something at that path (a broken link or a loop of links too): the reader names what is wrong with it
  if (given.empty() || fs::exists(fs::symlink_status(given, ec)) || given.find_first_of("/.") != std::string::npos) {
    return given;
  }
  const std::string data = dataDirectory();
  if (!data.empty()) {
    for (const Place& place : placesOf(kind)) {
      const fs::path candidate = fs::path(data) / place.folder / (given + place.extension);
      if (fs::is_regular_file(candidate, ec)) return candidate.string();
    }
  }
  std::string names, folders;
  for (const auto& n : shippedNames(kind)) names += (names.empty() ? "" : ", ") + n;
  for (const Place& place : placesOf(kind))
    folders += (folders.empty() ? "" : " or ") + (fs::path(data) / place.folder).string();
  if (data.empty()) {
    throw InputError(given,
                     "no such file, and no Poise data folder to look up the short name in (set "
                     "POISE_DATA_DIR to the folder that holds scenes/ and models/)");
  }
  throw InputError(given, std::string("no such file, and no shipped ") + kindName(kind) + " of that name in " +
                              folders + " (" + (names.empty() ? "none there" : "shipped: " + names) +
                              "; POISE_DATA_DIR chooses another data folder)");
}

}  // namespace poise
