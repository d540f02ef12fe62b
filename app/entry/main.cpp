// poise: main() only picks the workbench or the headless front-end.
#include <iostream>
#include <string>
#include <vector>

#include "cli/cli.h"
#ifdef POISE_HAVE_GUI
#include "gui_main.h"
#endif

int main(int argc, char** argv) {
  std::vector<std::string> rest;
  const bool headless = poise::cli::headlessArguments(argc, argv, rest);
  if (headless) return poise::cli::run(rest, std::cout, std::cerr);
#ifdef POISE_HAVE_GUI
  return poise::gui::run(argc, argv);
#else
  std::cerr << "poise: built without the GUI (POISE_BUILD_GUI=OFF); use poise --no-gui <command>\n";
  return 2;
#endif
}
