#include "cli/cli.h"

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <map>

#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/terminal_progress.h"
#include "poise/base/diagnostics.h"
#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/version.h"

namespace poise::cli {
namespace {

struct Command {
  std::string words;  // "scene validate"
  std::string summary;
  std::function<int(const std::vector<std::string>&, std::ostream&, std::ostream&)> run;
  bool model = false;  // needs the diffusion model: unlisted in a build without it (where it only says so)
};

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"scene validate", "check scene/object files and list every problem (exit 2 if any is invalid)", sceneValidate},
      {"scene info", "bodies with mass, centre of mass and bounding box, as JSON", sceneInfo},
      {"scene vary", "write a seeded variation of a scene (rotation about gravity + translation)", sceneVary},
      {"cloud", "sample the surface point cloud of a scene or object into PLY/PCD", cloud},
      {"stability", "static equilibrium of a scene (LP): stable or not, residual, contacts", stability},
      {"robustness", "R(p, e) at a point, or the robustness heatmap field into PLY/PCD", robustness},
      {"validate", "validity of an object pose: penetration, contact, stability, robustness", validate},
      {"plan", "one stable placement by the expert planner (robustness-weighted contact sampling)", plan},
      {"dataset", "planner placements for training: sharded, resumable dataset folder (+ dataset merge)", dataset},
      {"train", "train the diffusion placement model on a dataset folder (checkpoints, --resume)", train, true},
      {"sample", "placements by the diffusion model with robustness guidance, validated, as JSON", sample, true},
      {"evaluate", "validity of a model's samples over seeded scene variations, with and without guidance", evaluate,
       true},
      {"reproduce", "the paper's Tables I-IV from the leave-one-out models and the planner, beside the paper's numbers",
       reproduce, true},
      {"model info", "check a model file (header, shapes, weights checksum) and print its configuration", modelInfo,
       true},
      {"model upgrade", "rewrite a model file of an earlier format in the current one", modelUpgrade, true},
      {"export", "the scene (and a placed object) as MuJoCo MJCF or URDF, meshes beside it", exportScene},
      {"simulate", "run the scene (and a placed object) in MuJoCo: settled, moved or diverged, as JSON", simulate},
      {"compare-simulator", "Poise's stability verdict against MuJoCo's on seeded random placements", compareSimulator},
      {"serve", "answer JSON-lines requests (validate, robustness, plan) on stdin, files loaded once", serve},
      {"chart", "a line chart (PNG) of CSV columns, e.g. a training log's loss per epoch", chart},
      {"compare-engines", "robustness fields of the LP and the decoupled engine: their differences", compareEngines},
      {"manual", "the poise(1) manual page (troff), made from the commands' option tables", manual},
      {"completion", "the bash completion script (`completion bash`), from the same tables", completion},
  };
  return list;
}

bool listed(const Command& c) { return POISE_HAVE_ML || !c.model; }

// an exception's text as one line for the user: LibTorch's C++ stack trace cut, its allocation failure
// named as what it is
std::string failureText(std::string text) {
  if (const auto cut = text.find("\nException raised from"); cut != std::string::npos) text.resize(cut);
  const std::string allocation = "can't allocate memory: you tried to allocate ";
  if (const auto at = text.find(allocation); at != std::string::npos) {
    const double bytes = std::strtod(text.c_str() + at + allocation.size(), nullptr);
    return "not enough memory: LibTorch could not allocate " + sizeText(bytes) +
           " (Cannot allocate memory); lower --count or the number of points";
  }
  return text;
}

}  // namespace

std::vector<CommandSummary> commandSummaries() {
  std::vector<CommandSummary> list;
  for (const auto& c : commands()) {
    if (listed(c)) list.push_back({c.words, c.summary});
  }
  return list;
}

std::string overview() {
  std::string out =
      "usage: poise [scene.json]                 open the workbench\n"
      "       poise --no-gui <command> [options] run a command headless\n"
      "       poise --version\n\ncommands:\n";
  std::size_t width = 0;
  for (const auto& c : commands()) width = std::max(width, c.words.size());
  for (const auto& c : commands()) {
    if (!listed(c)) continue;
    std::string left = "  " + c.words;
    left.resize(width + 4, ' ');
    out += left + c.summary + "\n";
  }
  out +=
      "\nRun `poise --no-gui <command> --help` for the options of one command.\n"
      "Exit codes: 0 success, 1 the task failed, 2 bad input or usage. On exit 1 or 2 no --out file is\n"
      "written (one already there is kept); a failed plan or sample prints its report on stdout.\n"
      "Input limits (bodies, mesh size, points, candidates, JSON nesting) give exit 2 when exceeded;\n"
      "--raise-limits, anywhere on the command line, lifts them (docs/scene-format.md, \"Limits\").\n"
      "Scene, object and model arguments may be short names of the shipped files (table, cube, all),\n"
      "looked up in the data folder: $POISE_DATA_DIR, else <prefix>/share/poise, else the source tree.\n";
  return out;
}

bool headlessArguments(int argc, char** argv, std::vector<std::string>& rest) {
  bool headless = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--no-gui")
      headless = true;
    else
      rest.emplace_back(argv[i]);
  }
  return headless || (!rest.empty() && (rest[0] == "--version" || rest[0] == "--help" || rest[0] == "-h"));
}

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    (args.empty() ? err : out) << overview();
    return args.empty() ? kBadInput : kSuccess;
  }
  if (args[0] == "--version") {
    out << "poise " << kVersion << " (" << kGitRevision << ")\n";
    return kSuccess;
  }
  installSignalCleanup();
  // the one global option: lifts the input limits (poise/base/limits.h) for this run
  std::vector<std::string> argv;
  for (const auto& a : args) {
    if (a == "--raise-limits")
      raiseInputLimits();
    else
      argv.push_back(a);
  }
  if (argv.empty()) {
    err << overview();
    return kBadInput;
  }
  for (const auto& c : commands()) {
    // match one or two command words
    const auto space = c.words.find(' ');
    const std::size_t n = space == std::string::npos ? 1 : 2;
    if (argv.size() < n) continue;
    const std::string given = n == 1 ? argv[0] : argv[0] + " " + argv[1];
    if (given != c.words) continue;
    const std::vector<std::string> rest(argv.begin() + static_cast<long>(n), argv.end());
    const InputScope inputs;  // what the command reads, it never writes (poise/base/file_io.h)
    try {
      return c.run(rest, out, err);
    } catch (const UsageError& e) {
      err << "poise " << c.words << ": " << e.what() << "\n";
      return kBadInput;
    } catch (const InputError& e) {
      err << e.what() << "\n";
      return kBadInput;
    } catch (const SceneUnstable& e) {  // named by its file where the command knows it
      err << "poise " << c.words << ": " << e.what() << "\n";
      return kTaskFailed;
    } catch (const std::exception& e) {
      err << "poise " << c.words << ": failed: " << failureText(e.what()) << "\n";
      return kTaskFailed;
    }
  }
  err << "poise: unknown command \"" << argv[0]
      << (argv.size() > 1 && (argv[0] == "scene" || argv[0] == "model") ? " " + argv[1] : "") << "\"\n\n"
      << overview();
  return kBadInput;
}

}  // namespace poise::cli
