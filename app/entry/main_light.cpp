// poise, the front end: the headless commands of the core run here; the workbench and the ML and chart
// commands run in poise-full (cli/forward_commands.cpp), so that the rest starts without loading them.
#include <iostream>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/forward.h"

int main(int argc, char** argv) {
  poise::cli::setForwardArguments(argc, argv);
  std::vector<std::string> rest;
  const bool headless = poise::cli::headlessArguments(argc, argv, rest);
  if (!headless) return poise::cli::forwardToFull();
  return poise::cli::run(rest, std::cout, std::cerr);
}
