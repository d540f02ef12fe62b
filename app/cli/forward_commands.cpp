// The commands the light front end does not link: each replaces the process by poise-full, which runs the
// same command line (so output, exit codes and signals are poise-full's own).
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/forward.h"

namespace poise::cli {

// the ML and chart commands: poise-full's
int train(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int sample(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int evaluate(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int reproduce(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int modelInfo(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int modelUpgrade(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int chart(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
// these two ask every command for its options, poise-full's included
int manual(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }
int completion(const std::vector<std::string>&, std::ostream&, std::ostream&) { return forwardToFull(); }

}  // namespace poise::cli
