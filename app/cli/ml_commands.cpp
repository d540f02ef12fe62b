// train / sample: the diffusion placement model (docs/model.md) from the command line
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <utility>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_input.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "cli/ml_options.h"
#include "cli/serve.h"
#include "cli/sim_options.h"
#include "cli/statics_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/data_files.h"
#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/base/random.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/evaluation.h"
#include "poise/placement/dataset.h"
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"
#include "poise/scene/variation.h"

namespace poise::cli {

using Clock = std::chrono::steady_clock;
static double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::uint64_t seedOption(const CommandLine& cl, const std::string& name) { return cl.seed(name, 0); }

void applyDevice(ml::DiffusionModel& model, const CommandLine& cl) {
  try {
    model.setDevice(cl.valueOr("device", "cpu"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--device: ") + e.what());
  }
}

void requireSteps(const ml::DiffusionModel& model, int steps, const std::string& modelFile) {
  const int trained = model.config().timeSteps;
  if (steps > trained) {
    throw UsageError("steps = " + std::to_string(steps) + ": " + modelFile + " was trained with " +
                     std::to_string(trained) + " diffusion steps; sample with at most " + std::to_string(trained));
  }
}

namespace {

std::string csvLog(const std::vector<ml::EpochLog>& log) {
  std::string csv = "epoch,loss,learning_rate,seconds\n";
  for (const auto& r : log) {
    csv += std::to_string(r.epoch + 1) + "," + exactText(r.loss) + "," + exactText(r.learningRate) + "," +
           exactText(r.seconds) + "\n";
  }
  return csv;
}

// `train`'s declaration: its usage, summary and options (--help, the manual, completion)
CommandLine trainCommandLine() {
  return CommandLine(
      "train --data <dataset folder> [--exclude-scene NAME] [--epochs E] [--seed S] [--resume ckpt] --out "
      "models/NAME.pt",
      "Trains the diffusion placement model on a dataset folder made by `poise --no-gui dataset`:\n"
      "AdamW with linear warm-up and a cosine learning rate, an augmentation (rotation about gravity and\n"
      "translation, docs/scene-format.md) per example per epoch. --exclude-scene leaves one scene out\n"
      "(leave-one-scene-out evaluation). Writes the model file (float32 weights + config + metadata), a\n"
      "training log CSV (epoch, loss, learning rate, seconds) and a checkpoint every --checkpoint-every\n"
      "epochs, at least every --checkpoint-minutes minutes of training, and on Ctrl-C; `--resume\n"
      "<checkpoint>` continues exactly where it stopped (weights, optimiser, schedule, RNG, epoch) and\n"
      "needs the same data and options. The same seed, data and options give the same model.\n"
      "--distributed (beyond the paper): this process is one of WORLD_SIZE (or SLURM_NTASKS) started alike,\n"
      "rank RANK (or SLURM_PROCID), meeting at MASTER_ADDR:MASTER_PORT (default 127.0.0.1:29500): each takes\n"
      "its part of every batch and the gradients are summed (c10d, Gloo), so the losses and the model are\n"
      "those of one process to float rounding; rank 0 writes the model, the log and the checkpoints.",
      {{"data", "FOLDER", "dataset folder (docs/dataset-format.md)", ""},
       {"exclude-scene", "NAME", "leave this scene of the dataset out", ""},
       {"epochs", "E", "training epochs", "100"},
       {"batch", "N", "examples per optimiser step", "32"},
       {"learning-rate", "LR", "peak learning rate (AdamW)", "0.001"},
       {"weight-decay", "W", "AdamW weight decay", "0.0001"},
       {"warmup-epochs", "N", "linear warm-up before the cosine decay", "5"},
       {"no-augment", "", "train on the placements as they are (no rotation/translation per epoch)", ""},
       {"min-snr-gamma", "G",
        "beyond the paper: weight each example's error by min(SNR_t, G)/G (0 = the paper's plain MSE)", "0"},
       {"seed", "S", "seed of the weights, the batches and the noise", "0"},
       {"denoiser", "unet|mlp", "1-D U-Net (Janner et al.) or residual MLP", "unet"},
       {"context", "knn|global", "scene context: the KNN of the object's query points or the whole scene cloud", "knn"},
       {"network-points", "N", "scene and object points fed to the encoder (each)", "256"},
       {"robustness-feature", "CAP",
        "beyond the paper: feed the encoder each context point's min(R, CAP)/CAP (N; 0 = off)", "0"},
       {"k", "K", "nearest scene points per query point", "16"},
       {"query-points", "N", "object points whose nearest scene points form the context", "64"},
       {"threads", "T", "CPU threads", "2"},
       {"device", "cpu|cuda", "where the network runs", "cpu"},
       {"checkpoint", "FILE", "checkpoint file", "<out>.ckpt"},
       {"checkpoint-every", "N", "epochs between checkpoints (0 = only at the end and on Ctrl-C)", "10"},
       {"checkpoint-minutes", "M",
        "also checkpoint after the first epoch ending M minutes after the last checkpoint (0 = every epoch)", "5"},
       {"resume", "FILE", "continue from this checkpoint", ""},
       {"snapshots", "LIST",
        "also write the model after these epochs as <out without .pt>.epochN.pt (a learning curve)", ""},
       {"log", "FILE", "training log CSV", "<out>.log.csv"},
       {"distributed", "", "one process of a data-parallel run, as the environment describes it (above)", ""},
       {"distributed-timeout", "S", "a distributed run fails when a process is silent this long (s)", "300"},
       {"out", "FILE", "model file (written atomically)", ""}},
      0, 0);
}

// --exclude-scene must name a scene of the dataset
void requireSceneInDataset(const Dataset& data, const std::string& excluded) {
  if (excluded.empty()) return;
  bool found = false;
  std::string names;
  for (const auto& s : data.scenes) {
    found = found || s.name == excluded;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  if (!found) throw UsageError("--exclude-scene: the dataset has no scene \"" + excluded + "\" (it has " + names + ")");
}

std::vector<int> snapshotEpochs(const std::string& list, int epochs) {
  std::vector<int> out;
  std::stringstream items(list);
  std::string item;
  while (std::getline(items, item, ',')) {
    char* end = nullptr;
    const long e = std::strtol(item.c_str(), &end, 10);
    if (item.empty() || *end != '\0' || e < 1 || e > epochs) {
      throw UsageError("--snapshots: expected comma-separated epochs in [1, " + std::to_string(epochs) + "], got \"" +
                       item + "\"");
    }
    out.push_back(static_cast<int>(e));
  }
  return out;
}

// the training options of `train`'s command line (the model file is written to outPath)
ml::TrainOptions trainOptionsFrom(CommandLine& cl, const std::string& outPath) {
  ml::TrainOptions options;
  options.epochs = static_cast<int>(cl.integer("epochs", 100, 1, 1000000));
  options.batch = static_cast<int>(cl.integer("batch", 32, 1, 100000));
  options.learningRate = cl.real("learning-rate", 1e-3, 1e-8, 1.0);
  options.weightDecay = cl.real("weight-decay", 1e-4, 0.0, 1.0);
  options.warmupEpochs = static_cast<int>(cl.integer("warmup-epochs", 5, 0, 1000000));
  options.augment = !cl.flag("no-augment");
  options.minSnrGamma = cl.real("min-snr-gamma", 0.0, 0.0, 1e6);
  options.seed = seedOption(cl, "seed");
  options.threads = static_cast<int>(cl.integer("threads", 2, 1, 256));
  options.checkpointPath = cl.valueOr("checkpoint", outPath + ".ckpt");
  cl.checkOutput("checkpoint", options.checkpointPath, {"resume"});  // resuming into its own checkpoint is the rule
  options.checkpointEvery = static_cast<int>(cl.integer("checkpoint-every", 10, 0, 1000000));
  options.checkpointMinutes = cl.real("checkpoint-minutes", 5, 0, 1e6);
  options.resumeFrom = cl.valueOr("resume", "");
  if (cl.value("snapshots")) {
    options.snapshotEpochs = snapshotEpochs(*cl.value("snapshots"), options.epochs);
    const std::filesystem::path out(outPath);
    options.snapshotStem = (out.parent_path() / out.stem()).string();
  }
  return options;
}

// a new model's configuration from `train`'s command line
ml::ModelConfig modelConfigFrom(const CommandLine& cl, const ml::TrainingSet& set, std::uint64_t seed) {
  ml::ModelConfig config;
  config.denoiser = cl.valueOr("denoiser", "unet");
  if (config.denoiser != "unet" && config.denoiser != "mlp") {
    throw UsageError("--denoiser: expected unet or mlp, got \"" + config.denoiser + "\"");
  }
  config.context = cl.valueOr("context", "knn");
  if (config.context != "knn" && config.context != "global") {
    throw UsageError("--context: expected knn or global, got \"" + config.context + "\"");
  }
  config.sceneNetworkPoints = config.objectNetworkPoints =
      static_cast<int>(cl.integer("network-points", 256, 8, 65536));
  config.robustnessFeatureCap = cl.real("robustness-feature", 0.0, 0.0, 1e12);
  config.k = static_cast<int>(cl.integer("k", 16, 1, 1024));
  config.queryPoints = static_cast<int>(cl.integer("query-points", 64, 1, 65536));
  config.positionScale = set.positionScale;
  config.seed = seed;
  return config;
}

}  // namespace

int train(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl = trainCommandLine();
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string outPath = cl.output("out");
  const Dataset data = readDataset(cl.required("data"));
  const std::string excluded = cl.valueOr("exclude-scene", "");
  requireSceneInDataset(data, excluded);
  const ml::TrainingSet set = ml::trainingSet(data, excluded);
  const std::vector<ml::TrainingExample>& examples = set.examples;
  if (examples.empty()) throw UsageError("--data: no placements left to train on");

  ml::TrainOptions options = trainOptionsFrom(cl, outPath);
  const std::string logPath = cl.valueOr("log", outPath + ".log.csv");
  cl.checkOutput("log", logPath);
  if (cl.flag("distributed")) {
    try {
      options.distributed = ml::distributedFromEnvironment();
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--distributed: ") + e.what());
    }
    options.distributed.timeoutSeconds = cl.real("distributed-timeout", 300, 1, 1e6);
  } else if (cl.value("distributed-timeout")) {
    throw UsageError("--distributed-timeout: only with --distributed");
  }
  const bool writer = options.distributed.rank == 0;  // rank 0 writes; the others only compute

  // the outputs' refusals (a file of the dataset, a pipe, a broken link) now, not after the training
  for (const std::string& path : {outPath, logPath, options.checkpointPath}) checkWritable(path);

  ml::ModelMetadata metadata;
  metadata.datasetManifestHash = data.identity;
  metadata.excludedScene = excluded;
  metadata.objectName = data.objectName;
  ml::DiffusionModel model = options.resumeFrom.empty() ? ml::DiffusionModel(modelConfigFrom(cl, set, options.seed))
                                                        : ml::DiffusionModel::fromCheckpoint(options.resumeFrom);
  if (!options.resumeFrom.empty()) releaseInput(options.resumeFrom);  // resuming into its own checkpoint is the rule
  applyDevice(model, cl);
  std::vector<ml::EpochLog> log;
  options.onEpoch = [&](const std::vector<ml::EpochLog>& rows) {  // rank 0 only
    log = rows;
    writeFileAtomically(logPath, csvLog(rows));
  };
  // the banner once everything is checked: an error is then the only line on stderr
  options.onStart = [&](int epochsDone) {
    if (options.distributed.worldSize > 1) {
      err << "train: rank " << options.distributed.rank << " of " << options.distributed.worldSize << " at "
          << options.distributed.masterAddress << ":" << options.distributed.masterPort << "\n";
      if (!writer) return;
    }
    err << "train: " << examples.size() << " placements from " << set.scenes << " scene(s)"
        << (excluded.empty() ? "" : " (" + excluded + " left out)") << ", " << model.parameterCount() << " parameters, "
        << options.epochs << " epochs on " << model.device()
        << (epochsDone > 0 ? ", resuming after epoch " + std::to_string(epochsDone) : std::string()) << "\n";
  };
  const auto start = Clock::now();
  std::ostream discard(nullptr);  // the other ranks' progress: rank 0 shows the run's
  TerminalProgress progress(writer ? err : discard);
  try {
    log = model.train(examples, options, progress, metadata);
  } catch (const Cancelled&) {
    progress.finish();
    err << "train: stopped after epoch " << (log.empty() ? 0 : log.back().epoch + 1) << "; continue with --resume "
        << options.checkpointPath << "\n";
    return kTaskFailed;
  }
  progress.finish();
  if (!writer) {
    err << "train: rank " << options.distributed.rank << " done after " << options.epochs << " epochs ("
        << secondsSince(start) << " s); rank 0 writes the model\n";
    return kSuccess;
  }
  writeFileAtomically(logPath, csvLog(log));
  model.save(outPath);
  err << "train: final loss " << log.back().loss << " after " << options.epochs << " epochs (" << secondsSince(start)
      << " s); wrote " << outPath << ", " << logPath << " and " << options.checkpointPath << "\n";
  return kSuccess;
}

namespace {

// settling's options, declared once
const OptionTable<SettleOptions>& settleTable() {
  static const auto table =
      OptionTable<SettleOptions>()
          .real("settle-max", "M", "largest settling shift (m); farther candidates stay as sampled",
                &SettleOptions::maxShift, 0.0, 1e3)
          .real("settle-tilt", "DEG", "level a candidate tilted by at most DEG onto its face (0 = never)",
                &SettleOptions::maxTiltDegrees, 0.0, 90.0);
  return table;
}

}  // namespace

namespace {

// "--guidance-every" for "guidance_every"
std::string optionName(const std::string& key) {
  std::string name = key;
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

// a field's range as the help ("0..1 m", "sample|estimate") or the Markdown table ("0 to 1 m", "… or …") says it
std::string rangeText(const ml::SamplerField& f, const std::string& to, const std::string& orWord) {
  if (f.kind == ml::SamplerFieldKind::Choice) return f.choices[0] + orWord + f.choices[1];
  if (f.kind == ml::SamplerFieldKind::Flag) return "true" + orWord + "false";
  std::ostringstream r;
  r << f.min << to << f.max << (f.unit.empty() ? "" : " " + f.unit);
  return r.str();
}

// a JSON value as set() reads it: a string as it is, anything else as its JSON text
std::string settingText(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

}  // namespace

std::vector<OptionSpec> samplerRows(const std::string& defaultPreset) {
  const ml::SamplerConfig base = ml::SamplerConfig::preset(defaultPreset);
  std::string presets;
  for (const auto& p : ml::SamplerConfig::presetNames()) presets += (presets.empty() ? "" : "|") + p;
  std::vector<OptionSpec> rows{
      {"preset", presets, "the sampler's settings: poise (the best measured) or paper (the paper's method)",
       defaultPreset},
      {"config", "FILE",
       "sampler settings from a JSON file (a \"sampler\" object as every report writes it, or one of "
       "its own); over the preset",
       ""},
      {"set", "KEY=VALUE", "one sampler setting (repeatable; the keys below); over the preset and --config", "", true}};
  for (const auto& f : ml::samplerFields()) rows.back().completions.push_back(f.key + "=");
  for (const auto& f : ml::samplerFields()) {
    if (!f.option) continue;
    rows.push_back({optionName(f.key), f.kind == ml::SamplerFieldKind::Integer ? "N" : "X",
                    f.help + " (= --set " + f.key + "=…)", base.text(f.key)});
  }
  return rows;
}

std::string samplerEpilogue(const std::string& defaultPreset) {
  std::ostringstream s;
  s << "sampler settings (--set KEY=VALUE, --config FILE): key, value in the " << defaultPreset
    << " preset [in the paper preset], range, what it does\n";
  std::string group;
  for (const auto& f : ml::samplerFields()) {
    if (f.group != group) s << "  " << (group = f.group) << ":\n";
    const double first = defaultPreset == "paper" ? f.paper : f.poise,
                 other = defaultPreset == "paper" ? f.poise : f.paper;
    std::string value =
        ml::samplerValueText(f, first) + (first != other ? " [" + ml::samplerValueText(f, other) + "]" : "");
    std::string left = "    " + f.key;
    left.resize(std::max<std::size_t>(left.size() + 2, 26), ' ');
    std::string range = rangeText(f, "..", "|");
    value.resize(std::max<std::size_t>(value.size() + 2, 14), ' ');
    range.resize(std::max<std::size_t>(range.size() + 2, 16), ' ');
    s << left << value << range << f.help << "\n";
  }
  return s.str();
}

std::string samplerMarkdown() {
  std::ostringstream s;
  s << "| key | poise | paper | range | what it does |\n|---|---|---|---|---|\n";
  for (const auto& f : ml::samplerFields()) {
    s << "| `" << f.key << "` | " << ml::samplerValueText(f, f.poise) << " | " << ml::samplerValueText(f, f.paper)
      << " | " << rangeText(f, " to ", " or ") << " | " << f.help
      << (f.option ? " (also `--" + optionName(f.key) + "`)" : "") << " |\n";
  }
  return s.str();
}

ml::SamplerConfig samplerFromJson(const Json& j, ml::SamplerConfig base, const std::string& where) {
  const auto fail = [&where](const std::string& m) { throw std::invalid_argument(where + m); };
  if (!j.is_object()) fail("expected a JSON object of sampler settings, got " + j.dump());
  if (j.contains("format") && j["format"] != "poise-sampler-config") {
    fail("\"format\": expected \"poise-sampler-config\", got " + j["format"].dump());
  }
  if (j.contains("preset")) {
    if (!j["preset"].is_string()) fail("\"preset\": expected \"poise\" or \"paper\", got " + j["preset"].dump());
    try {
      base = ml::SamplerConfig::preset(j["preset"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
  }
  for (const auto& item : j.items()) {
    const std::string& key = item.key();
    if (key == "format" || key == "preset" || key == "changed") continue;  // "changed" is what reports list
    try {
      base.set(key, settingText(item.value()));
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
  }
  return base;
}

ml::SamplerConfig samplerConfigFrom(const CommandLine& cl, const std::string& defaultPreset) {
  std::string presetName = cl.valueOr("preset", defaultPreset);
  ml::SamplerConfig c;
  try {
    c = ml::SamplerConfig::preset(presetName);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--preset: ") + e.what());
  }
  if (const auto file = cl.value("config")) {
    const std::string text = readFile(*file, FileKind::Document);
    Json j;
    try {
      j = Json::parse(text);
    } catch (const Json::exception& e) {
      throw InputError(*file, jsonErrorText(e.what()));
    }
    // a report: its "sampler" object
    if (j.is_object() && !j.contains("format") && j.contains("sampler")) j = j["sampler"];
    if (j.is_object() && j.contains("preset") && cl.value("preset") && j["preset"] != presetName) {
      throw UsageError("--config " + *file + ": its preset is " + j["preset"].dump() + ", --preset says \"" +
                       presetName + "\"; give one of them");
    }
    try {
      c = samplerFromJson(j, c, "");
    } catch (const std::invalid_argument& e) {
      throw InputError(*file, e.what());
    }
  }
  std::map<std::string, std::string> given;
  for (const auto& item : cl.values("set")) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw UsageError("--set " + item + ": expected KEY=VALUE, e.g. --set contact_step=0.5");
    const std::string key = item.substr(0, eq);
    if (given.count(key)) throw UsageError("--set " + key + ": given twice; give it once");
    given[key] = item.substr(eq + 1);
  }
  for (const auto& f : ml::samplerFields()) {
    if (!f.option || !cl.value(optionName(f.key))) continue;
    if (given.count(f.key)) {
      throw UsageError("--" + optionName(f.key) + " and --set " + f.key + "=" + given[f.key] +
                       ": the same setting twice; give one");
    }
    given[f.key] = *cl.value(optionName(f.key));
  }
  for (const auto& [key, text] : given) {
    try {
      c.set(key, text);
    } catch (const std::invalid_argument& e) {
      const ml::SamplerField* f = ml::samplerField(key);
      std::string what = e.what();
      if (f && f->option && cl.value(optionName(key))) {
        // "--steps 0: expected …" rather than "--steps steps = 0: expected …"
        const std::string prefix = key + " = " + text + ": ";
        if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
        throw UsageError("--" + optionName(key) + " " + text + ": " + what);
      }
      throw UsageError("--set " + what);
    }
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("sampler settings: ") + e.what());
  }
  return c;
}

Json samplerJson(const ml::SamplerConfig& c) {
  Json j = Json::object();
  j["preset"] = c.presetName;
  j["changed"] = c.changedFromPreset();
  for (const auto& f : ml::samplerFields()) {
    const double v = c.value(f.key);
    switch (f.kind) {
      case ml::SamplerFieldKind::Real:
        j[f.key] = number(v);
        break;
      case ml::SamplerFieldKind::Integer:
        j[f.key] = static_cast<long long>(v);
        break;
      case ml::SamplerFieldKind::Flag:
        j[f.key] = v != 0;
        break;
      case ml::SamplerFieldKind::Choice:
        j[f.key] = f.choices[static_cast<std::size_t>(v)];
        break;
    }
  }
  return j;
}

// the batch options `sample`, `evaluate` and `reproduce` share: --count, --threads and the sampler's settings
ml::SampleOptions batchOptions(const CommandLine& cl, const std::string& defaultPreset) {
  ml::SampleOptions so(samplerConfigFrom(cl, defaultPreset));
  so.count = static_cast<int>(
      cl.limited("count", 10, 1, inputLimits().candidates, raisedInputLimits().candidates, "candidates"));
  so.threads = static_cast<int>(cl.integer("threads", 2, 1, 256));
  return so;
}

std::vector<OptionSpec> settleRows() { return settleTable().rows(); }

std::vector<OptionSpec> joined(std::initializer_list<std::vector<OptionSpec>> parts) {
  std::vector<OptionSpec> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

SettleOptions settleValues(const CommandLine& cl) { return settleTable().parse(cl); }

std::optional<SettleOptions> settleOptions(const CommandLine& cl) {
  const SettleOptions o = settleValues(cl);  // the values are checked even without --settle
  if (!cl.flag("settle")) return std::nullopt;
  return o;
}

Json settleJson(const SettleOptions& o) {
  return {{"max_shift_m", o.maxShift}, {"max_tilt_deg", o.maxTiltDegrees}, {"clearance_m", o.clearance}};
}

namespace {

// what `sample` and `evaluate` both load: the scene, the object, the model on its device, and the
// validity options that match the planner options (pyramid, engine, threads)
struct ModelRun {
  SceneSpec scene;
  ObjectSpec object;
  ml::DiffusionModel model;
  ValidityOptions validity;
};

ModelRun loadModelRun(const CommandLine& cl, const std::string& sceneFile, const std::string& objectFile,
                      const std::string& modelFile, const PlannerOptions& po, const ml::SampleOptions& so,
                      std::ostream& err, const char* command) {
  const int threads = so.threads;
  const Document scene = requireKind(sceneFile, "poise-scene");
  const Document object = requireKind(objectFile, "poise-object");
  ml::DiffusionModel model = ml::DiffusionModel::load(resolveDataFile(modelFile, DataKind::Model));
  applyDevice(model, cl);
  requireSteps(model, so.steps, modelFile);
  // a model places the object it was trained with; another one's placements mean nothing
  const std::string mismatch = ml::objectMismatch(model.metadata(), object.scene.bodies.front().name);
  if (!mismatch.empty()) {
    err << command << ": warning: " << modelFile << " " << mismatch << " (--object " << model.metadata().objectName
        << ")\n";
  }
  return {scene.scene, ObjectSpec{object.scene.bodies.front(), object.scene.baseDirectory}, std::move(model),
          po.validity(ValidityOptions{}.robustnessPoints, threads)};
}

Json vector9Json(const ml::Vector9d& v) {
  Json a = Json::array();
  for (int k = 0; k < 9; ++k) a.push_back(number(v[k]));
  return a;
}

}  // namespace

Json candidatesJson(const ml::Proposal& proposal) {
  Json candidates = Json::array();
  for (const ml::ProposedCandidate& c : proposal.candidates) {
    Json entry;
    entry["pose"] = poseJson(c.X_WO, false);
    if (c.settle) {
      const SettleResult& s = *c.settle;
      entry["sampled_pose"] = poseJson(c.sampled, false);
      entry["settle"] = {{"settled", s.settled},
                         {"shift_m", s.shift},
                         {"levelled_deg", s.levelledDegrees},
                         {"resting_on", s.settled ? Json(s.restingOn) : Json(nullptr)}};
    }
    const Json report = validityJson(c.report);  // items() refers to it: it must outlive the loop
    for (const auto& [k, v] : report.items()) entry[k] = v;
    candidates.push_back(entry);
  }
  return candidates;
}

namespace {

// serve's "sample": the model cached by file; the clouds and field are the server's placement problem's
Json serveSample(const Json& r, const PlacementProblem& problem, const PlannerOptions& po) {
  // the request's own fields, "preset", a "sampler" object and every sampler setting's key (samplerFields)
  std::vector<std::string> fields{"id",     "command", "scene",   "object", "model",
                                  "count",  "seed",    "threads", "settle", "robustness_points",
                                  "preset", "sampler"};
  for (const auto& f : ml::samplerFields()) fields.push_back(f.key);
  if (r.contains("sampler_steps")) {
    throw std::invalid_argument(
        "sampler_steps: no longer a field; the poise preset (the sampler's steps) is the default, "
        "\"preset\": \"paper\" the paper's method");
  }
  requestFields(r, fields);
  const auto integer = [&r](const char* key, long long fallback, long long lo, long long hi) {
    return requestInteger(r, key, fallback, lo, hi);
  };
  if (!r.contains("model") || !r["model"].is_string())
    throw std::invalid_argument("model: expected the model file's path");
  const std::string modelFile = resolveDataFile(r["model"].get<std::string>(), DataKind::Model);
  static std::map<std::string, std::unique_ptr<ml::DiffusionModel>> models;
  const std::string key = fileSignature(modelFile);
  auto it = models.find(key);
  if (it == models.end()) {
    if (models.size() >= 4) models.clear();
    try {
      it = models.emplace(key, std::make_unique<ml::DiffusionModel>(ml::DiffusionModel::load(modelFile))).first;
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw std::invalid_argument(modelFile + ": " + e.what());
    }
  }
  const ml::DiffusionModel& model = *it->second;
  ml::SampleOptions so;
  so.count = static_cast<int>(integer("count", 10, 1, static_cast<long long>(inputLimits().candidates)));
  // the preset, then a "sampler" object (as a report holds it), then the flat keys: the later wins
  Json settings = Json::object();
  if (r.contains("preset")) settings["preset"] = r["preset"];
  ml::SamplerConfig config = samplerFromJson(settings, ml::SamplerConfig{}, "");
  if (r.contains("sampler")) config = samplerFromJson(r["sampler"], config, "sampler: ");
  Json flat = Json::object();
  for (const auto& f : ml::samplerFields()) {
    if (r.contains(f.key)) flat[f.key] = r[f.key];
  }
  config = samplerFromJson(flat, config, "");
  config.validate();
  requireSteps(model, config.steps, r["model"].get<std::string>());  // its message is the line's answer
  static_cast<ml::SamplerConfig&>(so) = config;
  so.seed = static_cast<std::uint64_t>(integer("seed", 0, 0, (1LL << 53)));
  so.threads = static_cast<int>(integer("threads", 2, 1, 256));
  if (r.contains("settle") && !r["settle"].is_boolean())
    throw std::invalid_argument("settle: expected true or false, got " + r["settle"].dump());
  const std::optional<SettleOptions> settle =
      r.value("settle", false) ? std::optional<SettleOptions>(SettleOptions{}) : std::nullopt;
  const ValidityOptions vo =
      po.validity(static_cast<std::size_t>(integer("robustness_points", 1024, 0, 65536)), so.threads);
  ml::ProposalOptions options;
  options.sampling = so;
  options.settle = settle;
  options.validity = vo;
  const ml::Proposal p = ml::proposePlacements(problem, model, options);
  return {{"seed", so.seed},
          {"sampler", samplerJson(so)},
          {"candidates", candidatesJson(p)},
          {"best", p.best < 0 ? Json(nullptr) : Json(p.best)},
          {"valid_count", p.validCount},
          {"sampling_s", p.timing.total}};
}

const bool kServeSample = (extensions()["sample"] = serveSample, true);

// `sample`'s declaration: its usage, summary and options (--help, the manual, completion)
CommandLine sampleCommandLine() {
  return CommandLine(
      "sample <scene.json> [--object cube] --model <model.pt> [--count 10] [--preset poise|paper]\n"
      "       [--config FILE] [--set KEY=VALUE ...] [--seed S] [--trace trace.json] --out placements.json",
      "Proposes placements of the object in the scene with the diffusion model: --count candidates\n"
      "denoised in one batch, guided towards robust support and corrected onto it (the poise preset, the\n"
      "best measured; --preset paper: the paper's method). Every sampler setting is listed below and is set\n"
      "with --set KEY=VALUE or --config FILE; the output's \"sampler\" object holds them all and is a\n"
      "--config file as it is. Each candidate is validated (penetration,\n"
      "support contact, stability, robustness after placing); \"best\" is the valid candidate with the\n"
      "highest minimum robustness after placing. --trace writes every candidate's pose at every step with\n"
      "J and its gradient (the GUI stepper's input). --settle (beyond the paper) then moves each candidate\n"
      "along gravity — out of a body it penetrates or down onto the first body below — to rest in contact,\n"
      "levelled onto its nearest face if tilted by at most --settle-tilt, before it is validated. The same\n"
      "seed gives the same candidates. --simulate adds to each candidate MuJoCo's verdict (`simulate`).\n"
      "Exit 0 when at least one candidate is valid, 1 when none is.",
      withPyramid(joined(
          {{{"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
            {"model", "FILE", "model file from `poise --no-gui train`, or a shipped model's name (e.g. all)", ""},
            {"count", "K", "candidates", "10"}},
           samplerRows(),
           {{"scene-points", "N", "scene cloud (robustness field) points", "1024"},
            {"object-points", "N", "object cloud points", "1024"},
            {"cloud-seed", "S", "seed of both clouds", "0"},
            {"seed", "S", "sampling seed", "0"},
            {"threads", "T", "CPU threads", "2"},
            {"device", "cpu|cuda", "where the network runs", "cpu"},
            {"trace", "FILE", "write the full denoising trace as JSON", ""},
            {"settle", "", "beyond the paper: move each candidate along gravity to rest in contact", ""}},
           settleRows(),
           {{"out", "FILE", "output JSON (written atomically)", ""}},
           simulateOptions()})),
      1, 1, samplerEpilogue());
}

// the denoising trace file ("poise-sampling-trace"): every candidate's 9-vector at every step, with J and
// its gradient at the guided steps and how far the denoising, the guidance and the noise moved it
Json traceJson(const ml::SampleTrace& trace) {
  Json t;
  t["format"] = "poise-sampling-trace";
  t["version"] = 1;
  t["position_units"] = "m";
  t["vector"] = "x, y, z, r00, r10, r20, r01, r11, r21 (position + first two rotation columns)";
  Json start = Json::array();
  for (const auto& v : trace.start) start.push_back(vector9Json(v));
  t["start"] = start;
  Json steps = Json::array();
  for (std::size_t s = 0; s < trace.timesteps.size(); ++s) {
    Json step;
    step["t"] = trace.timesteps[s];
    step["guided"] = trace.guided[s] != 0;
    Json ps = Json::array(), js = Json::array(), gs = Json::array();
    for (std::size_t i = 0; i < trace.poses[s].size(); ++i) {
      ps.push_back(vector9Json(trace.poses[s][i]));
      js.push_back(number(trace.J[s][i]));
      gs.push_back(vector9Json(trace.gradients[s][i]));
    }
    step["poses"] = ps;
    Json dm = Json::array(), gm = Json::array();
    for (std::size_t i = 0; i < trace.poses[s].size(); ++i) {
      dm.push_back(number(trace.denoiseMoves[s][i]));
      gm.push_back(number(trace.guidanceMoves[s][i]));
    }
    step["denoise_move_m"] = dm;
    step["guidance_move_m"] = gm;
    step["noise_sigma_m"] = number(trace.noiseSigma[s]);
    if (trace.guided[s]) {
      step["J"] = js;
      step["gradient"] = gs;
    }
    steps.push_back(step);
  }
  t["steps"] = steps;
  return t;
}

// `sample`'s sampling options: the batch, the sampler's settings and the seed
ml::SampleOptions sampleOptionsFrom(const CommandLine& cl) {
  ml::SampleOptions so = batchOptions(cl);
  so.seed = seedOption(cl, "seed");
  return so;
}

// `sample`'s clouds and the robustness field's engine and pyramid
PlannerOptions sampleCloudOptions(const CommandLine& cl) {
  PlannerOptions po;
  po.scenePoints =
      cl.limited("scene-points", 1024, 2, inputLimits().networkPoints, raisedInputLimits().networkPoints, "points");
  po.objectPoints =
      cl.limited("object-points", 1024, 2, inputLimits().networkPoints, raisedInputLimits().networkPoints, "points");
  po.cloudSeed = seedOption(cl, "cloud-seed");
  po.pyramid = pyramidFrom(cl);
  po.engine = cl.valueOr("engine", "lp");
  return po;
}

}  // namespace

int sample(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl = sampleCommandLine();
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string outPath = cl.output("out");
  const std::string sceneFile = cl.positional()[0], objectFile = cl.valueOr("object", "cube"),
                    modelFile = cl.required("model");
  const std::string tracePath = cl.valueOr("trace", "");
  cl.checkOutput("trace");
  if (!tracePath.empty() && std::filesystem::weakly_canonical(std::filesystem::absolute(tracePath)) ==
                                std::filesystem::weakly_canonical(std::filesystem::absolute(outPath))) {
    throw UsageError("--trace " + tracePath +
                     ": is also the --out file; one would overwrite the other. Choose another path.");
  }
  const ml::SampleOptions so = sampleOptionsFrom(cl);
  const PlannerOptions po = sampleCloudOptions(cl);

  const std::optional<SettleOptions> settle = settleOptions(cl);
  const std::optional<sim::SimulationOptions> simulation = simulateOptionsFrom(cl);
  ModelRun run = loadModelRun(cl, sceneFile, objectFile, modelFile, po, so, err, "sample");
  // both outputs' refusals (an input, a pipe, a broken link) before sampling: neither is written alone
  checkWritable(outPath);
  if (!tracePath.empty()) checkWritable(tracePath);
  const ml::DiffusionModel& model = run.model;
  const auto tField = Clock::now();
  // the clouds and the scene's robustness field
  const PlacementProblem problem = namingScene(sceneFile, [&] { return PlacementProblem(run.scene, run.object, po); });
  const double fieldSeconds = secondsSince(tField);
  ml::ProposalOptions options;
  options.sampling = so;
  options.settle = settle;
  options.validity = run.validity;
  options.trace = !tracePath.empty();
  const ml::Proposal proposal = ml::proposePlacements(problem, model, options);
  const ml::SampleTrace& trace = proposal.trace;
  const ml::SampleTiming& timing = proposal.timing;
  Json candidates = candidatesJson(proposal);
  const auto tSimulate = Clock::now();
  if (simulation) {
    for (auto& c : candidates) {
      c["simulation"] =
          simulatePlacement(run.scene, run.object.body, run.object.baseDirectory, poseFromJson(c["pose"]), *simulation);
    }
  }
  const double simulateSeconds = secondsSince(tSimulate);
  const int best = proposal.best, validCount = proposal.validCount;
  const double settleSeconds = proposal.settleSeconds, validitySeconds = proposal.validitySeconds;
  Json j;
  j["scene"] = sceneFile;
  j["object"] = objectFile;
  j["model"] = modelFile;
  j["seed"] = so.seed;
  j["sampler"] = samplerJson(so);
  j["settle"] = settle ? settleJson(*settle) : Json(nullptr);
  j["simulation"] = simulation ? mujocoSettingsJson(*simulation) : Json(nullptr);
  j["candidates"] = candidates;
  j["best"] = best < 0 ? Json(nullptr) : Json(best);
  j["valid_count"] = validCount;
  j["timing"] = {
      {"robustness_field_s", fieldSeconds},  {"sampling_s", timing.total},
      {"observation_s", timing.observation}, {"network_s", timing.network},
      {"guidance_s", timing.guidance},       {"settle_s", settleSeconds},
      {"validity_s", validitySeconds},       {"per_batch_s", timing.total + settleSeconds + validitySeconds}};
  if (simulation) j["timing"]["simulation_s"] = simulateSeconds;
  out << j.dump(2) << "\n";
  err << "sample: " << validCount << " of " << proposal.candidates.size() << " candidates valid; "
      << static_cast<int>(std::lround((timing.total + settleSeconds + validitySeconds) * 1000))
      << " ms for the batch incl. validity; ";
  // a failure keeps whatever --out and --trace held: the candidates go to stdout only
  if (validCount == 0) {
    err << "none valid: the candidates are on stdout, " << outPath
        << (tracePath.empty() ? std::string(" was") : " and " + tracePath + " were") << " not written\n";
    return kTaskFailed;
  }
  if (!tracePath.empty()) writeFileAtomically(tracePath, traceJson(trace).dump() + "\n");
  writeFileAtomically(outPath, j.dump(2) + "\n");
  err << "wrote " << (tracePath.empty() ? std::string() : tracePath + " and ") << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli

namespace poise::cli {

namespace {

// `evaluate`'s declaration: its usage, summary and options (--help, the manual, completion)
CommandLine evaluateCommandLine() {
  return CommandLine(
      "evaluate <scene.json> [--object cube] --model <model.pt> [--variations 10] [--count 10]\n"
      "       [--preset poise|paper] [--set KEY=VALUE ...] [--seed S] --out evaluation.json",
      "The model-card evaluation (the paper's protocol): --count candidates in each of\n"
      "--variations seeded variations of the scene (docs/scene-format.md: rotation about gravity, translation),\n"
      "sampled with the sampler's settings (the poise preset unless set) and without guidance (the network\n"
      "alone: γ = 0, no corrections), every candidate validated. Reports the validity rate,\n"
      "valid over penetration-free (V/PF), the median of the candidates' min/median robustness after\n"
      "placing (valid ones) and the time per batch including validity, for both settings, as JSON.\n"
      "--settle adds the same figures for the same candidates settled along gravity (`sample --settle`).",
      withPyramid(joined(
          {{{"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
            {"model", "FILE", "model file from `poise --no-gui train`, or a shipped model's name (e.g. all)", ""},
            {"variations", "N", "seeded variations of the scene", "10"},
            {"count", "K", "candidates per variation", "10"}},
           samplerRows(),
           {{"settle", "", "beyond the paper: also score the candidates settled along gravity", ""}},
           settleRows(),
           {{"seed", "S", "seed of the variations and the sampling", "0"},
            {"threads", "T", "CPU threads", "2"},
            {"device", "cpu|cuda", "where the network runs", "cpu"},
            {"out", "FILE", "output JSON (written atomically)", ""}}})),
      1, 1, samplerEpilogue());
}

// the candidates of one setting over every variation
struct Tally {
  int candidates = 0, valid = 0, penetrationFree = 0;
  std::vector<double> minR, medianR, seconds;
};

Tally tally(const std::vector<ml::VariationResult>& results, ml::BatchResult ml::VariationResult::*batch) {
  Tally t;
  for (const auto& v : results) {
    const ml::BatchResult& b = v.*batch;
    t.seconds.push_back(b.sampleSeconds + b.settleSeconds + b.validitySeconds);  // as the paper times it
    for (const auto& c : b.candidates) {
      ++t.candidates;
      t.penetrationFree += c.penetrationFree ? 1 : 0;
      if (!c.valid) continue;
      ++t.valid;
      t.minR.push_back(c.minRobustness);
      t.medianR.push_back(c.medianRobustness);
    }
  }
  return t;
}

// the upper median (NaN for none), as the evaluation reports it
double upperMedian(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Json tallyJson(const Tally& t, double gamma) {
  Json j;
  j["guidance"] = gamma;
  j["candidates"] = t.candidates;
  j["valid"] = t.valid;
  j["penetration_free"] = t.penetrationFree;
  j["validity_rate"] = static_cast<double>(t.valid) / std::max(1, t.candidates);
  j["valid_over_penetration_free"] =
      t.penetrationFree ? Json(static_cast<double>(t.valid) / t.penetrationFree) : Json(nullptr);
  j["median_min_robustness_N"] = number(upperMedian(t.minR));
  j["median_median_robustness_N"] = number(upperMedian(t.medianR));
  j["median_batch_s"] = upperMedian(t.seconds);
  return j;
}

}  // namespace

int evaluate(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl = evaluateCommandLine();
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string outPath = cl.output("out");
  const std::string sceneFile = cl.positional()[0], objectFile = cl.valueOr("object", "cube"),
                    modelFile = cl.required("model");
  const int variations = static_cast<int>(cl.integer("variations", 10, 1, 100000));
  const auto seed = seedOption(cl, "seed");
  const ml::SampleOptions so = batchOptions(cl);
  const double gamma = so.guidance;
  ml::EvaluationOptions eo;
  eo.variations = variations;
  eo.seed = seed;
  eo.sampling = so;
  eo.clouds.pyramid = pyramidFrom(cl);
  eo.clouds.engine = cl.valueOr("engine", "lp");
  ModelRun run = loadModelRun(cl, sceneFile, objectFile, modelFile, eo.clouds, eo.sampling, err, "evaluate");
  const ml::DiffusionModel& model = run.model;
  eo.validity = run.validity;
  eo.settle = settleOptions(cl);
  TerminalProgress progress(err);
  const std::vector<ml::VariationResult> results =
      namingScene(sceneFile, [&] { return ml::evaluateModel(run.scene, run.object, model, eo, progress); });
  progress.finish();
  const std::optional<SettleOptions>& settle = eo.settle;
  const Tally guided = tally(results, &ml::VariationResult::guided);
  const Tally unguided = tally(results, &ml::VariationResult::unguided);
  const Tally guidedSettled = tally(results, &ml::VariationResult::guidedSettled);
  const Tally unguidedSettled = tally(results, &ml::VariationResult::unguidedSettled);
  Json j;
  j["scene"] = sceneFile;
  j["object"] = objectFile;
  j["model"] = modelFile;
  j["excluded_scene"] = model.metadata().excludedScene;
  j["variations"] = variations;
  j["count"] = so.count;
  j["seed"] = seed;
  j["sampler"] = samplerJson(eo.sampling);
  j["with_guidance"] = tallyJson(guided, gamma);
  j["without_guidance"] = tallyJson(unguided, 0.0);
  if (settle) {
    j["settle"] = settleJson(*settle);
    j["with_guidance"]["settled"] = tallyJson(guidedSettled, gamma);
    j["without_guidance"]["settled"] = tallyJson(unguidedSettled, 0.0);
  }
  writeFileAtomically(outPath, j.dump(2) + "\n");
  out << j.dump(2) << "\n";
  err << "evaluate: validity " << guided.valid << "/" << guided.candidates << " with guidance, " << unguided.valid
      << "/" << unguided.candidates << " without";
  if (settle)
    err << "; settled " << guidedSettled.valid << "/" << guidedSettled.candidates << " and " << unguidedSettled.valid
        << "/" << unguidedSettled.candidates;
  err << "; wrote " << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli

namespace poise::cli {

int modelInfo(const std::vector<std::string>& args, std::ostream& out, std::ostream&) {
  CommandLine cl("model info <model.pt>",
                 "Loads a model file, checking its header, its configuration against the weights' shapes and its\n"
                 "weights checksum (docs/model-files.md), and prints the configuration and training metadata as JSON.",
                 {}, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string file = resolveDataFile(cl.positional()[0], DataKind::Model);
  const ml::DiffusionModel model = ml::DiffusionModel::load(file);
  const ml::ModelConfig& c = model.config();
  const ml::ModelMetadata& md = model.metadata();
  Json j;
  j["model"] = file;
  j["format_version"] = ml::kModelFormatVersion;
  j["weights_verified"] = true;
  j["parameters"] = model.parameterCount();
  j["config"] = {{"denoiser", c.denoiser},
                 {"time_steps", c.timeSteps},
                 {"scene_network_points", c.sceneNetworkPoints},
                 {"object_network_points", c.objectNetworkPoints},
                 {"context", c.context},
                 {"k", c.k},
                 {"query_points", c.queryPoints},
                 {"max_context", c.maxContext},
                 {"latent", c.latent},
                 {"width", c.width},
                 {"time_embedding", c.timeEmbedding},
                 {"position_scale", number(c.positionScale)},
                 {"robustness_feature_cap", number(c.robustnessFeatureCap)},
                 {"seed", c.seed}};
  j["metadata"] = {{"dataset_manifest_hash", md.datasetManifestHash},
                   {"excluded_scene", md.excludedScene},
                   {"git_revision", md.gitRevision},
                   {"training_seed", md.trainingSeed},
                   {"epochs", md.epochs},
                   {"final_loss", number(md.finalLoss)}};
  if (!md.objectName.empty()) j["metadata"]["object"] = md.objectName;
  out << j.dump(2) << "\n";
  return kSuccess;
}

int modelUpgrade(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl(
      "model upgrade <model.pt> --out <new.pt>",
      "Rewrites a model file of an earlier format (version 2: no weights checksum) in the current one, with\n"
      "the same configuration, metadata and weights; a current file is rewritten unchanged. --out may\n"
      "equal the input (the file is replaced atomically).",
      {{"out", "FILE", "the converted model file (written atomically)", ""}}, 1, 1);
  if (cl.helpPrinted(args, out)) return kSuccess;
  const std::string file = cl.positional()[0];
  // replacing the input in place is this command's purpose (atomically: the old file stays if anything fails)
  const std::string outPath = cl.required("out") == file ? file : cl.output("out");
  const ml::DiffusionModel model = ml::DiffusionModel::load(file, /*allowUnverified=*/true);
  if (outPath == file) releaseInput(file);
  model.save(outPath);
  err << "wrote " << outPath << " (model format version " << ml::kModelFormatVersion << ")\n";
  return kSuccess;
}

}  // namespace poise::cli
