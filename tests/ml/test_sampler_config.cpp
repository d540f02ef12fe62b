// SamplerConfig: the presets against the values they replaced, the rules and their messages, and every
// field on every surface — the CLI's help, serve's protocol document, the JSON every report writes, the
// model document — from the one declaration (the workbench's form: test_denoising_panel).
#include <QtTest>
#include <fstream>
#include <sstream>

#include "cli/cli.h"
#include "cli/ml_options.h"
#include "poise/ml/sampler_config.h"

using namespace poise;

namespace {

std::string fileText(const std::string& relative) {
  std::ifstream in(std::string(POISE_SOURCE_DIR) + "/" + relative);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string helpOf(const std::string& command) {
  std::ostringstream out, err;
  if (cli::run({command, "--help"}, out, err) != 0) qFatal("%s --help failed: %s", command.c_str(), err.str().c_str());
  return out.str();
}

QString thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}

}  // namespace

class TestSamplerConfig : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  // the paper preset: the sampler's and the loss's own defaults, the paper's Section IV values
  void thePaperPresetIsThePapersMethod() {
    const ml::SamplerConfig p = ml::SamplerConfig::preset("paper");
    QCOMPARE(p.presetName, std::string("paper"));
    QCOMPARE(p.steps, 50);
    QCOMPARE(p.eta, 1.0);
    QCOMPARE(p.guidance, 0.1);
    QCOMPARE(p.guidanceEvery, 2);
    QVERIFY(!p.guideCleanEstimate);
    QCOMPARE(p.guidanceIterations, 1);
    QVERIFY(!p.corrections());
    // every loss option as GuidanceLoss's own default
    const ml::GuidanceOptions g, &q = p.guidanceOptions;
    QCOMPARE(q.dMax, g.dMax);
    QCOMPARE(q.robustnessCap, g.robustnessCap);
    QCOMPARE(q.k, g.k);
    QCOMPARE(q.fullSum, g.fullSum);
    for (const auto& [a, b] :
         {std::pair{q.penetrationWeight, g.penetrationWeight}, std::pair{q.lateralWeight, g.lateralWeight},
          std::pair{q.lateralSigma, g.lateralSigma}, std::pair{q.lateralGate, g.lateralGate},
          std::pair{q.contactStep, g.contactStep}, std::pair{q.contactTarget, g.contactTarget},
          std::pair{q.contactGate, g.contactGate}, std::pair{q.dropGate, g.dropGate},
          std::pair{q.levelStep, g.levelStep}, std::pair{q.levelMaxDegrees, g.levelMaxDegrees},
          std::pair{q.supportStep, g.supportStep}, std::pair{q.supportBand, g.supportBand},
          std::pair{q.supportMargin, g.supportMargin}, std::pair{q.supportGate, g.supportGate},
          std::pair{q.loadStep, g.loadStep}, std::pair{q.loadMargin, g.loadMargin}}) {
      QCOMPARE(a, b);
    }
    QVERIFY(p.changedFromPreset().empty());
    p.validate();
  }

  // the poise preset: the sampler's steps as the reproduction report of them used them (γ 0.03 on the
  // estimate, penetration 10, lateral 30 / 0.5 m, contact 1 with gate 0.2 m and drop 3 m, level, support, load 1)
  void thePoisePresetIsTheDefault() {
    const ml::SamplerConfig c, p = ml::SamplerConfig::preset("poise");
    QCOMPARE(c.presetName, std::string("poise"));
    QCOMPARE(c.guidance, 0.03);
    QVERIFY(c.guideCleanEstimate);
    const ml::GuidanceOptions& g = c.guidanceOptions;
    QCOMPARE(g.penetrationWeight, 10.0);
    QCOMPARE(g.lateralWeight, 30.0);
    QCOMPARE(g.lateralSigma, 0.5);
    QCOMPARE(g.contactStep, 1.0);
    QCOMPARE(g.contactGate, 0.2);
    QCOMPARE(g.dropGate, 3.0);
    QCOMPARE(g.levelStep, 1.0);
    QCOMPARE(g.supportStep, 1.0);
    QCOMPARE(g.loadStep, 1.0);
    QCOMPARE(g.dMax, 0.05);
    QCOMPARE(g.lateralGate, 0.1);
    for (const auto& f : ml::samplerFields()) QCOMPARE(c.value(f.key), p.value(f.key));
    QVERIFY(c.corrections());
    c.validate();
    // the A/B's variables: corrections off keeps γ; the network alone drops both
    const ml::SamplerConfig off = c.withoutCorrections(), alone = c.unguided();
    QVERIFY(!off.corrections() && off.guidance == 0.03 && off.guidanceOptions.dropGate == 0);
    QCOMPARE(off.guidanceOptions.penetrationWeight, 10.0);
    QVERIFY(!alone.corrections() && alone.guidance == 0);
    off.validate();
    QCOMPARE(off.changedFromPreset(),
             (std::vector<std::string>{"contact_step", "drop_gate", "level_step", "support_step", "load_step"}));
    QCOMPARE(ml::SamplerConfig::presetNames(), (std::vector<std::string>{"poise", "paper"}));
  }

  void settingsAreReadAndWrittenAsText() {
    ml::SamplerConfig c;
    c.set("guide_on", "sample");
    QVERIFY(!c.guideCleanEstimate);
    QCOMPARE(c.text("guide_on"), std::string("sample"));
    c.set("full_sum", "true");
    QVERIFY(c.guidanceOptions.fullSum);
    c.set("d_max", "0.025");
    QCOMPARE(c.guidanceOptions.dMax, 0.025);
    QCOMPARE(c.text("d_max"), std::string("0.025"));
    QCOMPARE(c.text("steps"), std::string("50"));
    QCOMPARE(c.text("guidance"), std::string("0.03"));
    c.set("guidance_k", "32");
    QCOMPARE(c.guidanceOptions.k, 32);
    QCOMPARE(thrown([&] { c.set("guidance_k", "3.5"); }), QString("guidance_k = 3.5: expected a whole number"));
    QCOMPARE(thrown([&] { c.set("steps", "0"); }), QString("steps = 0: expected a value in [1, 100000]"));
    QCOMPARE(thrown([&] { c.set("lateral_sigma", "2e3"); }),
             QString("lateral_sigma = 2e3: expected a value in [1e-06, 1000] m"));
    QCOMPARE(thrown([&] { c.set("eta", "nan"); }), QString("eta = nan: expected a number"));
    QCOMPARE(thrown([&] { c.set("eta", ""); }), QString("eta = : expected a number"));
    QCOMPARE(thrown([&] { c.set("full_sum", "1"); }), QString("full_sum = 1: expected true or false"));
    QCOMPARE(thrown([&] { c.set("lateral", "1"); }),
             QString("\"lateral\": no such sampler setting; did you mean \"lateral_weight\"? (every setting: poise "
                     "--no-gui sample --help)"));
    QCOMPARE(
        thrown([&] { c.set("zzzzzzzzzzzzzzzzzzzzzzzz", "1"); }),
        QString("\"zzzzzzzzzzzzzzzzzzzzzzzz\": no such sampler setting (every setting: poise --no-gui sample --help)"));
    QCOMPARE(ml::nearestSamplerKey("suport_step"), std::string("support_step"));
    QCOMPARE(ml::nearestSamplerKey("gamma"), std::string());
    QCOMPARE(
        thrown([] { (void)ml::SamplerConfig::preset("best"); }),
        QString("preset \"best\": unknown; the presets are \"poise\" (the default, the best measured) and \"paper\" "
                "(the paper's method)"));
  }

  void theRulesNameTheField() {
    ml::SamplerConfig c;
    c.guideCleanEstimate = false;
    QCOMPARE(thrown([&] { c.validate(); }),
             QString("contact_step = 1: the corrections move the network's clean estimate; "
                     "set guide_on = estimate (or contact_step = 0)"));
    c = c.withoutCorrections();
    c.guidanceIterations = 2;
    QCOMPARE(thrown([&] { c.validate(); }),
             QString("guidance_iterations = 2: the paper's step on the sample is one step; "
                     "set guide_on = estimate (or guidance_iterations = 1)"));
    c = ml::SamplerConfig{};
    c.guidanceOptions.contactStep = 0;
    QCOMPARE(thrown([&] { c.validate(); }),
             QString("drop_gate = 3: the drop is part of the contact step; set contact_step "
                     "above 0 (or drop_gate = 0)"));
    c = ml::SamplerConfig{};
    c.guidance = -1;  // set() refuses it; a struct written by hand is checked too
    QCOMPARE(thrown([&] { c.validate(); }), QString("guidance = -1: expected a value in [0, 1000000]"));
  }

  // adding a field cannot skip a surface: each is read from the declaration or checked against it here
  void everyFieldIsOnEverySurface() {
    const std::string sample = helpOf("sample"), evaluate = helpOf("evaluate"), reproduce = helpOf("reproduce");
    const std::string serve = fileText("docs/serve-protocol.md"), model = fileText("docs/model.md");
    const cli::Json json = cli::samplerJson(ml::SamplerConfig{});
    QCOMPARE(json.size(), ml::samplerFields().size() + 2);  // preset, changed
    QCOMPARE(ml::samplerFields().size(), std::size_t(26));
    // docs/model.md's table is the declaration's
    const std::string table = cli::samplerMarkdown();
    if (model.find(table) == std::string::npos) qInfo("the table docs/model.md should hold:\n%s", table.c_str());
    QVERIFY2(model.find(table) != std::string::npos,
             "docs/model.md's table of sampler settings differs from the declaration: replace it with the one above");
    for (const ml::SamplerField& f : ml::samplerFields()) {
      const std::string row = "    " + f.key + " ";
      QVERIFY2(sample.find(row) != std::string::npos, f.key.c_str());
      QVERIFY2(evaluate.find(row) != std::string::npos, f.key.c_str());
      QVERIFY2(reproduce.find(row) != std::string::npos, f.key.c_str());
      QVERIFY2(serve.find("`" + f.key + "`") != std::string::npos, ("docs/serve-protocol.md lacks " + f.key).c_str());
      QVERIFY2(model.find("| `" + f.key + "` |") != std::string::npos,
               ("docs/model.md's table lacks " + f.key).c_str());
      QVERIFY2(json.contains(f.key), f.key.c_str());
      // the JSON reads back to the same value
      ml::SamplerConfig back = cli::samplerFromJson(json, ml::SamplerConfig::preset("paper"), "");
      QCOMPARE(back.value(f.key), ml::SamplerConfig{}.value(f.key));
    }
  }
};

QTEST_GUILESS_MAIN(TestSamplerConfig)

#include "test_sampler_config.moc"
