// stability / robustness / validate from the command line: the contract forms of issue 3.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>

#include "cli_runner.h"
#include "poise/cloud/cloud_io.h"
#include "test_support.h"

using namespace poise::test;

namespace {
QJsonObject json(const Run& r) { return QJsonDocument::fromJson(r.out.toUtf8()).object(); }
const QString kCubeZ = QString::number(2.3 + std::cbrt(2.0) / 2, 'g', 17);
}  // namespace

class TestCliStatics : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void stability() {
    Run r = runPoise({"stability", "scenes/table.json"});
    QCOMPARE(r.code, 0);
    QJsonObject j = json(r);
    QCOMPARE(j["stable"].toBool(), true);
    QVERIFY(j["residual"].toDouble() < 1e-6);
    QCOMPARE(j["contacts"].toInt(), 16);  // two leg footprints on the ground, two leg tops under the slab
    QCOMPARE(j["interfaces"].toArray().size(), 4);
    // without a leg: unstable, still exit 0 (the test ran)
    QTemporaryDir dir;
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(POISE_SOURCE_DIR "/scenes/table.json")).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QCOMPARE(bodies[2].toObject()["name"].toString(), QString("leg_right"));
    bodies.removeAt(2);
    scene["bodies"] = bodies;
    const std::string path = writeText(dir, "one_leg.json", QJsonDocument(scene).toJson().toStdString());
    r = runPoise({"stability", QString::fromStdString(path)});
    QCOMPARE(r.code, 0);
    j = json(r);
    QCOMPARE(j["stable"].toBool(), false);
    QCOMPARE(j["unstable_body"].toString(), QString("top"));
  }

  void robustnessAtAPoint() {
    Run r = runPoise({"robustness", "scenes/cantilever.json", "--point", "6.5,0,2.3", "--direction", "0,0,-1"});
    QCOMPARE(r.code, 0);
    QJsonObject j = json(r);
    QVERIFY2(std::abs(j["robustness"].toDouble() - 2 * 9.81 / 5.5) < 0.005 * 3.567, qPrintable(r.out));
    QCOMPARE(j["body"].toString(), QString("beam"));
    QCOMPARE(j["unit"].toString(), QString("N"));
    r = runPoise({"robustness", "scenes/table.json", "--point", "0.5,0,2.3", "--direction", "0,0,-2"});
    QCOMPARE(r.code, 0);
    QCOMPARE(json(r)["robustness"].toString(), QString("inf"));
    QCOMPARE(json(r)["direction"].toArray(), (QJsonArray{0.0, 0.0, -1.0}));
  }

  void decoupledExplainsItsMechanism() {
    // Shelf's top pushed along +x at its end face: the frame rocks (a four-bar linkage, the top translates:
    // no axis of its own), (2 · 0.2 + 0.4) g / 3 m = 2.616 N; slip alone would be μ W_top = 4.905 N
    Run r = runPoise(
        {"robustness", "scenes/shelf.json", "--point", "-3.5,0,3.15", "--direction", "1,0,0", "--engine", "decoupled"});
    QCOMPARE(r.code, 0);
    QJsonObject j = json(r);
    QVERIFY2(std::abs(j["robustness"].toDouble() - 0.8 * 9.81 / 3) < 1e-9, qPrintable(r.out));
    QCOMPARE(j["engine"].toString(), QString("decoupled"));
    QCOMPARE(j["mode"].toString(), QString("topple"));
    QVERIFY2(std::abs(j["slip"].toDouble() - 0.5 * 9.81) < 1e-9, qPrintable(r.out));
    QCOMPARE(j["bodies"].toArray(), (QJsonArray{"side_left", "side_right", "top"}));
    QJsonObject axis = j["axis"].toObject();
    QCOMPARE(axis["kind"].toString(), QString("four-bar linkage"));
    QVERIFY(axis["point"].isNull() && axis["direction"].isNull());
    QCOMPARE(j["sliding_contacts"].toInt(), 0);
    QCOMPARE(j["upper_bound"].toBool(), true);
    // the paper's candidates only: the top slides on both sides
    r = runPoise({"robustness", "scenes/shelf.json", "--point", "-3.5,0,3.15", "--direction", "1,0,0", "--engine",
                  "decoupled-paper"});
    QCOMPARE(r.code, 0);
    QVERIFY2(std::abs(json(r)["robustness"].toDouble() - 0.5 * 9.81) < 1e-9, qPrintable(r.out));
    QCOMPARE(json(r)["mode"].toString(), QString("slip"));
    QCOMPARE(json(r)["engine"].toString(), QString("decoupled-paper"));
    // the left side pushed at 2 m: it turns about its foot's +x edge (x = −2.8 m, along y)
    r = runPoise(
        {"robustness", "scenes/shelf.json", "--point", "-3.2,0.3,2", "--direction", "1,0,0", "--engine", "decoupled"});
    QCOMPARE(r.code, 0);
    j = json(r);
    QVERIFY2(std::abs(j["robustness"].toDouble() - 0.8 * 9.81 / 2) < 1e-9, qPrintable(r.out));
    axis = j["axis"].toObject();
    QVERIFY2(std::abs(axis["point"].toArray()[0].toDouble() + 2.8) < 1e-12 &&
                 std::abs(axis["point"].toArray()[2].toDouble()) < 1e-12,
             qPrintable(r.out));  // a point of the line x = −2.8, z = 0
    QCOMPARE(std::abs(axis["direction"].toArray()[1].toDouble()), 1.0);
    // the same push with the LP: the same value (its mechanism is this frame)
    r = runPoise({"robustness", "scenes/shelf.json", "--point", "-3.2,0.3,2", "--direction", "1,0,0"});
    QVERIFY2(std::abs(json(r)["robustness"].toDouble() - 0.8 * 9.81 / 2) < 1e-6, qPrintable(r.out));
  }

  // --check: the Table's top pushed on its end face near a corner (64-sided pyramids): the decoupled engine
  // alone says 2.884 N, the LP 3.166 N; checked, a proven equilibrium lifts it to within 2 % of the LP
  void decoupledCheckedAgainstTheLp() {
    const QStringList point{"robustness", "scenes/table.json", "--point", "3.0,1.418,2.104", "--direction",
                            "-1,0,0",     "--pyramid-sides",   "64"};
    Run r = runPoise(point);
    QCOMPARE(r.code, 0);
    const double lp = json(r)["robustness"].toDouble();
    QVERIFY2(std::abs(lp - 3.166) < 5e-4, qPrintable(r.out));
    r = runPoise(point + QStringList{"--engine", "decoupled", "--check", "flag"});
    QCOMPARE(r.code, 0);
    const QJsonObject j = json(r);
    QCOMPARE(j["certainty"].toString(), QString("certified"));
    QVERIFY2(std::abs(j["decoupled"].toDouble() - 2.884) < 5e-4, qPrintable(r.out));
    const double checked = j["robustness"].toDouble();
    QCOMPARE(j["proven_lower_bound"].toDouble(), checked);
    QCOMPARE(j["mode"].toString(), QString("proven equilibrium"));
    QVERIFY2(checked <= lp * (1 + 1e-9) && checked >= lp * 0.98, qPrintable(r.out));
    // without --check the answer says it is unchecked
    r = runPoise(point + QStringList{"--engine", "decoupled"});
    QCOMPARE(json(r)["certainty"].toString(), QString("unchecked"));
    QVERIFY2(!json(r).contains("proven_lower_bound"), qPrintable(r.out));
    // a field says how many values it could certify, and stores the verdict per point
    QTemporaryDir dir;
    const QString out = dir.filePath("checked.ply");
    r = runPoise({"robustness", "scenes/table.json", "--points", "64", "--engine", "decoupled", "--check", "flag",
                  "--ascii", "--out", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains(QRegularExpression("checked: \\d+ certified, \\d+ not certified \\(may overestimate\\), 0 "
                                               "solved by the LP\n")),
             qPrintable(r.err));
    const poise::PointCloud cloud = poise::readCloud(out.toStdString());
    const auto* certified = cloud.scalar("certified");
    QVERIFY(certified != nullptr && certified->values.size() == 64);
  }

  // compare-engines: the field pushes and, apart, the oblique pushes on a second cloud, top faces and the
  // others; the same arguments give the same report
  void compareEnginesReportsObliquePushesApart() {
    QTemporaryDir dir;
    const QString report = dir.filePath("engines.md");
    const QStringList args = {"compare-engines", "scenes/cantilever.json",
                              "--points",        "64",
                              "--runs",          "1",
                              "--oblique",       "45",
                              "--out",           report};
    const Run r = runPoise(args);
    QCOMPARE(r.code, 0);
    const QJsonObject scene = json(r).value("scenes").toArray().first().toObject();
    QCOMPARE(scene["points"].toInt(), 64);
    const QJsonObject oblique = scene["oblique"].toObject();
    QCOMPARE(oblique["top"].toObject()["points"].toInt() + oblique["other"].toObject()["points"].toInt(), 64);
    for (const char* faces : {"top", "other"}) {
      const QJsonObject o = oblique[faces].toObject();
      QVERIFY(o["most_above"].toDouble() >= 0 && o["most_below"].toDouble() <= 0);
      QVERIFY(o["above_both_pyramids_2_percent"].toInt() <= o["above_lp_2_percent"].toInt());
    }
    const QByteArray md = fileBytes(report);
    QVERIFY(md.contains("## Oblique and side-face pushes"));
    QVERIFY(md.contains("| cantilever | other | "));
    // everything but the timings is deterministic
    const auto withoutTimings = [](QByteArray text) {
      const int speed = text.indexOf("## Speed");
      return speed < 0 ? text : text.left(speed);
    };
    QCOMPARE(runPoise(args).code, 0);
    QCOMPARE(withoutTimings(fileBytes(report)), withoutTimings(md));
    const Run bad =
        runPoise({"compare-engines", "scenes/cantilever.json", "--oblique", "95", "--out", dir.filePath("x.md")});
    QCOMPARE(bad.code, 2);
    QCOMPARE(bad.err, QString("poise compare-engines: --oblique: expected degrees in [0, 89], got 95\n"));
  }

  // a field pushed along one direction or along −n tilted: the push travels with the cloud; a horizontal
  // push on the table's slab is at most μ W = 4.905 N wherever it acts (translation slip)
  void robustnessFieldWithAPushDirection() {
    QTemporaryDir dir;
    const QString out = dir.filePath("field.ply");
    Run r = runPoise({"robustness", "scenes/table.json", "--points", "128", "--direction", "2,0,0", "--out", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains("\npushed along (1, 0, 0)\nwrote "), qPrintable(r.err));
    poise::PointCloud c = poise::readPly(out.toStdString());
    QCOMPARE(int(c.size()), 128);
    for (const char* k : {"push_x", "push_y", "push_z"}) QVERIFY(c.scalar(k));
    for (std::size_t i = 0; i < c.size(); ++i) {
      QCOMPARE(c.scalar("push_x")->values[i], 1.0);
      QCOMPARE(c.scalar("push_z")->values[i], 0.0);
      if (c.bodyIds[i] == 3) QVERIFY(c.scalar("robustness")->values[i] <= 0.5 * 9.81 * (1 + 1e-9));  // the top
    }
    r = runPoise({"robustness", "scenes/table.json", "--points", "128", "--tilt", "40", "--out", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains("\npushed -n turned by up to 40 deg (seed 0)\n"), qPrintable(r.err));
    c = poise::readPly(out.toStdString());
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Eigen::Vector3d e(c.scalar("push_x")->values[i], c.scalar("push_y")->values[i],
                              c.scalar("push_z")->values[i]);
      QVERIFY(std::acos(std::clamp(-e.dot(c.normals[i]), -1.0, 1.0)) <= 40 * M_PI / 180 + 1e-9);
    }
    r = runPoise({"robustness", "scenes/table.json", "--tilt", "200", "--out", out});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise robustness: --tilt: expected degrees in [0, 180], got 200\n"));
    r = runPoise({"robustness", "scenes/table.json", "--tilt", "10", "--direction", "0,0,-1", "--out", out});
    QCOMPARE(r.err, QString("poise robustness: --direction and --tilt: give one of them, not both\n"));
  }

  void robustnessField() {
    QTemporaryDir dir;
    const QString out = dir.filePath("field.ply");
    const Run r = runPoise({"robustness", "scenes/table.json", "--points", "256", "--seed", "4", "--out", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains(QRegularExpression(
                 "^robustness field: 256 points in [0-9.]+ ms; min [0-9.e+-]+ N, median [0-9.inf]+ N, max finite "
                 "[0-9.e+-]+ N, [0-9]+ infinite\n")),
             qPrintable(r.err));
    const poise::PointCloud c = poise::readPly(out.toStdString());
    QCOMPARE(int(c.size()), 256);
    const poise::ScalarField* field = c.scalar("robustness");
    QVERIFY(field);
    const int infinite =
        int(std::count_if(field->values.begin(), field->values.end(), [](double v) { return std::isinf(v); }));
    QVERIFY(infinite > 0 && infinite < 256);  // +inf survives the file; pushes over the legs are infinite
    for (std::size_t i = 0; i < c.size(); ++i) {
      // downward pushes on the slab top beyond the legs' outer edges: the hand value
      const double x = c.points[i].x();
      if (c.normals[i].z() > 0.99 && c.points[i].z() > 2.29 && std::abs(x) > 1.0) {
        QVERIFY2(std::abs(field->values[i] - 9.81 * 0.9 / (std::abs(x) - 0.9)) < 0.005 * field->values[i],
                 qPrintable(QString("x = %1: %2").arg(x).arg(field->values[i])));
      }
    }
  }

  void validate() {
    Run r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--pose",
                      "1.7,0," + kCubeZ + ",0,0,0,1", "--robustness-points", "128"});
    QCOMPARE(r.code, 0);
    QJsonObject j = json(r);
    QCOMPARE(j["valid"].toBool(), true);
    QCOMPARE(j["penetration_free"].toBool(), true);
    QCOMPARE(j["in_contact"].toBool(), true);
    QCOMPARE(j["stable"].toBool(), true);
    QCOMPARE(j["reasons"].toArray(), QJsonArray());
    QVERIFY(j["min_robustness"].toDouble() > 0);
    r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--pose",
                  "1.9,0," + kCubeZ + ",0,0,0,1"});
    QCOMPARE(r.code, 0);  // the evaluation ran: exit 0 even though the pose is invalid
    j = json(r);
    QCOMPARE(j["valid"].toBool(), false);
    QCOMPARE(j["stable"].toBool(), false);
    QCOMPARE(j["reasons"].toArray(), QJsonArray{"unstable: no contact forces balance cube"});
    QVERIFY(j["min_robustness"].isNull());
  }

  // --poses: many poses in one process, one JSON result per line, bad lines answered with an error object
  void validatesManyPosesInOneProcess() {
    QTemporaryDir dir;
    const QString z = kCubeZ;
    const QString text = "[1.7, 0, " + z + ", 0, 0, 0, 1]\n" + "{\"position\": [1.9, 0, " + z +
                         "], \"quaternion\": [0, 0, 0, 1], \"scene\": \"table\"}\n" + "\n" + "not json\n" +
                         "[0, 0, 3, 0, 0, 0, 0]\n" + "{\"pose\": {\"position\": [-1.7, 0, " + z +
                         "], \"quaternion\": [0, 0, 0, 2]}}\n" + "[" + QString(70000, ' ') + "]\n" +
                         "{\"position\": [1, 0], \"quaternion\": [0, 0, 0, 1]}";  // the last line without its newline
    const std::string file = writeText(dir, "poses.jsonl", text.toStdString());
    Run r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--poses",
                      QString::fromStdString(file), "--robustness-points", "0"});
    QCOMPARE(r.code, 2);  // bad lines: every line answered, then exit 2
    const QStringList out = lines(r.out);
    QCOMPARE(out.size(), 7);
    QList<QJsonObject> j;
    for (const auto& l : out) j.push_back(QJsonDocument::fromJson(l.toUtf8()).object());
    QCOMPARE(j[0]["line"].toInt(), 1);
    QCOMPARE(j[0]["valid"].toBool(), true);
    QCOMPARE(j[1]["line"].toInt(), 2);
    QCOMPARE(j[1]["valid"].toBool(), false);
    QCOMPARE(j[1]["reasons"].toArray(), QJsonArray{"unstable: no contact forces balance cube"});
    QCOMPARE(j[2]["line"].toInt(), 4);  // the blank line 3 is skipped
    QCOMPARE(j[2]["error"].toString(),
             QString("not JSON; expected [x, y, z, qx, qy, qz, qw] or {\"position\": [...], \"quaternion\": [...]}"));
    QCOMPARE(j[3]["line"].toInt(), 5);
    QCOMPARE(j[3]["error"].toString(),
             QString("the pose: the quaternion (qx, qy, qz, qw) is zero, no rotation; identity is 0,0,0,1"));
    QCOMPARE(j[4]["line"].toInt(), 6);
    QCOMPARE(j[4]["valid"].toBool(), true);  // a "pose" object; its quaternion normalised
    QCOMPARE(j[4]["pose"].toObject()["quaternion"].toArray(), (QJsonArray{0, 0, 0, 1}));
    QCOMPARE(j[5]["line"].toInt(), 7);
    QCOMPARE(j[5]["error"].toString(), QString("longer than 65536 bytes"));
    QCOMPARE(j[6]["line"].toInt(), 8);
    QCOMPARE(j[6]["error"].toString(), QString("position: expected an array of 3 numbers"));
    QCOMPARE(lines(r.err),
             (QStringList{QString::fromStdString(file) + ": line 4: not JSON; expected [x, y, z, qx, qy, qz, qw] or "
                                                         "{\"position\": [...], \"quaternion\": [...]}",
                          QString::fromStdString(file) + ": line 5: the pose: the quaternion (qx, qy, qz, qw) is "
                                                         "zero, no rotation; identity is 0,0,0,1",
                          QString::fromStdString(file) + ": line 7: longer than 65536 bytes",
                          QString::fromStdString(file) + ": line 8: position: expected an array of 3 numbers",
                          "validate: 3 pose(s) checked, 4 bad line(s)"}));
    // from stdin, all good: exit 0, the same verdicts as one process per pose
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            {"--no-gui", "validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--poses", "-",
             "--robustness-points", "0"});
    QVERIFY(p.waitForStarted(-1));
    p.write(("[1.7, 0, " + z + ", 0, 0, 0, 1]\n[1.9, 0, " + z + ", 0, 0, 0, 1]\n").toUtf8());
    p.closeWriteChannel();
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitCode(), 0);
    const QStringList piped = lines(QString::fromUtf8(p.readAllStandardOutput()));
    QCOMPARE(piped.size(), 2);
    QCOMPARE(QJsonDocument::fromJson(piped[0].toUtf8()).object()["valid"].toBool(), true);
    QCOMPARE(QJsonDocument::fromJson(piped[1].toUtf8()).object()["valid"].toBool(), false);
    QCOMPARE(QString::fromUtf8(p.readAllStandardError()), QString("validate: 2 pose(s) checked, 0 bad line(s)\n"));
    // one of --pose and --poses; a missing file names itself
    r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--pose", "0,0,3,0,0,0,1",
                  "--poses", "-"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise validate: --pose and --poses: give one of them, not both\n"));
    r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise validate: missing --pose x,y,z,qx,qy,qz,qw (or --poses <file.jsonl>)\n"));
    r = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--poses", "nope.jsonl"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("nope.jsonl: cannot read: No such file or directory. Check the path.\n"));
    QCOMPARE(r.out, QString());
  }

  // --queries: many robustness queries in one process; the same value as --point gives, bad lines answered
  void answersManyRobustnessQueries() {
    const Run single =
        runPoise({"robustness", "scenes/cantilever.json", "--point", "6.5,0,2.3", "--direction", "0,0,-1"});
    QCOMPARE(single.code, 0);
    const double expected = json(single)["robustness"].toDouble();
    QVERIFY(std::abs(expected - 3.5673) < 1e-4);
    QTemporaryDir dir;
    const std::string file = writeText(dir, "queries.jsonl",
                                       "[6.5, 0, 2.3, 0, 0, -1]\n"
                                       "{\"point\": [6.5, 0, 2.3], \"direction\": [0, 0, -2]}\n"
                                       "[0, 0, 9, 0, 0, -1]\n"
                                       "[6.5, 0, 2.3, 0, 0, 0]\n"
                                       "{\"point\": [6.5, 0, 2.3]}\n");
    const Run r = runPoise({"robustness", "scenes/cantilever.json", "--queries", QString::fromStdString(file)});
    QCOMPARE(r.code, 2);
    const QStringList out = lines(r.out);
    QCOMPARE(out.size(), 5);
    QList<QJsonObject> j;
    for (const auto& l : out) j.push_back(QJsonDocument::fromJson(l.toUtf8()).object());
    for (int k : {0, 1}) {
      QCOMPARE(j[k]["line"].toInt(), k + 1);
      QVERIFY2(std::abs(j[k]["robustness"].toDouble() - expected) < 1e-9 * expected, qPrintable(out[k]));
      QCOMPARE(j[k]["body"].toString(), QString("beam"));
      QCOMPARE(j[k]["direction"].toArray(), (QJsonArray{0, 0, -1}));  // normalised
    }
    QCOMPARE(j[2]["error"].toString(), QString("point: not on the surface of any movable body (within 1e-6 m)"));
    QCOMPARE(j[3]["error"].toString(), QString("direction: must not be the zero vector"));
    QCOMPARE(j[4]["error"].toString(),
             QString("expected [x, y, z, dx, dy, dz] or an object with \"point\" and \"direction\""));
    QCOMPARE(lines(r.err).last(), QString("robustness: 2 quer(ies) answered, 3 bad line(s)"));
    const Run both = runPoise({"robustness", "scenes/cantilever.json", "--queries", "-", "--out", "x.ply"});
    QCOMPARE(both.code, 2);
    QCOMPARE(both.err,
             QString("poise robustness: --queries: without --point, --direction and --out (one result line per "
                     "query on stdout)\n"));
  }

  void badInput_data() {
    QTest::addColumn<QStringList>("args");
    QTest::addColumn<QString>("message");
    QTest::newRow("point off every surface")
        << QStringList{"robustness", "scenes/table.json", "--point", "0,0,5", "--direction", "0,0,-1"}
        << "poise robustness: --point 0,0,5: not on the surface of any movable body (within 1e-6 m); pick a point "
           "on a face, e.g. from `poise --no-gui cloud`\n";
    QTest::newRow("zero direction") << QStringList{"robustness", "scenes/table.json", "--point",
                                                   "0,0,2.3",    "--direction",       "0,0,0"}
                                    << "poise robustness: --direction: must not be the zero vector, got \"0,0,0\"\n";
    QTest::newRow("NaN") << QStringList{"robustness", "scenes/table.json", "--point",
                                        "nan,0,2.3",  "--direction",       "0,0,1"}
                         << "poise robustness: --point: numbers must be finite, got \"nan\"\n";
    QTest::newRow("short pose")
        << QStringList{"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--pose", "1,2,3"}
        << "poise validate: --pose: expected 7 comma-separated numbers x,y,z,qx,qy,qz,qw, got \"1,2,3\"\n";
    QTest::newRow("object that is a scene")
        << QStringList{"validate", "scenes/table.json", "--object", "scenes/shelf.json", "--pose", "0,0,3,0,0,0,1"}
        << "scenes/shelf.json: is a poise-scene file, expected an object file (\"format\": \"poise-object\", e.g. "
           "scenes/objects/cube.json)\n";
    QTest::newRow("unknown engine") << QStringList{"stability", "scenes/table.json", "--engine", "magic"}
                                    << "poise stability: --engine: unknown engine \"magic\"; available: lp, decoupled, "
                                       "decoupled-paper\n";
    QTest::newRow("check on the lp engine")
        << QStringList{"robustness", "scenes/table.json", "--point", "0,0,2.3", "--direction",
                       "0,0,1",      "--check",           "flag"}
        << "poise robustness: --check: the lp engine is exact; --check applies to --engine decoupled or "
           "decoupled-paper\n";
    QTest::newRow("unknown check") << QStringList{"robustness", "scenes/table.json", "--point",
                                                  "0,0,2.3",    "--direction",       "0,0,1",
                                                  "--engine",   "decoupled",         "--check",
                                                  "maybe"}
                                   << "poise robustness: --check: unknown check \"maybe\"; available: flag, lp\n";
    QTest::newRow("missing scene") << QStringList{"stability", "scenes/tabel.json"}
                                   << "scenes/tabel.json: cannot read: No such file or directory. Check the path.\n";
  }
  void badInput() {
    QFETCH(QStringList, args);
    QFETCH(QString, message);
    const Run r = runPoise(args);
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, message);
    QCOMPARE(r.out, QString());
  }

  void penetratingSceneIsAnError() {
    QTemporaryDir dir;
    QString text = QString::fromUtf8(fileBytes(POISE_SOURCE_DIR "/scenes/shelf.json"));
    text.replace("3.15\n", "3.1\n");  // sink the top 5 cm into the sides
    const std::string path = writeText(dir, "sunk.json", text.toStdString());
    const Run r = runPoise({"stability", QString::fromStdString(path)});
    QCOMPARE(r.code, 2);
    QVERIFY2(
        r.err.contains("bodies \"side_left\" and \"top\" interpenetrate by 0.05 m (penetration_tolerance 0.005 m); "
                       "move them apart"),
        qPrintable(r.err));
  }
};

QTEST_GUILESS_MAIN(TestCliStatics)
#include "test_cli_statics.moc"
