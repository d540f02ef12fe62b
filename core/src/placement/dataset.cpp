#include "poise/placement/dataset.h"
#include "poise/statics/statics_model.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "poise/base/diagnostics.h"
#include "poise/base/file_io.h"
#include "poise/base/random.h"
#include "poise/cloud/cloud_io.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/robustness.h"
#include "poise/version.h"

namespace poise {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

// the seed of one planner run: a function of (dataset seed, scene, placement, attempt) only, so that any
// sharding or resume order gives the same placements
std::uint64_t placementSeed(std::uint64_t seed, std::size_t scene, int index, int attempt) {
  return splitmix64(splitmix64(splitmix64(seed ^ 0x504F495345ULL) + scene) +
                    static_cast<std::uint64_t>(index) * 1000003ULL + static_cast<std::uint64_t>(attempt));
}

struct SceneEntry {
  std::string name, file, hash;
  std::string stem;  // the scene's file names in the folder: its name made safe (fileStem)
  SceneSpec spec;
};

// a name as a file name inside the dataset folder: ASCII letters, digits, '-', '_' and a '.' after the first
// character kept, every other byte '_' ("../.." gives "_._.."): no name reaches outside the folder
std::string fileStem(const std::string& name, std::size_t index) {
  std::string stem;
  for (const char c : name.substr(0, 100)) {
    const bool plain =
        std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || (c == '.' && !stem.empty());
    stem += plain && static_cast<unsigned char>(c) < 0x80 ? c : '_';
  }
  if (stem.find_first_not_of('_') == std::string::npos) stem = "scene-" + std::to_string(index);
  return stem;
}

// a CSV field: quoted (RFC 4180) when it holds a comma, a quote or a line break
std::string csvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// the scene's planner; a scene that does not stand on its own is named by its file
std::unique_ptr<Planner> plannerOf(const SceneEntry& e, const ObjectSpec& object, const PlannerOptions& options) {
  try {
    return std::make_unique<Planner>(e.spec, object, options);
  } catch (const SceneUnstable& u) {
    throw SceneUnstable(e.file + ": " + u.what());
  }
}

struct Inputs {
  std::vector<SceneEntry> scenes;
  ObjectSpec object;
  std::string objectHash;
};

Inputs loadInputs(const DatasetConfig& config) {
  Inputs in;
  Diagnostics diag;
  if (config.sceneFiles.empty()) diag.error("", "", "no scene files given; list them with --scenes a.json,b.json");
  for (const auto& file : config.sceneFiles) {
    auto r = loadScene(file);
    diag.append(r.diagnostics);
    if (!r.ok()) continue;
    diag.append(interpenetrationErrors(compile(*r.value), file));
    SceneEntry e;
    e.file = file;
    e.spec = *r.value;
    e.name = e.spec.name.empty() ? fs::path(file).stem().string() : e.spec.name;
    e.hash = fnv1a64(sceneToJson(e.spec));
    e.stem = fileStem(e.name, in.scenes.size());
    for (const auto& other : in.scenes) {
      if (other.name == e.name) diag.error(file, "/name", "scene name \"" + e.name + "\" is used twice in the dataset");
    }
    // two names made the same by fileStem: the later one's files take its index too, until no other has it
    const auto taken = [&](const std::string& stem) {
      return std::any_of(in.scenes.begin(), in.scenes.end(), [&](const SceneEntry& o) { return o.stem == stem; });
    };
    for (std::size_t n = in.scenes.size(); taken(e.stem); ++n)
      e.stem = fileStem(e.name, in.scenes.size()) + "-" + std::to_string(n);
    in.scenes.push_back(std::move(e));
  }
  auto o = loadObject(config.objectFile);
  diag.append(o.diagnostics);
  if (diag.hasErrors()) throw InputError(diag);
  in.object = *o.value;
  in.objectHash = fnv1a64(objectToJson(in.object));
  return in;
}

// everything that determines the dataset's content: a folder holds one configuration
Json configJson(const DatasetConfig& c, const Inputs& in) {
  Json j;
  j["format"] = "poise-dataset-config";
  j["version"] = kDatasetFormatVersion;
  Json scenes = Json::array();
  for (const auto& s : in.scenes) scenes.push_back({{"name", s.name}, {"file", s.file}, {"hash", s.hash}});
  j["scenes"] = scenes;
  j["object"] = {{"name", in.object.body.name}, {"file", c.objectFile}, {"hash", in.objectHash}};
  j["per_scene"] = c.perScene;
  j["seed"] = c.seed;
  j["unit_size"] = c.unitSize;
  j["max_attempts"] = c.maxAttempts;
  const PlannerOptions& p = c.planner;
  j["planner"] = {{"variant", variantName(p.variant)},
                  {"max_iterations", p.maxIterations},
                  {"scene_points", p.scenePoints},
                  {"object_points", p.objectPoints},
                  {"cloud_seed", p.cloudSeed},
                  {"engine", p.engine},
                  {"pyramid_sides", p.pyramid.sides},
                  {"pyramid", p.pyramid.circumscribed ? "circumscribed" : "inscribed"},
                  {"cap_high_quantile", p.capHighQuantile},
                  {"cap_low_quantile", p.capLowQuantile}};
  return j;
}

struct Unit {
  std::size_t scene;
  int block;
  int begin, end;  // placement indices [begin, end)
  std::string file;
};

std::vector<Unit> makeUnits(const DatasetConfig& c, const Inputs& in, const std::string& outDir) {
  std::vector<Unit> units;
  for (std::size_t s = 0; s < in.scenes.size(); ++s) {
    for (int b = 0, begin = 0; begin < c.perScene; ++b, begin += c.unitSize) {
      char name[64];
      std::snprintf(name, sizeof name, "-%04d.jsonl", b);
      units.push_back(
          {s, b, begin, std::min(c.perScene, begin + c.unitSize), outDir + "/units/" + in.scenes[s].stem + name});
    }
  }
  return units;
}

void createFolder(const std::string& outDir) {
  std::error_code ec;
  const bool existed = fs::is_directory(outDir, ec);
  fs::create_directories(outDir + "/units", ec);
  if (ec) {
    // a folder that is there but read-only is not one that "cannot be created"
    throw InputError(outDir, existed ? "cannot write in the dataset folder (" + ec.message() +
                                           "): it exists but is not writable. Make it writable or choose another --out"
                                     : "cannot create the dataset folder: " + ec.message());
  }
}

// under the folder's lock: no other run writes there, so every temporary is a dead run's
void prepareFolder(const std::string& outDir, const Json& config) {
  std::error_code ec;
  const std::string path = outDir + "/config.json";
  if (fs::exists(path)) {
    Json existing;
    try {
      existing = Json::parse(readFile(path));
    } catch (const nlohmann::json::exception&) {
      throw InputError(path, "is not a dataset configuration (corrupt JSON); remove the folder or use another --out");
    }
    if (existing != config) {
      std::string differs;
      for (const auto& [key, value] : config.items()) {
        if (!existing.contains(key) || existing[key] != value) differs += (differs.empty() ? "" : ", ") + key;
      }
      throw InputError(outDir, "holds a dataset made with other parameters (they differ in: " + differs +
                                   "); use another --out folder or delete this one");
    }
  } else {
    writeFileAtomically(path, config.dump(2) + "\n");
  }
  // temporaries of an interrupted run are never complete files: remove them
  for (const auto& entry : fs::directory_iterator(outDir + "/units")) {
    if (entry.path().filename().string().find(".tmp-") != std::string::npos) fs::remove(entry.path(), ec);
  }
}

Json placementLine(const std::string& scene, int index, const PlanResult& r, int attempts) {
  const auto& q = r.X_WO.orientation;
  Json j;
  j["scene"] = scene;
  j["index"] = index;
  j["position"] = {r.X_WO.position.x(), r.X_WO.position.y(), r.X_WO.position.z()};
  j["quaternion"] = {q.x(), q.y(), q.z(), q.w()};
  j["vector9"] = poseVector(r.X_WO);
  j["iterations"] = r.iterations;
  j["attempts"] = attempts;
  j["support"] = r.report.supportBodies.empty() ? std::string() : r.report.supportBodies.front();
  return j;
}

// one unit: its placements, then its file (atomically) and a timing sidecar
void runUnit(const Unit& u, const DatasetConfig& c, const SceneEntry& scene, const Planner& planner,
             std::atomic<std::size_t>& placementsDone, const std::atomic<bool>& stop) {
  const auto start = Clock::now();
  std::string lines;
  long iterations = 0;
  for (int i = u.begin; i < u.end; ++i) {
    if (stop) return;  // the unit stays absent: it is redone on resume
    bool found = false;
    for (int attempt = 0; attempt < c.maxAttempts && !found; ++attempt) {
      Rng rng(placementSeed(c.seed, u.scene, i, attempt));
      const PlanResult r = planner.plan(rng);
      iterations += r.iterations;
      if (r.success) {
        lines += placementLine(scene.name, i, r, attempt + 1).dump() + "\n";
        found = true;
      }
    }
    if (!found) {
      throw std::runtime_error("scene " + scene.name + ", placement " + std::to_string(i) + ": no valid pose in " +
                               std::to_string(c.maxAttempts) + " planner runs of " +
                               std::to_string(c.planner.maxIterations) + " iterations");
    }
    ++placementsDone;
  }
  writeFileAtomically(u.file, lines);
  const double s = std::chrono::duration<double>(Clock::now() - start).count();
  writeFileAtomically(u.file + ".timing.json", Json({{"seconds", s}, {"iterations", iterations}}).dump() + "\n");
}

Json coverageJson(const std::vector<Json>& placements, const Planner& planner) {
  // per support body: how many placements, and a histogram of the object's x over the body's extent
  std::map<std::string, std::vector<double>> xs;
  for (const auto& p : placements) xs[p["support"].get<std::string>()].push_back(p["position"][0].get<double>());
  Json out = Json::array();
  const auto& geometry = planner.evaluator().sceneGeometry();
  for (const auto& [body, values] : xs) {
    Json entry;
    entry["support"] = body;
    entry["placements"] = values.size();
    const std::string& support = body;  // a structured binding cannot be captured in C++17
    auto it = std::find_if(geometry.begin(), geometry.end(), [&](const BodyGeometry& g) { return g.name == support; });
    if (it != geometry.end()) {
      const Aabb box = worldBoundingBox(*it);
      const double width = 0.5;
      const int bins = std::max(1, static_cast<int>(std::ceil((box.max.x() - box.min.x()) / width - 1e-9)));
      std::vector<int> counts(static_cast<std::size_t>(bins), 0);
      for (double x : values) {
        const int b = std::clamp(static_cast<int>(std::floor((x - box.min.x()) / width)), 0, bins - 1);
        ++counts[static_cast<std::size_t>(b)];
      }
      const auto covered = std::count_if(counts.begin(), counts.end(), [](int n) { return n > 0; });
      entry["x_bins"] = {{"min", box.min.x()}, {"width", width}, {"counts", counts}};
      entry["coverage"] = static_cast<double>(covered) / bins;
    }
    out.push_back(entry);
  }
  return out;
}

// the units' placement records merged in order, as CSV and JSON Lines, with each scene's records and its
// planner time and iterations (from the units' timing files, informative only)
struct MergedUnits {
  std::string csv = "scene,index,x,y,z,qx,qy,qz,qw,r00,r10,r20,r01,r11,r21,iterations,attempts,support\n";
  std::string jsonl;
  std::vector<std::vector<Json>> perScene;
  std::vector<double> sceneSeconds;
  std::vector<long> sceneIterations;
};

// line `line` of a unit file as a placement record (InputError naming the file when it is not one)
Json placementRecord(const std::string& text, const std::string& file, int line) {
  try {
    Json p = Json::parse(text);
    for (const auto* key :
         {"scene", "index", "position", "quaternion", "vector9", "iterations", "attempts", "support"}) {
      if (!p.contains(key)) throw std::invalid_argument(std::string("no \"") + key + "\"");
    }
    return p;
  } catch (const std::exception& e) {
    const std::string why = dynamic_cast<const Json::parse_error*>(&e) ? "not valid JSON: truncated?" : e.what();
    throw InputError(file, "line " + std::to_string(line) + " is not a placement record (" + why +
                               "): the file is corrupt. Delete it and run the same command again to remake it.");
  }
}

MergedUnits mergeUnits(const std::vector<Unit>& units, std::size_t scenes) {
  MergedUnits merged;
  merged.perScene.resize(scenes);
  merged.sceneSeconds.assign(scenes, 0.0);
  merged.sceneIterations.assign(scenes, 0);
  for (const auto& u : units) {
    const std::string text = readFile(u.file);
    std::size_t start = 0;
    for (int line = 1; start < text.size(); ++line) {
      const auto eol = text.find('\n', start);
      const Json p = placementRecord(text.substr(start, eol - start), u.file, line);
      start = eol == std::string::npos ? text.size() : eol + 1;
      merged.jsonl += p.dump() + "\n";
      std::string& csv = merged.csv;
      csv += csvField(p["scene"].get<std::string>()) + "," + std::to_string(p["index"].get<int>());
      for (const auto* key : {"position", "quaternion"}) {
        for (const auto& v : p[key]) csv += "," + exactText(v.get<double>());
      }
      for (std::size_t k = 3; k < 9; ++k) csv += "," + exactText(p["vector9"][k].get<double>());  // rotation columns
      csv += "," + std::to_string(p["iterations"].get<int>()) + "," + std::to_string(p["attempts"].get<int>()) + "," +
             csvField(p["support"].get<std::string>()) + "\n";
      merged.perScene[u.scene].push_back(p);
    }
    try {
      const Json t = Json::parse(readFile(u.file + ".timing.json"));
      merged.sceneSeconds[u.scene] += t["seconds"].get<double>();
      merged.sceneIterations[u.scene] += t["iterations"].get<long>();
    } catch (const std::exception&) {
      // timing is informative only
    }
  }
  return merged;
}

// all units present: merged placements, clouds, scene copies and the manifest
void finalize(const DatasetConfig& c, const Inputs& in, const std::string& outDir, const std::vector<Unit>& units,
              std::vector<std::unique_ptr<Planner>>& planners, double runSeconds) {
  const MergedUnits merged = mergeUnits(units, in.scenes.size());
  const std::vector<std::vector<Json>>& perScene = merged.perScene;
  Json manifest;
  manifest["format"] = "poise-dataset";
  manifest["version"] = kDatasetFormatVersion;
  manifest["config"] = configJson(c, in);
  manifest["git_revision"] = kGitRevision;
  Json scenes = Json::array();
  for (std::size_t s = 0; s < in.scenes.size(); ++s) {
    const SceneEntry& e = in.scenes[s];
    if (!planners[s]) planners[s] = plannerOf(e, in.object, c.planner);
    const std::string dir = outDir + "/scenes/" + e.stem;
    fs::create_directories(dir);
    saveScene(e.spec, dir + "/scene.json");
    writePly(planners[s]->sceneCloud(), dir + "/cloud.ply");
    scenes.push_back({{"name", e.name},
                      {"file", e.file},
                      {"hash", e.hash},
                      {"scene", "scenes/" + e.stem + "/scene.json"},
                      {"cloud", "scenes/" + e.stem + "/cloud.ply"},
                      {"placements", perScene[s].size()},
                      {"coverage", coverageJson(perScene[s], *planners[s])}});
  }
  manifest["scenes"] = scenes;
  writePly(planners.front()->objectCloud(), outDir + "/object.ply");
  manifest["object"] = {
      {"name", in.object.body.name}, {"file", c.objectFile}, {"hash", in.objectHash}, {"cloud", "object.ply"}};
  manifest["files"] = {{"placements_csv", "placements.csv"}, {"placements_jsonl", "placements.jsonl"}};
  std::size_t total = 0;
  for (const auto& p : perScene) total += p.size();
  manifest["counts"] = {{"scenes", in.scenes.size()}, {"placements", total}};
  Json timing;
  timing["last_run_s"] = runSeconds;
  Json perSceneTiming = Json::object();
  for (std::size_t s = 0; s < in.scenes.size(); ++s) {
    perSceneTiming[in.scenes[s].name] = {{"planner_s", merged.sceneSeconds[s]},
                                         {"planner_iterations", merged.sceneIterations[s]},
                                         {"robustness_field_s", planners[s]->robustnessSeconds()}};
  }
  timing["per_scene"] = perSceneTiming;
  manifest["timing"] = timing;  // the only part of the folder that varies between identical runs
  writeFileAtomically(outDir + "/placements.csv", merged.csv);
  writeFileAtomically(outDir + "/placements.jsonl", merged.jsonl);
  writeFileAtomically(outDir + "/manifest.json", manifest.dump(2) + "\n");
}

}  // namespace

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

DatasetRunSummary generateDataset(const DatasetConfig& config, const std::string& outDir, const ShardSpec& shard,
                                  Progress& progress, int threads) {
  const auto start = Clock::now();
  if (config.perScene < 1) throw InputError("", "--per-scene must be at least 1");
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw InputError("", "shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
                             " is not valid; use --shard i/N with 0 <= i < N");
  }
  const Inputs in = loadInputs(config);
  createFolder(outDir);
  const FolderLock lock(outDir);
  prepareFolder(outDir, configJson(config, in));
  const std::vector<Unit> units = makeUnits(config, in, outDir);
  DatasetRunSummary summary;
  summary.unitsTotal = static_cast<int>(units.size());
  std::vector<const Unit*> todo;
  std::size_t todoPlacements = 0;
  for (std::size_t u = 0; u < units.size(); ++u) {
    if (static_cast<int>(u % static_cast<std::size_t>(shard.count)) != shard.index) continue;
    if (fs::exists(units[u].file)) {
      ++summary.unitsSkipped;
      continue;
    }
    todo.push_back(&units[u]);
    todoPlacements += static_cast<std::size_t>(units[u].end - units[u].begin);
  }
  // planners (clouds + robustness field) once per scene that has work
  std::vector<std::unique_ptr<Planner>> planners(in.scenes.size());
  for (const Unit* u : todo) {
    if (!planners[u->scene]) {
      progress.report(0.0, "robustness field of " + in.scenes[u->scene].name);
      planners[u->scene] = plannerOf(in.scenes[u->scene], in.object, config.planner);
    }
  }
  std::atomic<std::size_t> nextUnit{0}, placementsDone{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failureMutex;
  std::atomic<int> unitsDone{0};
  auto work = [&] {
    try {
      for (std::size_t k = nextUnit++; k < todo.size() && !stop; k = nextUnit++) {
        const Unit& u = *todo[k];
        runUnit(u, config, in.scenes[u.scene], *planners[u.scene], placementsDone, stop);
        if (!stop) ++unitsDone;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failureMutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  const int n = std::max(1, threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) pool.emplace_back(work);
  while (!stop && placementsDone < todoPlacements) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    progress.report(todoPlacements ? static_cast<double>(placementsDone) / static_cast<double>(todoPlacements) : 1.0,
                    "placements");
    if (progress.cancelled()) stop = true;
  }
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  summary.unitsDone = unitsDone;
  if (progress.cancelled()) throw Cancelled();
  const bool all = std::all_of(units.begin(), units.end(), [](const Unit& u) { return fs::exists(u.file); });
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (all) {
    progress.report(1.0, "writing the dataset");
    finalize(config, in, outDir, units, planners, summary.seconds);
    summary.complete = true;
  }
  return summary;
}

DatasetRunSummary mergeDatasets(const std::vector<std::string>& partDirs, const std::string& outDir) {
  if (partDirs.empty()) throw InputError("", "no part folders given to merge");
  // every part must hold the same configuration; it is read back into a DatasetConfig
  const std::string firstConfig = readFile(partDirs.front() + "/config.json");
  for (const auto& part : partDirs) {
    if (readFile(part + "/config.json") != firstConfig) {
      throw InputError(part,
                       "was made with other parameters than " + partDirs.front() + "; only parts of one dataset merge");
    }
  }
  const Json cj = Json::parse(firstConfig);
  DatasetConfig c;
  for (const auto& s : cj["scenes"]) c.sceneFiles.push_back(s["file"].get<std::string>());
  c.objectFile = cj["object"]["file"].get<std::string>();
  c.perScene = cj["per_scene"].get<int>();
  c.seed = cj["seed"].get<std::uint64_t>();
  c.unitSize = cj["unit_size"].get<int>();
  c.maxAttempts = cj["max_attempts"].get<int>();
  const Json& p = cj["planner"];
  c.planner.variant = p["variant"] == "uniform" ? PlannerOptions::Variant::Uniform : PlannerOptions::Variant::Robust;
  c.planner.maxIterations = p["max_iterations"].get<int>();
  c.planner.scenePoints = p["scene_points"].get<std::size_t>();
  c.planner.objectPoints = p["object_points"].get<std::size_t>();
  c.planner.cloudSeed = p["cloud_seed"].get<std::uint64_t>();
  c.planner.engine = p["engine"].get<std::string>();
  c.planner.pyramid.sides = p["pyramid_sides"].get<int>();
  c.planner.pyramid.circumscribed = p["pyramid"] == "circumscribed";
  c.planner.capHighQuantile = p["cap_high_quantile"].get<double>();
  c.planner.capLowQuantile = p["cap_low_quantile"].get<double>();
  const Inputs in = loadInputs(c);
  if (configJson(c, in).dump(2) + "\n" != firstConfig) {
    throw InputError(partDirs.front(), "the scene or object files changed since the parts were made (hashes differ)");
  }
  createFolder(outDir);
  const FolderLock lock(outDir);
  prepareFolder(outDir, configJson(c, in));
  const std::vector<Unit> units = makeUnits(c, in, outDir);
  for (const auto& part : partDirs) {
    for (const auto& u : units) {
      const fs::path from = fs::path(part) / "units" / fs::path(u.file).filename();
      if (fs::exists(u.file) || !fs::exists(from)) continue;
      writeFileAtomically(u.file, readFile(from.string()));
      if (fs::exists(from.string() + ".timing.json")) {
        writeFileAtomically(u.file + ".timing.json", readFile(from.string() + ".timing.json"));
      }
    }
  }
  DatasetRunSummary summary;
  summary.unitsTotal = static_cast<int>(units.size());
  summary.unitsSkipped =
      static_cast<int>(std::count_if(units.begin(), units.end(), [](const Unit& u) { return fs::exists(u.file); }));
  if (summary.unitsSkipped == summary.unitsTotal) {
    std::vector<std::unique_ptr<Planner>> planners(in.scenes.size());
    finalize(c, in, outDir, units, planners, 0.0);
    summary.complete = true;
  }
  return summary;
}

Dataset readDataset(const std::string& directory) {
  Dataset d;
  d.directory = directory;
  noteInputFolder(directory);  // a command that reads a dataset writes nothing inside it
  const std::string manifestPath = directory + "/manifest.json";
  if (!fs::exists(manifestPath)) {
    throw InputError(manifestPath,
                     "not found: " + directory + " is not a dataset folder (make one with `poise --no-gui dataset`)");
  }
  Json manifest;
  try {
    manifest = Json::parse(readFile(manifestPath));
  } catch (const Json::exception& e) {
    throw InputError(manifestPath, jsonErrorText(e.what()) + "; remake the dataset with `poise --no-gui dataset`");
  }
  if (!manifest.is_object() || !manifest.contains("format") || !manifest["format"].is_string() ||
      !manifest.contains("version") || !manifest["version"].is_number_integer()) {
    throw InputError(manifestPath,
                     "is not a dataset manifest (a JSON object with \"format\": \"poise-dataset\" and "
                     "\"version\"); remake the dataset with `poise --no-gui dataset`");
  }
  if (manifest.value("format", "") != "poise-dataset") {
    throw InputError(manifestPath,
                     "/format: expected \"poise-dataset\", got " + manifest.value("format", Json("")).dump());
  }
  if (manifest.value("version", 0) != kDatasetFormatVersion) {
    throw InputError(manifestPath, "/version: this Poise reads dataset version " +
                                       std::to_string(kDatasetFormatVersion) + ", got " +
                                       manifest.value("version", Json(0)).dump());
  }
  d.identity = fnv1a64(readFile(directory + "/config.json"));
  std::map<std::string, std::size_t> byName;
  try {
    for (const auto& s : manifest.at("scenes")) {
      DatasetScene scene;
      scene.name = s.at("name").get<std::string>();
      scene.cloud = readPly(directory + "/" + s.at("cloud").get<std::string>());
      byName[scene.name] = d.scenes.size();
      d.scenes.push_back(std::move(scene));
    }
    d.objectName = manifest.at("object").at("name").get<std::string>();
    d.object = readPly(directory + "/" + manifest.at("object").at("cloud").get<std::string>());
  } catch (const Json::exception& e) {
    throw InputError(manifestPath, "is incomplete: " + jsonErrorText(e.what()) +
                                       "; remake the dataset with `poise --no-gui dataset`");
  }
  const std::string placementsPath = directory + "/placements.jsonl";
  std::istringstream lines(readFile(placementsPath));
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (line.empty()) continue;
    try {
      const Json j = Json::parse(line);
      const std::string scene = j.at("scene").get<std::string>();
      const auto it = byName.find(scene);
      if (it == byName.end()) {
        throw InputError(placementsPath,
                         "line " + std::to_string(number) + ": scene \"" + scene + "\" is not in manifest.json");
      }
      const auto p = j.at("position").get<std::vector<double>>();
      const auto q = j.at("quaternion").get<std::vector<double>>();
      if (p.size() != 3 || q.size() != 4) throw std::invalid_argument("position needs 3 numbers, quaternion 4");
      Pose X;
      X.position = {p[0], p[1], p[2]};
      const Eigen::Vector4d c(q[0], q[1], q[2], q[3]);
      const QuaternionNorm qn = normalizeQuaternion(q[0], q[1], q[2], q[3]);
      if (!c.allFinite() || !Eigen::Vector3d(p[0], p[1], p[2]).allFinite() || qn.norm < 1e-6) {
        throw std::invalid_argument("position and quaternion must be finite numbers and the quaternion not zero");
      }
      X.orientation = qn.unit;
      d.scenes[it->second].placements.push_back(X);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      throw InputError(placementsPath, "line " + std::to_string(number) + ": " + jsonErrorText(e.what()));
    }
  }
  return d;
}

}  // namespace poise
