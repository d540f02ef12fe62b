// reproduce through the real binary, tiny (1 variation × 2 placements on Table and Cantilever with the
// shipped leave-one-out models): the report's files and tables, and its numbers against `evaluate`,
// `scene vary` + `plan` and `validate` run by hand with the seeds the report records.
#include <QCryptographicHash>
#include <QDir>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <csignal>

#include "cli/cli_runner.h"

using namespace poise::test;

namespace {

QJsonObject jsonFile(const QString& path) { return QJsonDocument::fromJson(fileBytes(path)).object(); }

const QStringList kTiny = {"--scenes",
                           "scenes/table.json,scenes/cantilever.json",
                           "--variations",
                           "1",
                           "--count",
                           "2",
                           "--timing-repetitions",
                           "1",
                           "--tolerances",
                           "0.01,0.03",
                           "--threads",
                           "1"};

// the upper median, as evaluate reports it
double upperMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

class TestCliReproduce : public QObject {
  Q_OBJECT
  QTemporaryDir dir_;
  QString report_;
  QJsonObject json_;

  QString path(const QString& name) const { return dir_.filePath(name); }

  // the report's raw record of `model` on `scene`
  QJsonObject evaluation(const QString& model, const QString& scene) const {
    for (const auto& e : json_["evaluations"].toArray()) {
      const QJsonObject o = e.toObject();
      if (o["model"].toString() == model && o["scene"].toString() == scene) return o;
    }
    return {};
  }

  // the table-I entry of a model
  QJsonObject tableOne(const QString& which, const QString& model) const {
    for (const auto& m : json_["table_1"].toObject()[which].toObject()["models"].toArray()) {
      if (m.toObject()["model"].toString() == model) return m.toObject();
    }
    return {};
  }

 private Q_SLOTS:
  void initTestCase() {
    report_ = path("report");
    const Run r = runPoise(QStringList{"reproduce"} + kTiny + QStringList{"--out", report_});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains("reproduce: 2 models × 2 scenes × 1 variations × 2 placements"), qPrintable(r.err));
    json_ = jsonFile(report_ + "/report.json");
    QVERIFY(!json_.isEmpty());
  }

  void writesTheReportAndItsCharts() {
    for (const char* png : {"validity.png", "tolerance.png", "robustness.png"}) {
      const QByteArray bytes = fileBytes(report_ + "/" + png);
      QVERIFY2(bytes.startsWith("\x89PNG\r\n"), png);
      QVERIFY2(bytes.size() > 5000, png);  // a drawn chart, not an empty canvas
    }
    QCOMPARE(QDir(report_).entryList(QDir::Files).size(), 5);  // no temporary file left behind
    const QString md = QString::fromUtf8(fileBytes(report_ + "/report.md"));
    for (const char* heading :
         {"## Headline", "## How to read",
          "## Table I — validity and V/PF, as sampled (the paper's protocol) (percent)",
          "## Table I — validity and V/PF, settled (percent)", "## Validity against tolerance (as sampled)",
          "## Table II — minimum scene robustness after placing (N)",
          "## Table III — median scene robustness after placing (N)", "## Table IV — time per placement (s)",
          "## Settings and seeds", "![validity.png](validity.png)"}) {
      QVERIFY2(md.contains(QString::fromUtf8(heading)), heading);
    }
    // the paper's values beside Poise's: T-O guidance-free Valid US is 34, C-O guided V/PF US 94
    QVERIFY(md.contains(QRegularExpression("\\| T-O \\| \\d+ \\(66\\) \\| \\d+ \\(34\\) \\|")));
    QVERIFY(md.contains(QRegularExpression("\\| C-O \\|.* \\| [\\d—]+ \\(94\\) \\|")));
    QVERIFY(md.contains(QString::fromUtf8("| Table | ")));
    QVERIFY(md.contains("(1.60 ± 0.68)"));  // Table II, the planner on Table
    QVERIFY(md.contains("(5.96 ± 0.71)"));  // Table III
    QVERIFY(md.contains("(0.26 ± 0.17)"));  // Table IV
    QVERIFY(md.contains("| 3.0 cm |"));
    QVERIFY(md.contains(QString("revision `%1").arg(json_["revision"].toString())));
  }

  void recordsTheSettingsAndTheModelsHashes() {
    QCOMPARE(json_["format"].toString(), QString("poise-reproduction"));
    const QJsonObject s = json_["settings"].toObject();
    QCOMPARE(s["variations"].toInt(), 1);
    QCOMPARE(s["count"].toInt(), 2);
    QCOMPARE(s["seed"].toInteger(), 2025);
    // the paper's protocol by default: its preset, untouched
    const QJsonObject sampler = s["sampler"].toObject();
    QCOMPARE(sampler["preset"].toString(), QString("paper"));
    QCOMPARE(sampler["changed"].toArray(), QJsonArray());
    QCOMPARE(sampler["guidance"].toDouble(), 0.1);
    QCOMPARE(sampler["guidance_every"].toInt(), 2);
    QCOMPARE(sampler["guide_on"].toString(), QString("sample"));
    QCOMPARE(sampler["eta"].toDouble(), 1.0);
    QCOMPARE(sampler["contact_step"].toDouble(), 0.0);
    const QJsonArray models = s["models"].toArray();
    QCOMPARE(models.size(), 2);
    QCOMPARE(models[0].toObject()["name"].toString(), QString("table-out"));
    const QByteArray bytes = fileBytes(QString(POISE_SOURCE_DIR) + "/models/table-out.pt");
    QCOMPARE(models[0].toObject()["sha256"].toString(),
             QString(QCryptographicHash::hash(bytes, QCryptographicHash::Sha256).toHex()));
    QVERIFY(!json_["machine"].toObject()["cpu"].toString().isEmpty());
  }

  void validityEqualsEvaluate() {
    // every (model, scene) pair's counts are what `evaluate` gives for the same seed; Table I adds them up
    int allValid[2] = {0, 0}, allPf[2] = {0, 0}, allSettled = 0;
    for (const QString scene : {"table", "cantilever"}) {
      const Run r =
          runPoise({"evaluate", "scenes/" + scene + ".json", "--object", "scenes/objects/cube.json", "--model",
                    "models/table-out.pt", "--variations", "1", "--count", "2", "--seed", "2025", "--threads", "1",
                    "--settle", "--preset", "paper", "--out", path("eval-" + scene + ".json")});
      QVERIFY2(r.code == 0, qPrintable(r.err));
      const QJsonObject e = jsonFile(path("eval-" + scene + ".json"));
      const QJsonObject v = evaluation("table-out", scene)["variations"].toArray()[0].toObject();
      int k = 0;
      for (const char* setting : {"without_guidance", "with_guidance"}) {
        const QJsonObject mine = v[setting].toObject(), theirs = e[setting].toObject();
        QCOMPARE(mine["valid"].toInt(), theirs["valid"].toInt());
        QCOMPARE(mine["penetration_free"].toInt(), theirs["penetration_free"].toInt());
        QCOMPARE(mine["settled"].toObject()["valid"].toInt(), theirs["settled"].toObject()["valid"].toInt());
        allValid[k] += mine["valid"].toInt();
        allPf[k] += mine["penetration_free"].toInt();
        if (k == 1) allSettled += mine["settled"].toObject()["valid"].toInt();
        // robustness after placing is computed on the unseen scene: the same values evaluate's median comes from
        if (scene == "table" && theirs["settled"].toObject()["median_min_robustness_N"].isDouble()) {
          std::vector<double> mins;
          for (const auto& x : mine["settled"].toObject()["min_robustness_N"].toArray()) mins.push_back(x.toDouble());
          QVERIFY(!mins.empty());
          QCOMPARE(upperMedian(mins), theirs["settled"].toObject()["median_min_robustness_N"].toDouble());
        }
        ++k;
      }
    }
    const QJsonObject t1 = tableOne("as_sampled", "table-out");
    QCOMPARE(t1["without_guidance"].toObject()["all"].toObject()["valid"].toInt(), allValid[0]);
    QCOMPARE(t1["with_guidance"].toObject()["all"].toObject()["valid"].toInt(), allValid[1]);
    QCOMPARE(t1["with_guidance"].toObject()["all"].toObject()["penetration_free"].toInt(), allPf[1]);
    QCOMPARE(t1["with_guidance"].toObject()["all"].toObject()["candidates"].toInt(), 4);
    QCOMPARE(t1["with_guidance"].toObject()["unseen"].toObject()["candidates"].toInt(), 2);
    QCOMPARE(tableOne("settled", "table-out")["with_guidance"].toObject()["all"].toObject()["valid"].toInt(),
             allSettled);
    QCOMPARE(t1["paper"].toObject()["without_guidance"].toObject()["valid_unseen"].toDouble(), 0.34);
  }

  void plannerEqualsPlanOnTheSameVariation() {
    const QJsonObject v = evaluation("table-out", "table")["variations"].toArray()[0].toObject();
    const QJsonArray plans = v["planner"].toArray();
    QCOMPARE(plans.size(), 2);
    // seeds are full 64-bit integers, which a JSON double would round: read them from the text (the first
    // evaluation in the file is table-out on Table)
    const QString raw = QString::fromUtf8(fileBytes(report_ + "/report.json"));
    const auto integerAfter = [&](const QString& key, int from) {
      const QRegularExpressionMatch m = QRegularExpression("\"" + key + "\": (\\d+)").match(raw, from);
      return std::make_pair(m.captured(1), m.capturedEnd());
    };
    const int first = raw.indexOf("\"evaluations\"");
    QVERIFY(first > 0);
    const auto variationSeed = integerAfter("variation_seed", first), cloudSeed = integerAfter("cloud_seed", first);
    const int planner = raw.indexOf("\"planner\": [", first);
    const auto planSeed0 = integerAfter("seed", planner), planSeed1 = integerAfter("seed", planSeed0.second);
    const QString planSeeds[2] = {planSeed0.first, planSeed1.first};
    const QString varied = path("varied.json");
    const Run vary = runPoise({"scene", "vary", "scenes/table.json", "--seed", variationSeed.first, "--out", varied});
    QVERIFY2(vary.code == 0, qPrintable(vary.err));
    std::vector<double> mins;
    for (int i = 0; i < 2; ++i) {
      const QJsonObject p = plans[i].toObject();
      const Run plan = runPoise({"plan", varied, "--object", "scenes/objects/cube.json", "--seed", planSeeds[i],
                                 "--cloud-seed", cloudSeed.first, "--out", path("plan.json")});
      const QJsonObject pj = jsonFile(path("plan.json"));
      QCOMPARE(pj["success"].toBool(), p["success"].toBool());
      QCOMPARE(plan.code, p["success"].toBool() ? 0 : 1);
      const QJsonArray a = pj["pose"].toObject()["position"].toArray(), b = p["pose"].toObject()["position"].toArray();
      for (int k = 0; k < 3; ++k) QVERIFY(std::abs(a[k].toDouble() - b[k].toDouble()) < 1e-9);
      if (!p["success"].toBool()) continue;
      QStringList pose;
      for (const auto& x : a) pose << QString::number(x.toDouble(), 'g', 17);
      for (const auto& x : pj["pose"].toObject()["quaternion"].toArray())
        pose << QString::number(x.toDouble(), 'g', 17);
      const Run val = runPoise({"validate", varied, "--object", "scenes/objects/cube.json", "--pose", pose.join(',')});
      QVERIFY2(val.code == 0, qPrintable(val.err));
      const double r = QJsonDocument::fromJson(val.out.toUtf8()).object()["min_robustness"].toDouble();
      QVERIFY2(std::abs(r - p["min_robustness_N"].toDouble()) <= 1e-6 * std::abs(r), qPrintable(val.out));
      mins.push_back(p["min_robustness_N"].toDouble());
    }
    // Table II's planner cell: with one variation, the median of its placements' minima and no spread
    QVERIFY(!mins.empty());
    const QJsonObject t2 = json_["table_2"].toObject()["scenes"].toArray()[0].toObject();
    QCOMPARE(t2["scene"].toString(), QString("table"));
    QCOMPARE(t2["planner"].toObject()["mean"].toDouble(), upperMedian(mins));
    QCOMPARE(t2["planner"].toObject()["std"].toDouble(), 0.0);
    QCOMPARE(t2["paper"].toObject()["planner"].toObject()["mean"].toDouble(), 1.60);
  }

  void ctrlCStopsCleanlyAndWritesNothing() {
    const QString out = path("stopped");
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "reproduce", "--variations", "3", "--threads", "1", "--out", out});
    QVERIFY(p.waitForStarted());
    QElapsedTimer clock;
    clock.start();
    QString err;
    while (!err.contains("and the planner\n") && clock.elapsed() < 600000) {
      p.waitForReadyRead(100);
      err += QString::fromUtf8(p.readAllStandardError());
    }
    QTest::qWait(1000);  // inside the first evaluation
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(-1));
    err += QString::fromUtf8(p.readAllStandardError());
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 1);
    QVERIFY2(err.contains("reproduce: stopped; nothing was written"), qPrintable(err));
    QVERIFY(!QFileInfo::exists(out));
  }

  void refusesModelsThatDoNotFit() {
    QDir().mkpath(path("wrong"));
    const Run missing =
        runPoise(QStringList{"reproduce"} + kTiny + QStringList{"--models", path("wrong"), "--out", path("x")});
    QCOMPARE(missing.code, 2);
    QVERIFY2(missing.err.contains(path("wrong") + "/table-out.pt does not exist"), qPrintable(missing.err));
    QVERIFY(QFile::copy(QString(POISE_SOURCE_DIR) + "/models/all.pt", path("wrong/table-out.pt")));
    const Run all =
        runPoise(QStringList{"reproduce"} + kTiny + QStringList{"--models", path("wrong"), "--out", path("x")});
    QCOMPARE(all.code, 2);
    QVERIFY2(all.err.contains("table-out.pt: this model was trained with \"\" left out, not \"table\""),
             qPrintable(all.err));
    QVERIFY(!QFileInfo::exists(path("x")));  // nothing written
    const Run tol = runPoise(QStringList{"reproduce", "--tolerances", "0.01,-1", "--out", path("x")});
    QCOMPARE(tol.code, 2);
    QVERIFY2(tol.err.contains("--tolerances: expected comma-separated lengths in (0, 1] m, got \"-1\""),
             qPrintable(tol.err));
  }
};

QTEST_GUILESS_MAIN(TestCliReproduce)
#include "test_cli_reproduce.moc"
