// dataset / dataset merge: planner placements for training (docs/dataset-format.md)
#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/planner_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/data_files.h"
#include "poise/placement/dataset.h"

namespace poise::cli {

namespace {

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const auto comma = s.find(',', start);
    const std::string item = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (!item.empty()) out.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

ShardSpec parseShard(const std::string& text) {
  ShardSpec s;
  char extra = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &extra) != 2 || s.count < 1 || s.index < 0 ||
      s.index >= s.count) {
    throw UsageError("--shard: expected i/N with 0 <= i < N (e.g. 0/4), got \"" + text + "\"");
  }
  return s;
}

void printSummary(const DatasetRunSummary& s, const std::string& outDir, std::ostream& err) {
  err << "dataset: " << s.unitsDone << " units done now, " << s.unitsSkipped << " already present, of " << s.unitsTotal
      << " (" << s.seconds << " s)\n";
  if (s.complete) {
    err << "dataset complete: " << outDir << "/manifest.json\n";
  } else {
    err << "dataset not complete yet: run the other shards, then `poise --no-gui dataset merge` (or re-run)\n";
  }
}

}  // namespace

int dataset(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && args[0] == "merge") {
    CommandLine cl("dataset merge --out <folder> <part folder>...",
                   "Joins the work units of shard folders (made with the same parameters) into one dataset\n"
                   "folder and writes its merged files once every unit is present.",
                   {{"out", "FOLDER", "the merged dataset folder", ""}}, 1, 100000);
    if (cl.helpPrinted(std::vector<std::string>(args.begin() + 1, args.end()), out)) return kSuccess;
    const std::string outDir = cl.output("out");
    const DatasetRunSummary s = mergeDatasets(cl.positional(), outDir);
    printSummary(s, outDir, err);
    return s.complete ? kSuccess : kTaskFailed;
  }
  CommandLine cl("dataset --scenes a.json,b.json [--object cube] [--per-scene 800] [--seed S] --out <folder>",
                 "Generates training data with the expert planner: --per-scene valid placements of the object in\n"
                 "every scene, written as a dataset folder (docs/dataset-format.md): manifest.json, per scene its\n"
                 "surface cloud with normals and robustness (PLY), the object cloud (PLY), and the placements as\n"
                 "CSV and JSON Lines. Work is done in seeded units written atomically: a re-run resumes, --shard\n"
                 "i/N does every N-th unit, `dataset merge` joins shard folders. The same seed and parameters\n"
                 "give byte-identical files (timing fields of the manifest aside). Ctrl-C stops cleanly.",
                 plannerOptions({{"scenes", "LIST", "comma-separated scene files", ""},
                                 {"object", "FILE",
                                  "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
                                 {"per-scene", "N", "valid placements per scene", "800"},
                                 {"seed", "S", "dataset seed", "0"},
                                 {"unit-size", "N", "placements per work unit", "50"},
                                 {"shard", "i/N", "do only this shard's units", "0/1"},
                                 {"threads", "T", "worker threads (0 = all cores)", "0"},
                                 {"out", "FOLDER", "dataset folder (created)", ""}}),
                 0, 0);
  if (cl.helpPrinted(args, out)) return kSuccess;
  DatasetConfig config;
  config.sceneFiles = splitList(cl.required("scenes"));
  for (auto& f : config.sceneFiles) f = resolveDataFile(f, DataKind::Scene);
  if (config.sceneFiles.empty()) throw UsageError("--scenes: give at least one scene file");
  config.objectFile = resolveDataFile(cl.valueOr("object", "cube"), DataKind::Object);
  config.perScene = static_cast<int>(cl.integer("per-scene", 800, 1, 100000000));
  config.seed = cl.seed("seed", 0);
  config.unitSize = static_cast<int>(cl.integer("unit-size", 50, 1, 1000000));
  config.planner = plannerOptionsFrom(cl);
  const ShardSpec shard = parseShard(cl.valueOr("shard", "0/1"));
  const int threads = static_cast<int>(cl.integer("threads", 0, 0, 256));
  const std::string outDir = cl.output("out");
  TerminalProgress progress(err);
  try {
    const DatasetRunSummary s = generateDataset(config, outDir, shard, progress, threads);
    progress.finish();
    printSummary(s, outDir, err);
    return kSuccess;
  } catch (const Cancelled&) {
    progress.finish();
    err << "dataset: interrupted; finished units are kept in " << outDir
        << "/units — run the same command again to resume\n";
    return kTaskFailed;
  }
}

}  // namespace poise::cli
