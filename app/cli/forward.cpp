// Hands a command line to poise-full beside this executable (the light front end and serve --ml use it).
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "cli/forward.h"

namespace poise::cli {
namespace {
int gArgc = 0;
char** gArgv = nullptr;
}  // namespace

void setForwardArguments(int argc, char** argv) {
  gArgc = argc;
  gArgv = argv;
}

int forwardToFull() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::cerr << "poise: cannot find its own executable (/proc/self/exe): " << std::strerror(errno) << "\n";
    return 2;
  }
  std::string path(self, static_cast<std::size_t>(n));
  path = path.substr(0, path.find_last_of('/') + 1) + "poise-full";
  std::vector<char*> argv{const_cast<char*>(path.c_str())};
  for (int i = 1; i < gArgc; ++i) argv.push_back(gArgv[i]);
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  ::execv(path.c_str(), argv.data());
  std::cerr << "poise: cannot start " << path << " (the workbench and the train, sample, evaluate, reproduce, model "
            << "and chart commands live there): " << std::strerror(errno) << "\n";
  return 2;
}

}  // namespace poise::cli
