// reproduce: the paper's evaluation (its Tables I–IV) regenerated from the shipped models, beside the
// paper's own numbers, as sampled and settled — report.md, report.json and PNG charts
#include <sys/utsname.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <thread>

#include "charts/report_charts.h"
#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "cli/ml_options.h"
#include "cli/statics_options.h"
#include "cli/terminal_progress.h"
#include "poise/base/data_files.h"
#include "poise/base/file_io.h"
#include "poise/base/sha256.h"
#include "poise/ml/reproduction.h"
#include "poise/version.h"

namespace poise::cli {

// reference/nadeau2025-tables.json, compiled in (app/CMakeLists.txt)
extern const char* const kPaperTablesJson;

namespace {

using ml::kAsSampled;
using ml::kGuided;
using ml::kSettled;
using ml::kUnguided;

// ---- the paper's numbers (Nadeau et al. 2025, Tables I–IV; reference/nadeau2025-tables.json) ---------

struct PaperStat {
  double mean, std;
};
struct PaperRow {
  std::string scene;
  double validity[2][4];          // [guidance-free, rob.-guided][Valid ALL, Valid US, V/PF ALL, V/PF US], percent
  PaperStat minR[3], medianR[3];  // planner, no guidance, guided (N)
  PaperStat time[2];              // planner, guided (s per placement)
};
struct PaperTables {
  std::vector<PaperRow> rows;
  // the paper's "Average" rows as printed
  double validityAverage[2][4];
  double minAverage[3], medianAverage[3], timeAverage[2];
};

// the compiled-in tables, read once; a malformed file fails the build's tests, not a user's run
const PaperTables& paper() {
  static const PaperTables tables = [] {
    const Json j = Json::parse(kPaperTablesJson);
    const auto stat = [](const Json& a) { return PaperStat{a.at(0).get<double>(), a.at(1).get<double>()}; };
    const auto four = [](const Json& a, double* out) {
      for (int k = 0; k < 4; ++k) out[k] = a.at(static_cast<std::size_t>(k)).get<double>();
    };
    PaperTables t{};
    for (const auto& [scene, r] : j.at("scenes").items()) {
      PaperRow row{};
      row.scene = scene;
      four(r.at("validity").at("guidance_free"), row.validity[0]);
      four(r.at("validity").at("guided"), row.validity[1]);
      int k = 0;
      for (const char* who : {"planner", "guidance_free", "guided"}) {
        row.minR[k] = stat(r.at("min_robustness").at(who));
        row.medianR[k++] = stat(r.at("median_robustness").at(who));
      }
      row.time[0] = stat(r.at("time").at("planner"));
      row.time[1] = stat(r.at("time").at("guided"));
      t.rows.push_back(row);
    }
    const Json& a = j.at("average");
    four(a.at("validity").at("guidance_free"), t.validityAverage[0]);
    four(a.at("validity").at("guided"), t.validityAverage[1]);
    for (std::size_t k = 0; k < 3; ++k) {
      t.minAverage[k] = a.at("min_robustness").at(k).get<double>();
      t.medianAverage[k] = a.at("median_robustness").at(k).get<double>();
    }
    for (std::size_t k = 0; k < 2; ++k) t.timeAverage[k] = a.at("time").at(k).get<double>();
    return t;
  }();
  return tables;
}

const PaperRow* paperRow(const std::string& scene) {
  for (const auto& r : paper().rows) {
    if (scene == r.scene) return &r;
  }
  return nullptr;
}

// "C-O" for cantilever, as the paper names its models
std::string modelLabel(const std::string& scene) {
  std::string s = scene.empty() ? "?" : std::string(1, static_cast<char>(std::toupper(scene[0])));
  return s + "-O";
}

std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(s[0]));
  return s;
}

// ---- formatting --------------------------------------------------------------------------------------

std::string fixed(double v, int digits) {
  if (std::isnan(v)) return "—";
  if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << v;
  return s.str();
}

std::string percent(double rate) { return std::isnan(rate) ? "—" : fixed(100 * rate, 0); }

std::string cell(const std::string& poise, const std::string& paper) { return poise + " (" + paper + ")"; }

std::string meanStdText(const ml::MeanStd& m, int digits, int variations) {
  if (m.n == 0) return "—";
  std::string s = fixed(m.mean, digits) + " ± " + fixed(m.std, digits);
  if (m.n < variations) s += " [" + std::to_string(m.n) + "/" + std::to_string(variations) + "]";
  return s;
}

std::string paperStatText(const PaperStat& p) { return fixed(p.mean, 2) + " ± " + fixed(p.std, 2); }

Json ratesJson(const ml::Rates& r) {
  return {{"candidates", r.candidates},
          {"valid", r.valid},
          {"penetration_free", r.penetrationFree},
          {"validity_rate", number(r.validity())},
          {"valid_over_penetration_free", number(r.validOverPenetrationFree())}};
}

Json meanStdJson(const ml::MeanStd& m) {
  return {{"mean", number(m.mean)}, {"std", number(m.std)}, {"variations", m.n}};
}
Json paperStatJson(const PaperStat& p) { return {{"mean", p.mean}, {"std", p.std}}; }

double average(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (const double x : v) {
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  }
  return n ? s / n : std::nan("");
}

// the model file's fingerprint for the report (a file the run has loaded already)
std::string sha256Of(const std::string& path) { return sha256Hex(readFile(path)); }

Json machineJson() {
  Json j;
  utsname u{};
  if (uname(&u) == 0) j["system"] = std::string(u.sysname) + " " + u.release + " " + u.machine;
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line)) {
    if (line.rfind("model name", 0) == 0) {
      j["cpu"] = line.substr(line.find(':') + 2);
      break;
    }
  }
  j["hardware_threads"] = std::thread::hardware_concurrency();
  return j;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// 0.01 -> "1 cm", 0.005 -> "5 mm"
std::string lengthText(double m) {
  std::ostringstream s;
  if (m >= 0.01)
    s << m * 100 << " cm";
  else
    s << m * 1000 << " mm";
  return s.str();
}

// ---- the report -------------------------------------------------------------------------------------

struct Inputs {
  std::vector<std::string> sceneFiles, modelFiles;
  std::string objectFile, command;
  std::string tolerances;  ///< the scenes' own contact and penetration tolerances, in words
  ml::ReproductionOptions options;
};

Json batchJson(const ml::BatchResult& b) {
  Json mins = Json::array(), medians = Json::array();
  for (const auto& c : b.candidates) {
    if (!c.robustnessComputed) continue;
    mins.push_back(number(c.minRobustness));
    medians.push_back(number(c.medianRobustness));
  }
  Json j = {
      {"candidates", b.candidates.size()},  {"valid", b.valid()},          {"penetration_free", b.penetrationFree()},
      {"sample_s", b.sampleSeconds},        {"settle_s", b.settleSeconds}, {"validity_s", b.validitySeconds},
      {"robustness_s", b.robustnessSeconds}};
  if (!mins.empty()) {
    j["min_robustness_N"] = mins;
    j["median_robustness_N"] = medians;
  }
  return j;
}

Json evaluationsJson(const ml::ReproductionRun& run, bool settled) {
  Json all = Json::array();
  for (std::size_t m = 0; m < run.evaluations.size(); ++m) {
    for (std::size_t s = 0; s < run.evaluations[m].size(); ++s) {
      Json e;
      e["model"] = run.scenes[m] + "-out";
      e["scene"] = run.scenes[s];
      Json vs = Json::array();
      for (const auto& v : run.evaluations[m][s]) {
        Json vj;
        vj["variation_seed"] = v.seeds.variation;
        vj["cloud_seed"] = v.seeds.clouds;
        vj["sampling_seed"] = v.seeds.guided;
        vj["field_s"] = v.fieldSeconds;
        vj["without_guidance"] = batchJson(v.unguided);
        vj["with_guidance"] = batchJson(v.guided);
        if (settled) {
          vj["without_guidance"]["settled"] = batchJson(v.unguidedSettled);
          vj["with_guidance"]["settled"] = batchJson(v.guidedSettled);
        }
        if (!v.plans.empty()) {
          Json plans = Json::array();
          for (const auto& p : v.plans) {
            Json pj = {{"seed", p.seed},
                       {"success", p.result.success},
                       {"pose", poseJson(p.result.X_WO)},
                       {"iterations", p.result.iterations},
                       {"time_s", p.result.samplingSeconds + p.result.validationSeconds}};
            if (p.result.success) {
              pj["min_robustness_N"] = number(p.minRobustness);
              pj["median_robustness_N"] = number(p.medianRobustness);
            }
            plans.push_back(pj);
          }
          vj["planner"] = plans;
        }
        vs.push_back(vj);
      }
      e["variations"] = vs;
      all.push_back(e);
    }
  }
  return all;
}

struct Report {
  std::string markdown;
  Json json;
};

// the report being written, section by section, and what every section of it reads
struct ReportWriter {
  const Inputs& in;
  const ml::ReproductionRun& run;
  const ml::ReproductionTables& t;
  const ml::EvaluationOptions& eo;
  std::ostringstream md;
  Json j;

  void writeSettings();
  void writeHeadline(const std::vector<std::string>& charts);
  void writeHowToRead();
  Json validityTable(int st, const char* title);
  void writeTable1();
  void writeToleranceSweep();
  Json robustnessTable(bool isMin);
  void writeTable4();
  void writeSeeds();
};

// a file under the working folder by its path from there: a report does not carry the machine's folders
std::string shownPath(const std::string& file) {
  std::error_code ec;
  const std::filesystem::path rel = std::filesystem::relative(file, std::filesystem::current_path(), ec);
  return !ec && !rel.empty() && *rel.begin() != ".." ? rel.string() : file;
}

// the run: revision, machine, settings (scenes, models with their SHA-256, sampling, guidance), the title
void ReportWriter::writeSettings() {
  j["format"] = "poise-reproduction";
  j["version"] = 1;
  j["poise"] = std::string(kVersion);
  j["revision"] = std::string(kGitRevision);
  j["generated"] = utcNow();
  j["machine"] = machineJson();
  j["seconds"] = run.seconds;
  j["command"] = in.command;
  Json settings;
  Json scenes = Json::array();
  for (std::size_t s = 0; s < run.scenes.size(); ++s)
    scenes.push_back({{"name", run.scenes[s]}, {"file", in.sceneFiles[s]}});
  settings["scenes"] = scenes;
  settings["object"] = in.objectFile;
  Json models = Json::array();
  for (std::size_t m = 0; m < run.scenes.size(); ++m) {
    models.push_back({{"name", run.scenes[m] + "-out"},
                      {"unseen_scene", run.scenes[m]},
                      {"file", shownPath(in.modelFiles[m])},
                      {"sha256", sha256Of(in.modelFiles[m])}});
  }
  settings["models"] = models;
  settings["variations"] = eo.variations;
  settings["count"] = eo.sampling.count;
  settings["seed"] = eo.seed;
  settings["sampler"] = samplerJson(eo.sampling);
  settings["settle"] = settleJson(*eo.settle);
  settings["planner_placements"] = eo.plannerPlacements;
  settings["timing_repetitions"] = in.options.timingRepetitions;
  settings["tolerances_m"] = eo.tolerances;
  settings["scene_tolerances"] = in.tolerances;
  settings["pyramid_sides"] = eo.clouds.pyramid.sides;
  settings["engine"] = eo.clouds.engine;
  settings["threads"] = eo.sampling.threads;
  j["settings"] = settings;

  md << "# Poise against the paper: Tables I–IV reproduced\n\n";
  md << "Generated by `" << in.command << "` at revision `" << kGitRevision << "` on " << utcNow() << " ("
     << j["machine"].value("cpu", std::string("unknown CPU")) << ", " << std::thread::hardware_concurrency()
     << " hardware threads) in " << fixed(run.seconds / 60.0, 1) << " min. Every number is also in `report.json`.\n\n";
}

// the headline (validity on the unseen scenes, guided and not) and the charts
void ReportWriter::writeHeadline(const std::vector<std::string>& charts) {
  double usGuided[2] = {0, 0}, usUnguided[2] = {0, 0};
  {
    ml::Rates g[2], u[2];
    for (const auto& row : t.validity) {
      for (int st = 0; st < 2; ++st) {
        g[st] += row.unseen[st][kGuided];
        u[st] += row.unseen[st][kUnguided];
      }
    }
    for (int st = 0; st < 2; ++st) {
      usGuided[st] = g[st].validity();
      usUnguided[st] = u[st].validity();
    }
  }
  md << "## Headline\n\n";
  md << "On the unseen scenes (US), with robustness guidance: **as sampled " << percent(usGuided[kAsSampled])
     << " % valid** (the paper: " << fixed(paper().validityAverage[1][1], 0) << " %); **settled along gravity "
     << percent(usGuided[kSettled]) << " %**. Without guidance: " << percent(usUnguided[kAsSampled])
     << " % as sampled (the paper: " << fixed(paper().validityAverage[0][1], 0) << " %), "
     << percent(usUnguided[kSettled]) << " % settled.\n\n";
  j["headline"] = {{"unseen_valid_guided_as_sampled", number(usGuided[kAsSampled])},
                   {"unseen_valid_guided_settled", number(usGuided[kSettled])},
                   {"unseen_valid_unguided_as_sampled", number(usUnguided[kAsSampled])},
                   {"unseen_valid_unguided_settled", number(usUnguided[kSettled])},
                   {"paper_unseen_valid_guided", paper().validityAverage[1][1] / 100},
                   {"paper_unseen_valid_unguided", paper().validityAverage[0][1] / 100}};
  for (const auto& c : charts) md << "![" << c << "](" << c << ")\n\n";
}

// the sampler's terms and steps beyond the paper, as the protocol paragraph names them ("" for none)
std::string beyondThePaper(const ml::GuidanceOptions& g) {
  std::string out;
  const auto add = [&out](bool on, const std::string& text) {
    if (on) out += "; beyond the paper, " + text;
  };
  const auto percent = [](double f) { return fixed(100 * f, 0) + " %"; };
  add(g.penetrationWeight > 0, "a penetration term of weight " + fixed(g.penetrationWeight, 0));
  add(g.lateralWeight > 0, "a lateral pull towards sturdier support of weight " + fixed(g.lateralWeight, 0) +
                               ", width " + fixed(g.lateralSigma, 2) + " m");
  add(g.contactStep > 0,
      "a contact step after each guided step moving the estimate " + percent(g.contactStep) +
          " of its gap towards the upward face below it, if within " + fixed(g.contactGate, 2) +
          " m (`--contact-step`): at the last step, whose estimate is the output, that is the vertical part of "
          "settling done by the sampler" +
          (g.levelStep > 0 ? "" : ", without levelling") +
          ", so the guided *as sampled* columns are not the paper's protocol");
  add(g.dropGate > 0,
      "the contact step lowering a candidate with no support within its gate onto the first upward "
      "face below it, if within " +
          fixed(g.dropGate, 2) + " m (`--drop-gate`)");
  add(g.levelStep > 0, "a level step after it turning the estimate " + percent(g.levelStep) +
                           " of the way to rest flat on the face below it, if tilted by at most " +
                           fixed(g.levelMaxDegrees, 0) + "° (`--level-step`), then onto it again");
  add(g.supportStep > 0, "a support step moving the estimate " + percent(g.supportStep) +
                             " of the way to put its centre of mass " + fixed(g.supportMargin, 2) +
                             " m inside the hull of its points resting on upward faces (`--support-step`), then "
                             "onto its support again");
  add(g.loadStep > 0, "a load step moving the estimate " + percent(g.loadStep) +
                          " of the way to put the centre of mass of what each body under it carries, with the "
                          "object, " +
                          fixed(g.loadMargin, 2) + " m inside that body's support (`--load-step`)");
  return out;
}

// how to read the tables: protocol, settings and definitions
void ReportWriter::writeHowToRead() {
  md << "## How to read\n\n"
        "Each cell is **Poise's value (the paper's value)**. Poise's models are its shipped leave-one-scene-out "
        "models: *X-O* never saw scene *X* in training. Each model samples "
     << eo.sampling.count << " placements of the cube in each of " << eo.variations
     << " seeded variations (rotation about gravity and a translation) of every scene; the variations are the "
        "same for every model and for the planner. **US** is the model's unseen scene, **ALL** all "
     << run.scenes.size()
     << " scenes pooled. *Valid* = |stable ∩ penetration-free| / |all|, *V/PF* = |stable ∩ "
        "penetration-free| / |penetration-free| (percent). *Guidance-free* is γ = 0, *rob.-guided* γ = "
     << eo.sampling.guidance << " every " << eo.sampling.guidanceEvery
     << (eo.sampling.guideCleanEstimate
             ? " steps counted back from the last, taken on the network's clean estimate (beyond the paper: "
               "`guide_on = estimate`"
             : " steps, taken on the sample (the paper's method")
     << (eo.sampling.guidanceIterations > 1
             ? ", " + std::to_string(eo.sampling.guidanceIterations) + " gradient steps each"
             : "")
     << (eo.sampling.eta != 1 ? "; sampler η = " + fixed(eo.sampling.eta, 2) : "")
     << beyondThePaper(eo.sampling.guidanceOptions)
     << "), both from the same starting noise. **As sampled** is the paper's protocol: the denoised pose "
        "is judged as it is. **Settled** is what `sample --settle` gives a user: each candidate moved along "
        "gravity (at most "
     << fixed(eo.settle->maxShift, 2) << " m) to rest on the surface below and levelled if tilted by at most "
     << fixed(eo.settle->maxTiltDegrees, 0) << "°, then judged the same way. Validity uses the scenes' tolerances ("
     << in.tolerances
     << "); the paper does not state its own, see *Validity against tolerance*.\n\n"
        "Tables II and III: for each variation of a scene, the median over its valid placements of each "
        "placement's minimum (II) or median (III) robustness of the scene after placing (the LP, "
     << eo.validity.robustnessPoints
     << " surface points of the movable bodies, the object included), then mean ± sample standard deviation over "
        "the variations; `[k/N]` marks a cell where only k of the N variations had a valid placement. Absolute "
        "robustness depends on the scenes' masses, which the paper does not give: compare the ratios "
        "(guided / guidance-free, guided / planner) as well as the values. Table IV: seconds per placement — for "
        "the planner (the scene's robustness field + its runs) / runs over each variation, for the guided model "
        "(the field + one batch of "
     << eo.sampling.count << " + validity + robustness after placing of the valid ones) / " << eo.sampling.count
     << " over the first " << in.options.timingRepetitions
     << " variations; per valid placement divides by the fraction that is valid. The paper's times are on an "
        "RTX A6000 GPU; Poise's on this CPU.\n\n";
}

// one Table I (validity and V/PF) for the as-sampled or the settled candidates
Json ReportWriter::validityTable(int st, const char* title) {
  md << "## Table I — validity and V/PF, " << title << " (percent)\n\n";
  md << "| model | free: Valid ALL | Valid US | V/PF ALL | V/PF US | guided: Valid ALL | Valid US | V/PF ALL | V/PF US "
        "|\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  std::vector<double> sums[2][4];
  Json rows = Json::array();
  for (const auto& row : t.validity) {
    const PaperRow* p = paperRow(row.model);
    md << "| " << modelLabel(row.model);
    Json rj;
    rj["model"] = row.model + "-out";
    for (int g = 0; g < 2; ++g) {
      const double v[4] = {row.all[st][g].validity(), row.unseen[st][g].validity(),
                           row.all[st][g].validOverPenetrationFree(), row.unseen[st][g].validOverPenetrationFree()};
      for (int k = 0; k < 4; ++k) {
        md << " | " << cell(percent(v[k]), p ? fixed(p->validity[g][k], 0) : "—");
        sums[g][k].push_back(v[k]);
      }
      rj[g == kGuided ? "with_guidance" : "without_guidance"] = {{"all", ratesJson(row.all[st][g])},
                                                                 {"unseen", ratesJson(row.unseen[st][g])}};
      if (p) {
        rj["paper"][g == kGuided ? "with_guidance" : "without_guidance"] = {{"valid_all", p->validity[g][0] / 100},
                                                                            {"valid_unseen", p->validity[g][1] / 100},
                                                                            {"vpf_all", p->validity[g][2] / 100},
                                                                            {"vpf_unseen", p->validity[g][3] / 100}};
      }
    }
    md << " |\n";
    rows.push_back(rj);
  }
  md << "| **Average**";
  Json avg;
  for (int g = 0; g < 2; ++g) {
    const char* keys[4] = {"valid_all", "valid_unseen", "vpf_all", "vpf_unseen"};
    for (int k = 0; k < 4; ++k) {
      const double a = average(sums[g][k]);
      md << " | " << cell(percent(a), fixed(paper().validityAverage[g][k], 0));
      avg[g == kGuided ? "with_guidance" : "without_guidance"][keys[k]] = number(a);
    }
  }
  md << " |\n\n";
  return Json{{"models", rows}, {"average_of_models", avg}};
}

// Table I, as sampled and settled
void ReportWriter::writeTable1() {
  Json table1;
  table1["as_sampled"] = validityTable(kAsSampled, "as sampled (the paper's protocol)");
  table1["settled"] = validityTable(kSettled, "settled");
  table1["paper_average"] = {
      {"without_guidance", std::vector<double>(paper().validityAverage[0], paper().validityAverage[0] + 4)},
      {"with_guidance", std::vector<double>(paper().validityAverage[1], paper().validityAverage[1] + 4)}};
  j["table_1"] = table1;
}

// the as-sampled validity against the contact/penetration tolerance
void ReportWriter::writeToleranceSweep() {
  md << "## Validity against tolerance (as sampled)\n\n"
        "The same as-sampled candidates judged with the contact and the penetration tolerance both set to the "
        "value of the row; the first row is Table I's, at the scenes' own tolerances. Percent valid, US, "
        "guidance-free / guided; ALL pooled over every model.\n\n";
  md << "| tolerance |";
  for (const auto& row : t.validity) md << " " << modelLabel(row.model) << " US free / guided |";
  md << " ALL free / guided |\n|---|";
  for (std::size_t m = 0; m <= t.validity.size(); ++m) md << "---|";
  md << "\n";
  Json sweep;
  sweep["tolerances_m"] = eo.tolerances;
  Json sweepModels = Json::array();
  for (const auto& row : t.validity) {
    Json mj;
    mj["model"] = row.model + "-out";
    for (int g = 0; g < 2; ++g) {
      Json a = Json::array(), u = Json::array();
      for (std::size_t k = 0; k < eo.tolerances.size(); ++k) {
        a.push_back(ratesJson(row.allAtTolerance[g][k]));
        u.push_back(ratesJson(row.unseenAtTolerance[g][k]));
      }
      mj[g == kGuided ? "with_guidance" : "without_guidance"] = {{"all", a}, {"unseen", u}};
    }
    sweepModels.push_back(mj);
  }
  sweep["models"] = sweepModels;
  j["tolerance_sweep"] = sweep;
  // one row: each model's US rates, then ALL pooled over the models
  const auto sweepRow = [&](const std::string& label, auto unseenRates, auto allRates) {
    md << "| " << label << " |";
    ml::Rates pooled[2];
    for (const auto& row : t.validity) {
      md << " " << percent(unseenRates(row, kUnguided).validity()) << " / "
         << percent(unseenRates(row, kGuided).validity()) << " |";
      for (int g = 0; g < 2; ++g) pooled[g] += allRates(row, g);
    }
    md << " " << percent(pooled[kUnguided].validity()) << " / " << percent(pooled[kGuided].validity()) << " |\n";
  };
  using Row = ml::ReproductionTables::Validity;
  sweepRow(
      "the scenes' (" + in.tolerances + ")", [](const Row& r, int g) { return r.unseen[kAsSampled][g]; },
      [](const Row& r, int g) { return r.all[kAsSampled][g]; });
  for (std::size_t k = 0; k < eo.tolerances.size(); ++k) {
    sweepRow(
        fixed(eo.tolerances[k] * 100, 1) + " cm", [k](const Row& r, int g) { return r.unseenAtTolerance[g][k]; },
        [k](const Row& r, int g) { return r.allAtTolerance[g][k]; });
  }
  md << "\n";
}

// Table II (isMin) or III: the minimum or median robustness after placing
Json ReportWriter::robustnessTable(bool isMin) {
  md << "## Table " << (isMin ? "II — minimum" : "III — median") << " scene robustness after placing (N)\n\n";
  md << "| scene | planner | no guid. as sampled | guided as sampled | no guid. settled | guided settled |\n";
  md << "|---|---|---|---|---|---|\n";
  std::vector<double> planner, model[2][2];
  Json rows = Json::array();
  for (const auto& r : t.robustness) {
    const PaperRow* p = paperRow(r.scene);
    const PaperStat* ps = p ? (isMin ? p->minR : p->medianR) : nullptr;
    const ml::MeanStd& pl = isMin ? r.plannerMin : r.plannerMedian;
    const auto& mo = isMin ? r.modelMin : r.modelMedian;
    md << "| " << capitalised(r.scene) << " | "
       << cell(meanStdText(pl, 2, eo.variations), ps ? paperStatText(ps[0]) : "—");
    for (int st = 0; st < 2; ++st) {
      for (int g = 0; g < 2; ++g) {
        md << " | " << cell(meanStdText(mo[st][g], 2, eo.variations), ps ? paperStatText(ps[1 + g]) : "—");
        model[st][g].push_back(mo[st][g].mean);
      }
    }
    md << " |\n";
    planner.push_back(pl.mean);
    Json rj = {{"scene", r.scene},
               {"planner", meanStdJson(pl)},
               {"planner_valid", r.plannerValid},
               {"planner_placements", r.plannerPlacements},
               {"as_sampled",
                {{"without_guidance", meanStdJson(mo[kAsSampled][kUnguided])},
                 {"with_guidance", meanStdJson(mo[kAsSampled][kGuided])}}},
               {"settled",
                {{"without_guidance", meanStdJson(mo[kSettled][kUnguided])},
                 {"with_guidance", meanStdJson(mo[kSettled][kGuided])}}}};
    if (ps) {
      rj["paper"] = {{"planner", paperStatJson(ps[0])},
                     {"without_guidance", paperStatJson(ps[1])},
                     {"with_guidance", paperStatJson(ps[2])}};
    }
    rows.push_back(rj);
  }
  const double* pa = isMin ? paper().minAverage : paper().medianAverage;
  const double plA = average(planner);
  double mA[2][2];
  for (int st = 0; st < 2; ++st) {
    for (int g = 0; g < 2; ++g) mA[st][g] = average(model[st][g]);
  }
  md << "| **Average** | " << cell(fixed(plA, 2), fixed(pa[0], 2));
  for (int st = 0; st < 2; ++st) {
    for (int g = 0; g < 2; ++g) md << " | " << cell(fixed(mA[st][g], 2), fixed(pa[1 + g], 2));
  }
  md << " |\n";
  md << "| guided / guidance-free | | | "
     << cell(fixed(mA[kAsSampled][kGuided] / mA[kAsSampled][kUnguided], 2), fixed(pa[2] / pa[1], 2)) << " | | "
     << cell(fixed(mA[kSettled][kGuided] / mA[kSettled][kUnguided], 2), fixed(pa[2] / pa[1], 2)) << " |\n";
  md << "| guided / planner | | | " << cell(fixed(mA[kAsSampled][kGuided] / plA, 2), fixed(pa[2] / pa[0], 2)) << " | | "
     << cell(fixed(mA[kSettled][kGuided] / plA, 2), fixed(pa[2] / pa[0], 2)) << " |\n\n";
  Json avg = {
      {"planner", number(plA)},
      {"as_sampled",
       {{"without_guidance", number(mA[kAsSampled][kUnguided])}, {"with_guidance", number(mA[kAsSampled][kGuided])}}},
      {"settled",
       {{"without_guidance", number(mA[kSettled][kUnguided])}, {"with_guidance", number(mA[kSettled][kGuided])}}},
      {"paper", {{"planner", pa[0]}, {"without_guidance", pa[1]}, {"with_guidance", pa[2]}}}};
  return Json{{"scenes", rows}, {"average", avg}};
}

// Table IV: time per placement, and where the guided model's time goes
void ReportWriter::writeTable4() {
  md << "## Table IV — time per placement (s)\n\n";
  md << "| scene | planner | guided as sampled | guided settled | planner per valid | guided as sampled per valid | "
        "guided settled per valid |\n";
  md << "|---|---|---|---|---|---|---|\n";
  Json rows4 = Json::array();
  std::vector<double> plT, moT[2];
  for (const auto& r : t.timing) {
    const PaperRow* p = paperRow(r.scene);
    const auto stat = [&](const ml::MeanStd& m) {
      return m.n ? fixed(m.mean, 3) + " ± " + fixed(m.std, 3) : std::string("—");
    };
    md << "| " << capitalised(r.scene) << " | " << cell(stat(r.planner), p ? paperStatText(p->time[0]) : "—") << " | "
       << cell(stat(r.model[kAsSampled]), p ? paperStatText(p->time[1]) : "—") << " | "
       << cell(stat(r.model[kSettled]), p ? paperStatText(p->time[1]) : "—") << " | "
       << fixed(r.planner.mean / r.plannerValidFraction, 3) << " | "
       << fixed(r.model[kAsSampled].mean / r.modelValidFraction[kAsSampled], 3) << " | "
       << fixed(r.model[kSettled].mean / r.modelValidFraction[kSettled], 3) << " |\n";
    plT.push_back(r.planner.mean);
    for (int st = 0; st < 2; ++st) moT[st].push_back(r.model[st].mean);
    Json rj = {{"scene", r.scene},
               {"planner",
                {{"per_placement_s", meanStdJson(r.planner)},
                 {"valid_fraction", number(r.plannerValidFraction)},
                 {"per_valid_placement_s", number(r.planner.mean / r.plannerValidFraction)}}},
               {"repetitions", r.repetitions},
               {"components_per_placement_s",
                {{"robustness_field", r.field},
                 {"inference", r.inference},
                 {"settling", r.settling},
                 {"validity_as_sampled", r.validity[kAsSampled]},
                 {"validity_settled", r.validity[kSettled]},
                 {"robustness_after_placing_as_sampled", r.robustness[kAsSampled]},
                 {"robustness_after_placing_settled", r.robustness[kSettled]}}}};
    for (int st = 0; st < 2; ++st) {
      rj[st == kSettled ? "guided_settled" : "guided_as_sampled"] = {
          {"per_placement_s", meanStdJson(r.model[st])},
          {"valid_fraction", number(r.modelValidFraction[st])},
          {"per_valid_placement_s", number(r.model[st].mean / r.modelValidFraction[st])}};
    }
    if (p) rj["paper"] = {{"planner", paperStatJson(p->time[0])}, {"guided", paperStatJson(p->time[1])}};
    rows4.push_back(rj);
  }
  md << "| **Average** | " << cell(fixed(average(plT), 3), fixed(paper().timeAverage[0], 2)) << " | "
     << cell(fixed(average(moT[kAsSampled]), 3), fixed(paper().timeAverage[1], 2)) << " | "
     << cell(fixed(average(moT[kSettled]), 3), fixed(paper().timeAverage[1], 2)) << " | | | |\n\n";
  md << "Where the guided model's time goes (s per placement, mean over the scenes): ";
  {
    std::vector<double> f, i, s, v, rb;
    for (const auto& r : t.timing) {
      f.push_back(r.field);
      i.push_back(r.inference);
      s.push_back(r.settling);
      v.push_back(r.validity[kAsSampled]);
      rb.push_back(r.robustness[kAsSampled]);
    }
    md << "robustness field " << fixed(average(f), 3) << ", inference " << fixed(average(i), 3) << ", validity "
       << fixed(average(v), 4) << ", robustness after placing " << fixed(average(rb), 3) << " (settling adds "
       << fixed(average(s), 4) << ").\n\n";
  }
  j["table_4"] = {{"scenes", rows4},
                  {"average",
                   {{"planner", number(average(plT))},
                    {"guided_as_sampled", number(average(moT[kAsSampled]))},
                    {"guided_settled", number(average(moT[kSettled]))},
                    {"paper", {{"planner", paper().timeAverage[0]}, {"guided", paper().timeAverage[1]}}}}}};
}

// the seeds and the models' files
void ReportWriter::writeSeeds() {
  md << "## Settings and seeds\n\n";
  md << "Seed " << eo.seed
     << ": variation v of every scene is drawn from splitmix64(seed + v); the training "
        "data were made with the planner on the nominal scenes (dataset seed 0, no variations) and the training "
        "augmentations come from the training seed, so none of these variations was seen in training. "
     << eo.sampling.steps << " denoising steps, guidance kernel d_max = " << eo.sampling.guidanceOptions.dMax
     << " m, robustness cap " << eo.sampling.guidanceOptions.robustnessCap << " N, friction pyramid of "
     << eo.clouds.pyramid.sides << " sides, engine `" << eo.clouds.engine << "`, " << eo.sampling.threads
     << " threads, " << eo.plannerPlacements << " planner placements per variation (the robust variant, at most "
     << eo.clouds.maxIterations << " poses each).\n\n";
  md << "| model | file | SHA-256 |\n|---|---|---|\n";
  for (const auto& m : j["settings"]["models"]) {
    md << "| " << m["name"].get<std::string>() << " | `" << m["file"].get<std::string>() << "` | `"
       << m["sha256"].get<std::string>().substr(0, 16) << "…` |\n";
  }
  md << "\n";
}

Report buildReport(const Inputs& in, const ml::ReproductionRun& run, const ml::ReproductionTables& t,
                   const std::vector<std::string>& charts) {
  ReportWriter c{in, run, t, in.options.evaluation, {}, {}};
  c.writeSettings();
  c.writeHeadline(charts);
  c.writeHowToRead();
  c.writeTable1();
  c.writeToleranceSweep();
  c.j["table_2"] = c.robustnessTable(true);
  c.j["table_3"] = c.robustnessTable(false);
  c.writeTable4();
  c.writeSeeds();
  c.j["evaluations"] = evaluationsJson(run, true);
  return {c.md.str(), c.j};
}

// the charts a person would rather look at than read; returns their file names
std::vector<std::string> writeCharts(const std::string& dir, const ml::ReproductionRun& run,
                                     const ml::ReproductionTables& t, const ml::EvaluationOptions& eo) {
  std::vector<std::string> files;
  {
    charts::BarChart c;
    c.title = "Validity on the unseen scene (percent): Poise as sampled and settled, and the paper";
    c.axisTitle = "valid (%)";
    for (const auto& row : t.validity) c.categories.push_back(modelLabel(row.model));
    c.series = {{"paper, guidance-free", {}, "#c7c7c7"},
                {"paper, guided", {}, "#6f6f6f"},
                {"Poise as sampled, guidance-free", {}, "#fdbf6f"},
                {"Poise as sampled, guided", {}, "#e6750a"},
                {"Poise settled, guidance-free", {}, "#a6cee3"},
                {"Poise settled, guided", {}, "#1f5fa8"}};
    for (const auto& row : t.validity) {
      const PaperRow* p = paperRow(row.model);
      c.series[0].values.push_back(p ? p->validity[0][1] : std::nan(""));
      c.series[1].values.push_back(p ? p->validity[1][1] : std::nan(""));
      for (int st = 0; st < 2; ++st) {
        for (int g = 0; g < 2; ++g)
          c.series[2 + 2 * st + g].values.push_back(std::round(100 * row.unseen[st][g].validity()));
      }
    }
    c.axisMax = 100;
    charts::renderPng(c, dir + "/validity.png");
    files.push_back("validity.png");
  }
  if (!eo.tolerances.empty()) {
    charts::LineChart c;
    c.title = "As-sampled validity on the unseen scene against the contact = penetration tolerance";
    c.xTitle = "tolerance (cm)";
    c.yTitle = "valid (%)";
    c.xMin = 0;
    c.xMax = 100 * *std::max_element(eo.tolerances.begin(), eo.tolerances.end());
    c.yMax = 100;
    const char* palette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
    for (std::size_t m = 0; m < t.validity.size(); ++m) {
      const auto& row = t.validity[m];
      for (int g = 1; g >= 0; --g) {
        charts::LineChart::Series s;
        s.name = modelLabel(row.model) + (g == kGuided ? " guided" : " guidance-free");
        s.dashed = g == kUnguided;
        s.color = palette[m % 8];
        for (std::size_t k = 0; k < eo.tolerances.size(); ++k) {
          s.x.push_back(100 * eo.tolerances[k]);
          s.y.push_back(100 * row.unseenAtTolerance[g][k].validity());
        }
        c.series.push_back(s);
      }
    }
    charts::renderPng(c, dir + "/tolerance.png");
    files.push_back("tolerance.png");
  }
  {
    charts::BoxChart c;
    c.title = "Minimum scene robustness after placing, every valid placement on the unseen scene (N)";
    c.axisTitle = "min robustness after placing (N)";
    for (const auto& r : t.robustness) c.categories.push_back(capitalised(r.scene));
    c.series = {{"planner", {}, "#2ca02c"},
                {"as sampled, guidance-free", {}, "#fdbf6f"},
                {"as sampled, guided", {}, "#e6750a"},
                {"settled, guidance-free", {}, "#a6cee3"},
                {"settled, guided", {}, "#1f5fa8"}};
    for (const auto& r : t.robustness) {
      c.series[0].values.push_back(r.plannerMinAll);
      for (int st = 0; st < 2; ++st) {
        for (int g = 0; g < 2; ++g) c.series[1 + 2 * st + g].values.push_back(r.modelMinAll[st][g]);
      }
    }
    charts::renderPng(c, dir + "/robustness.png");
    files.push_back("robustness.png");
  }
  (void)run;
  return files;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// `reproduce`'s declaration: its usage, summary and options (--help, the manual, completion)
CommandLine reproduceCommandLine() {
  return CommandLine(
      "reproduce [--models models/] [--scenes a.json,b.json,...] [--variations 10] [--count 10] [--seed 2025]\n"
      "       --out report/",
      "Runs the paper's evaluation protocol and writes its four tables beside the paper's numbers:\n"
      "every leave-one-scene-out model (<models>/<scene>-out.pt, one per scene) samples --count placements\n"
      "of the object in each of --variations seeded variations of every scene, with robustness guidance and\n"
      "without (the paper's sampler unless --preset poise or --set say otherwise); Table I: validity and\n"
      "valid over penetration-free on all scenes (ALL) and the unseen one (US);\n"
      "Tables II/III: minimum and median robustness of the unseen scene after placing, for the expert planner\n"
      "(--count placements per variation) and the model; Table IV: time per placement. Every table as sampled\n"
      "(the paper's protocol) and settled along gravity (`sample --settle`), and the as-sampled validity at a\n"
      "sweep of contact/penetration tolerances. Writes report.md, report.json (every number, the settings,\n"
      "the models' SHA-256, the revision) and PNG charts into --out.",
      withPyramid(
          joined({{{"models", "DIR", "folder with <scene>-out.pt for every scene", "the shipped models"},
                   {"scenes", "LIST", "comma-separated scene files, one leave-one-out model each",
                    "cantilever,table,shelf,balance"},
                   {"object", "FILE", "object file (\"format\": \"poise-object\") or a shipped object's name", "cube"},
                   {"variations", "N", "seeded variations of each scene", "10"},
                   {"count", "K", "placements per variation (model batch and planner runs)", "10"}},
                  samplerRows("paper"),
                  settleRows(),
                  {{"tolerances", "LIST", "contact = penetration tolerances of the sweep (m)",
                    "0.005,0.01,0.02,0.03,0.04,0.05"},
                   {"timing-repetitions", "N", "Table IV: guided batches timed per unseen scene", "5"},
                   {"no-charts", "", "write report.md and report.json only", ""},
                   {"seed", "S", "seed of the variations, the sampling and the planner", "2025"},
                   {"threads", "T", "CPU threads", "2"},
                   {"device", "cpu|cuda", "where the network runs", "cpu"},
                   {"out", "DIR", "report folder (created; its files are written atomically)", ""}}})),
      0, 0, samplerEpilogue("paper"));
}

// --tolerances: the contact = penetration tolerances of the sweep
std::vector<double> toleranceList(const std::string& list) {
  std::vector<double> out;
  for (const auto& t : splitList(list)) {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (*end != '\0' || !(v > 0 && v <= 1)) {
      throw UsageError("--tolerances: expected comma-separated lengths in (0, 1] m, got \"" + t + "\"");
    }
    out.push_back(v);
  }
  return out;
}

// the scenes, uniquely named; `tolerances` says which contact and penetration tolerances they share
std::vector<SceneSpec> loadReportScenes(const std::vector<std::string>& files, std::string& tolerances) {
  std::vector<SceneSpec> scenes;
  for (const auto& f : files) {
    scenes.push_back(requireKind(f, "poise-scene").scene);
    for (std::size_t s = 0; s + 1 < scenes.size(); ++s) {
      if (scenes[s].name == scenes.back().name)
        throw UsageError("--scenes: two scenes are named \"" + scenes[s].name + "\"");
    }
  }
  tolerances = "contact " + lengthText(scenes.front().settings.contactTolerance) + ", penetration " +
               lengthText(scenes.front().settings.penetrationTolerance);
  for (const auto& s : scenes) {
    if (s.settings.contactTolerance != scenes.front().settings.contactTolerance ||
        s.settings.penetrationTolerance != scenes.front().settings.penetrationTolerance) {
      tolerances = "each scene's own";
    }
  }
  return scenes;
}

// each scene's leave-one-out model, <modelDir>/<scene>-out.pt, checked to have left that scene out
std::vector<ml::DiffusionModel> loadLeaveOneOutModels(const CommandLine& cl, const std::vector<SceneSpec>& scenes,
                                                      const std::string& modelDir, int steps,
                                                      std::vector<std::string>& files) {
  std::vector<ml::DiffusionModel> models;
  for (const auto& s : scenes) {
    const std::string file = (std::filesystem::path(modelDir) / (s.name + "-out.pt")).string();
    if (!std::filesystem::exists(file)) {
      throw UsageError("--models: " + file +
                       " does not exist; the folder needs one leave-one-out model per scene, "
                       "named <scene>-out.pt (train it with `poise --no-gui train --exclude-scene " +
                       s.name + "`)");
    }
    models.push_back(ml::DiffusionModel::load(file));
    applyDevice(models.back(), cl);
    requireSteps(models.back(), steps, file);
    if (models.back().metadata().excludedScene != s.name) {
      throw UsageError(file + ": this model was trained with \"" + models.back().metadata().excludedScene +
                       "\" left out, not \"" + s.name + "\"; a leave-one-out report needs the model that never saw " +
                       s.name);
    }
    files.push_back(file);
  }
  return models;
}

}  // namespace

int reproduce(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl = reproduceCommandLine();
  if (cl.helpPrinted(args, out)) return kSuccess;
  Inputs in;
  const std::string outDir = cl.output("out");
  in.sceneFiles = splitList(cl.valueOr("scenes", "cantilever,table,shelf,balance"));
  if (in.sceneFiles.empty()) throw UsageError("--scenes: expected at least one scene file");
  in.objectFile = cl.valueOr("object", "cube");
  const std::string data = dataDirectory();
  const std::string modelDir = cl.valueOr("models", data.empty() ? "models" : data + "/models");
  ml::EvaluationOptions& eo = in.options.evaluation;
  eo.variations = static_cast<int>(cl.integer("variations", 10, 1, 100000));
  eo.seed = cl.seed("seed", 2025);
  // the paper's protocol by default; --preset poise for Poise's sampler
  eo.sampling = batchOptions(cl, "paper");
  eo.clouds.pyramid = pyramidFrom(cl);
  eo.clouds.engine = cl.valueOr("engine", "lp");
  eo.settle = settleValues(cl);
  eo.plannerPlacements = eo.sampling.count;
  eo.tolerances = toleranceList(cl.valueOr("tolerances", "0.005,0.01,0.02,0.03,0.04,0.05"));
  in.options.timingRepetitions = static_cast<int>(cl.integer("timing-repetitions", 5, 0, 100000));
  const bool withCharts = !cl.flag("no-charts");
  std::ostringstream command;
  command << "poise --no-gui reproduce";
  for (const auto& a : args) command << " " << a;
  in.command = command.str();

  // load everything before any work: a wrong file fails at once
  const std::vector<SceneSpec> scenes = loadReportScenes(in.sceneFiles, in.tolerances);
  const Document object = requireKind(in.objectFile, "poise-object");
  const ObjectSpec objectSpec{object.scene.bodies.front(), object.scene.baseDirectory};
  const std::vector<ml::DiffusionModel> models =
      loadLeaveOneOutModels(cl, scenes, modelDir, eo.sampling.steps, in.modelFiles);
  eo.validity.pyramid = eo.clouds.pyramid;
  eo.validity.engine = eo.clouds.engine;
  eo.validity.threads = eo.sampling.threads;

  std::vector<const ml::DiffusionModel*> modelPointers;
  for (const auto& m : models) modelPointers.push_back(&m);
  err << "reproduce: " << models.size() << " models × " << scenes.size() << " scenes × " << eo.variations
      << " variations × " << eo.sampling.count << " placements, with and without guidance, and the planner\n";
  TerminalProgress progress(err);
  ml::ReproductionRun run;
  try {
    run = ml::runReproduction(scenes, objectSpec, modelPointers, in.options, progress);
  } catch (const Cancelled&) {
    progress.finish();
    err << "reproduce: stopped; nothing was written\n";
    return kTaskFailed;
  }
  progress.finish();
  const ml::ReproductionTables tables = ml::tabulate(run, in.options);
  std::filesystem::create_directories(outDir);
  for (const char* file : {"/report.json", "/report.md"}) checkWritable(outDir + file);  // both or neither
  const std::vector<std::string> chartFiles =
      withCharts ? writeCharts(outDir, run, tables, eo) : std::vector<std::string>{};
  const Report report = buildReport(in, run, tables, chartFiles);
  writeFileAtomically(outDir + "/report.json", report.json.dump(1) + "\n");
  writeFileAtomically(outDir + "/report.md", report.markdown);
  out << report.json["headline"].dump(2) << "\n";
  err << "reproduce: done in " << fixed(run.seconds, 0) << " s; wrote " << outDir << "/report.md, report.json"
      << (chartFiles.empty() ? "" : " and " + std::to_string(chartFiles.size()) + " charts") << "\n";
  return kSuccess;
}

}  // namespace poise::cli
