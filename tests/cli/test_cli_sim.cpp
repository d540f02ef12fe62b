// export, simulate, compare-simulator and the --simulate option of plan and sample, through the real binary.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QRegularExpression>
#include <QtTest>

#include "cli_runner.h"
#include "test_support.h"

using namespace poise::test;

namespace {

QJsonObject json(const QString& text) { return QJsonDocument::fromJson(text.toUtf8()).object(); }
QJsonObject jsonFile(const QString& path) { return QJsonDocument::fromJson(fileBytes(path)).object(); }

}  // namespace

class TestCliSim : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void exportWritesTheDocumentAndItsMeshesBeside() {
    QTemporaryDir dir;
    const QString urdf = dir.filePath("bracket.urdf");
    const Run r = runPoise({"export", "scenes/bracket_stand.json", "--format", "urdf", "--out", urdf});
    QCOMPARE(r.code, 0);
    // the bracket's mesh file holds its two convex parts: one STL each (a box's hull: 12 triangles)
    QCOMPARE(r.err, "export: 3 bodies, 2 mesh file(s) in bracket_meshes/; wrote " + urdf + "\n");
    QVERIFY(fileBytes(urdf).startsWith("<?xml version=\"1.0\"?>\n<robot name=\"bracket_stand\">"));
    for (const char* part : {"bracket_part1", "bracket_part2"}) {
      QVERIFY(fileBytes(urdf).contains(QString("<mesh filename=\"bracket_meshes/%1.stl\"/>").arg(part).toUtf8()));
      const QByteArray stl = fileBytes(dir.filePath(QString("bracket_meshes/%1.stl").arg(part)));
      QCOMPARE(stl.size(), 84 + 12 * 50);
    }
    // no temporaries left behind
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"bracket.urdf"});
  }

  void exportPlacesThePlannersPose() {
    QTemporaryDir dir;
    const QString plan = dir.filePath("plan.json"), xml = dir.filePath("table.xml");
    QCOMPARE(runPoise({"plan", "table", "--seed", "1", "--out", plan}).code, 0);
    const Run r = runPoise({"export", "table", "--placement", plan, "--out", xml});
    QCOMPARE(r.code, 0);
    QCOMPARE(r.err, "export: 5 bodies; wrote " + xml + "\n");
    const QJsonArray p = jsonFile(plan)["pose"].toObject()["position"].toArray();
    const QString expected = QString("<body name=\"cube\" pos=\"%1 %2 %3\"")
                                 .arg(p[0].toDouble(), 0, 'g', 17)
                                 .arg(p[1].toDouble(), 0, 'g', 17)
                                 .arg(p[2].toDouble(), 0, 'g', 17);
    QVERIFY2(fileBytes(xml).contains(expected.toUtf8()), qPrintable(expected));
    QVERIFY(fileBytes(xml).contains("<freejoint name=\"cube\"/>"));
  }

  void exportAndSimulateRefuseBadInput_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("format") << QStringList{"export", "table", "--format", "sdf", "--out", "x.xml"}
                            << "poise export: --format: unknown export format \"sdf\"; expected mjcf or urdf\n";
    QTest::newRow("object alone")
        << QStringList{"simulate", "table", "--object", "cube"}
        << "poise simulate: --object needs --placement (where the object is); without it only the scene is used\n";
    QTest::newRow("short pose")
        << QStringList{"simulate", "table", "--placement", "1,2,3"}
        << "poise simulate: --placement: expected 7 comma-separated numbers x,y,z,qx,qy,qz,qw (or a plan/sample "
           "output or pose file), got \"1,2,3\"\n";
    QTest::newRow("not a number")
        << QStringList{"simulate", "table", "--placement", "1,2,x,0,0,0,1"}
        << "poise simulate: --placement: expected 7 comma-separated numbers x,y,z,qx,qy,qz,qw (or a plan/sample "
           "output or pose file), got \"1,2,x,0,0,0,1\"\n";
    QTest::newRow("seconds") << QStringList{"simulate", "table", "--seconds", "0"}
                             << "poise simulate: --seconds: expected a number in [0.001, 600], got 0\n";
  }
  void exportAndSimulateRefuseBadInput() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    QTemporaryDir dir;
    const Run r = runPoise(args, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, message);
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList());
  }

  void aMissingOrMalformedSceneIsExitTwo() {
    QTemporaryDir dir;
    Run r = runPoise({"simulate", dir.filePath("nope.json")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("nope.json"), qPrintable(r.err));
    const std::string bad =
        writeText(dir, "bad.json", "{\"format\": \"poise-scene\", \"version\": 1, \"bodies\": [{\"name\": 3}]}");
    r = runPoise({"export", QString::fromStdString(bad), "--out", dir.filePath("bad.xml")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith(QString::fromStdString(bad) + ": "), qPrintable(r.err));
    QVERIFY(!QFile::exists(dir.filePath("bad.xml")));
  }

  void placementFromASampleOutput() {
    if (!POISE_HAVE_ML) QSKIP("the samples come from the diffusion model: this build has none (-DPOISE_BUILD_ML=OFF)");
    QTemporaryDir dir;
    const QString samples = dir.filePath("s.json");
    const Run s = runPoise({"sample", "table", "--model", "all", "--count", "3", "--simulate", "--out", samples});
    QVERIFY2(s.code == 0 || s.code == 1, qPrintable(s.err));
    // with no valid candidate the report is on stdout only
    if (s.code == 1) writeText(dir, "s.json", s.out.toStdString());
    const QJsonObject j = jsonFile(samples);
    QCOMPARE(j["simulation"].toObject()["cone"].toString(), QString("elliptic"));
    for (const auto& c : j["candidates"].toArray()) {
      const QString verdict = c.toObject()["simulation"].toObject()["verdict"].toString();
      QVERIFY2(verdict == "settled" || verdict == "moved" || verdict == "diverged", qPrintable(verdict));
    }
    // --candidate K picks one; beyond the list is an error naming the range
    const Run one = runPoise({"simulate", "table", "--placement", samples, "--candidate", "1"});
    QVERIFY(one.code == 0 || one.code == 1);
    QCOMPARE(json(one.out)["verdict"].toString(),
             j["candidates"].toArray()[1].toObject()["simulation"].toObject()["verdict"].toString());
    const Run beyond = runPoise({"simulate", "table", "--placement", samples, "--candidate", "7"});
    QCOMPARE(beyond.code, 2);
    QCOMPARE(beyond.err, samples + ": --placement: --candidate 7: the file has 3 candidates (0 to 2)\n");
  }

  void simulateReportsTheVerdictAndTheExitCodeFollows() {
    // the cube on the table is stable iff |x| <= 1.8
    Run r = runPoise({"simulate", "table", "--placement", "1.5,0,2.93,0,0,0,1"});
    QCOMPARE(r.code, 0);
    QJsonObject j = json(r.out);
    QCOMPARE(j["verdict"].toString(), QString("settled"));
    QCOMPARE(j["mujoco"].toObject()["time_step"].toDouble(), 0.001);
    QCOMPARE(j["bodies"].toArray().size(), 4);
    QCOMPARE(r.err.section('\n', -2), QString("simulate: settled: every body within 0.02 m and 2 deg over 2 s\n"));
    r = runPoise({"simulate", "table", "--placement", "2.1,0,2.93,0,0,0,1", "--frames", "10", "--seconds", "0.5"});
    QCOMPARE(r.code, 1);
    j = json(r.out);
    QCOMPARE(j["verdict"].toString(), QString("moved"));
    QVERIFY(!j["moved_body"].toString().isEmpty());
    QCOMPARE(j["frames"].toArray().size(), 6);
    QCOMPARE(j["frames"].toArray()[0].toObject()["poses"].toArray().size(), 4);
  }

  void planSimulatesWhatItFinds() {
    QTemporaryDir dir;
    const Run r = runPoise(
        {"plan", "shelf", "--seed", "2", "--simulate", "--simulate-seconds", "1", "--out", dir.filePath("p.json")});
    QCOMPARE(r.code, 0);
    const QJsonObject s = json(r.out)["simulation"].toObject();
    QCOMPARE(s["verdict"].toString(), QString("settled"));
    QCOMPARE(s["simulated_s"].toDouble(), 1.0);
  }

  void compareSimulatorCountsAndListsDisagreements() {
    QTemporaryDir dir;
    const QString out = dir.filePath("agreement.json");
    const Run r =
        runPoise({"compare-simulator", "table", "cantilever", "--placements", "6", "--seed", "4", "--out", out});
    QCOMPARE(r.code, 0);
    const QJsonObject j = jsonFile(out);
    QCOMPARE(j["placements"].toInt(), 6);
    QCOMPARE(j["scenes"].toArray().size(), 2);
    int agree = 0;
    for (const auto& s : j["scenes"].toArray()) {
      QCOMPARE(s.toObject()["placements"].toInt(), 3);
      agree += s.toObject()["agree"].toInt();
    }
    QCOMPARE(j["agree"].toInt(), agree);
    QCOMPARE(j["disagreements"].toArray().size(), 6 - agree);
    QVERIFY(QRegularExpression(QString("compare-simulator: %1 of 6 placements agree \\(\\d+\\.\\d %\\), %2 disagree\n$")
                                   .arg(agree)
                                   .arg(6 - agree))
                .match(r.err)
                .hasMatch());
    // the same seed, the same placements
    const Run again = runPoise({"compare-simulator", "table", "cantilever", "--placements", "6", "--seed", "4"});
    QJsonObject a = json(again.out), b = j;
    a.remove("time_s");
    b.remove("time_s");
    QCOMPARE(a, b);
  }
};

QTEST_GUILESS_MAIN(TestCliSim)
#include "test_cli_sim.moc"
