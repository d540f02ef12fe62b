// The model's commands in a build without the model (-DPOISE_BUILD_ML=OFF): each says so and how to get them.
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/commands.h"

namespace poise::cli {
namespace {

int unavailable(const char* command, std::ostream& err) {
  err << "poise " << command
      << ": this build has no diffusion model (it was configured with -DPOISE_BUILD_ML=OFF); train, sample, "
         "evaluate, reproduce and model need a build configured with -DPOISE_BUILD_ML=ON\n";
  return kBadInput;
}

}  // namespace

int train(const std::vector<std::string>&, std::ostream&, std::ostream& err) { return unavailable("train", err); }
int sample(const std::vector<std::string>&, std::ostream&, std::ostream& err) { return unavailable("sample", err); }
int evaluate(const std::vector<std::string>&, std::ostream&, std::ostream& err) { return unavailable("evaluate", err); }
int reproduce(const std::vector<std::string>&, std::ostream&, std::ostream& err) {
  return unavailable("reproduce", err);
}
int modelInfo(const std::vector<std::string>&, std::ostream&, std::ostream& err) {
  return unavailable("model info", err);
}
int modelUpgrade(const std::vector<std::string>&, std::ostream&, std::ostream& err) {
  return unavailable("model upgrade", err);
}

}  // namespace poise::cli
