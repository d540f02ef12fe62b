#pragma once
// The headless front-end: `poise --no-gui <command> ...`.
#include <ostream>
#include <string>
#include <vector>

namespace poise::cli {

/// Exit codes of every command.
enum ExitCode { kSuccess = 0, kTaskFailed = 1, kBadInput = 2 };

/// main()'s arguments without "--no-gui" into `rest`; true when the run is headless (--no-gui given, or
/// --version/--help/-h first), false for the workbench
bool headlessArguments(int argc, char** argv, std::vector<std::string>& rest);

/// The commands, as the overview lists them: their words ("scene validate") and one-line summaries.
struct CommandSummary {
  std::string words, summary;
};
std::vector<CommandSummary> commandSummaries();
/// The overview text of `poise --help`.
std::string overview();

/// Runs one command; `args` are the words after --no-gui. Data goes to `out`, messages to `err`.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace poise::cli
