#pragma once
// The headless front-end: `poise --no-gui <command> ...`.
#include <ostream>
#include <string>
#include <vector>

namespace poise::cli {

/// Exit codes of every command.
enum ExitCode { kSuccess = 0, kTaskFailed = 1, kBadInput = 2 };

/// Runs one command; `args` are the words after --no-gui. Data goes to `out`, messages to `err`.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace poise::cli
