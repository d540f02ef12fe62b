// plan and dataset from the command line: re-validation by an independent `validate`, byte-identical
// datasets for the same seed whatever the sharding, resume after a lost unit, clear errors.
#include <QDirIterator>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRandomGenerator>
#include <QRegularExpression>
#include <QtTest>
#include <csignal>

#include "cli_runner.h"
#include "test_support.h"

using namespace poise::test;

namespace {

QJsonObject json(const QByteArray& bytes) { return QJsonDocument::fromJson(bytes).object(); }

const QStringList kDatasetArgs = {"dataset",
                                  "--scenes",
                                  "scenes/table.json,scenes/cantilever.json",
                                  "--object",
                                  "scenes/objects/cube.json",
                                  "--per-scene",
                                  "60",
                                  "--unit-size",
                                  "20",
                                  "--seed",
                                  "9"};

}  // namespace

class TestCliPlanner : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void planThenValidateIndependently() {
    QTemporaryDir dir;
    for (const char* s : {"table", "cantilever", "balance", "shelf"}) {
      const QString out = dir.filePath(QString(s) + ".json");
      const Run r = runPoise({"plan", QString("scenes/%1.json").arg(s), "--object", "scenes/objects/cube.json",
                              "--seed", "3", "--out", out});
      QCOMPARE(r.code, 0);
      const QJsonObject j = json(fileBytes(out));
      QCOMPARE(j["success"].toBool(), true);
      QCOMPARE(j["validity"].toObject()["valid"].toBool(), true);
      QCOMPARE(j["pose"].toObject()["vector9"].toArray().size(), 9);
      QVERIFY(j["iterations"].toInt() >= 1);
      QVERIFY(j["time_s"].toObject().contains("robustness_field"));
      const QJsonArray p = j["pose"].toObject()["position"].toArray(), q = j["pose"].toObject()["quaternion"].toArray();
      QStringList pose;
      for (const auto& v : p) pose << QString::number(v.toDouble(), 'g', 17);
      for (const auto& v : q) pose << QString::number(v.toDouble(), 'g', 17);
      const Run v = runPoise({"validate", QString("scenes/%1.json").arg(s), "--object", "scenes/objects/cube.json",
                              "--pose", pose.join(','), "--robustness-points", "0"});
      QCOMPARE(v.code, 0);
      QVERIFY2(json(v.out.toUtf8())["valid"].toBool(), qPrintable(v.out));
    }
  }

  // plan --count: N runs in one process, seeds S…S+N−1, the same poses as N single runs; the JSON Lines
  // go on to `validate --poses` as they are
  void planManyInOneProcess() {
    QTemporaryDir dir;
    const QString out = dir.filePath("plans.jsonl");
    const QStringList common = {
        "plan", "scenes/cantilever.json", "--object", "scenes/objects/cube.json", "--max-iterations", "5"};
    const Run r = runPoise(common + QStringList{"--seed", "3", "--count", "4", "--out", out});
    QCOMPARE(r.code, 0);
    const QStringList got = lines(QString::fromUtf8(fileBytes(out)));
    QCOMPARE(got, lines(r.out));
    QCOMPARE(got.size(), 4);
    int found = 0;
    for (int i = 0; i < 4; ++i) {
      const QJsonObject j = json(got[i].toUtf8());
      QCOMPARE(j["seed"].toInt(), 3 + i);
      const Run one =
          runPoise(common + QStringList{"--seed", QString::number(3 + i), "--out", dir.filePath("one.json")});
      const QJsonObject single = json(one.out.toUtf8());
      QCOMPARE(j["success"].toBool(), single["success"].toBool());
      QCOMPARE(j["pose"].toObject(), single["pose"].toObject());
      found += j["success"].toBool() ? 1 : 0;
    }
    QCOMPARE(found, 2);  // in 5 iterations two of the four seeds find a pose, two do not
    QCOMPARE(r.err.trimmed(),
             QString("plan: %1 of 4 runs found a valid pose (seeds 3 to 6); wrote %2").arg(found).arg(out));
    const Run v = runPoise({"validate", "scenes/cantilever.json", "--object", "scenes/objects/cube.json", "--poses",
                            out, "--robustness-points", "0"});
    QCOMPARE(v.code, 0);
    const QStringList verdicts = lines(v.out);
    QCOMPARE(verdicts.size(), 4);
    for (int i = 0; i < 4; ++i) {
      QCOMPARE(json(verdicts[i].toUtf8())["valid"].toBool(), json(got[i].toUtf8())["success"].toBool());
    }
  }

  // a plan that finds nothing (one iteration in the Cantilever scene fails for this seed) is exit 1 and
  // leaves an existing --out as it was; the report of the last pose tried is on stdout
  void aFailedPlanKeepsTheOldOutput() {
    QTemporaryDir dir;
    const QString out = dir.filePath("placement.json");
    QFile f(out);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("previous result\n");
    f.close();
    const Run r = runPoise({"plan", "scenes/cantilever.json", "--object", "scenes/objects/cube.json", "--seed", "4",
                            "--max-iterations", "1", "--out", out});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.endsWith("the last pose tried is on stdout, " + out + " was not written\n"), qPrintable(r.err));
    QCOMPARE(json(r.out.toUtf8())["success"].toBool(true), false);
    QCOMPARE(fileBytes(out), QByteArray("previous result\n"));
  }

  // a scene that does not stand on its own (the Table's top lifted 0.5 m off its legs) is named by its file
  // in plan and dataset: exit 1, nothing written
  void anUnstableSceneIsNamedByItsFile() {
    QTemporaryDir dir;
    QFile in(QString(POISE_SOURCE_DIR) + "/scenes/table.json");
    QVERIFY(in.open(QIODevice::ReadOnly));
    QJsonObject scene = QJsonDocument::fromJson(in.readAll()).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QJsonObject top = bodies[3].toObject(), pose = top["pose"].toObject();
    QCOMPARE(top["name"].toString(), QString("top"));
    QJsonArray position = pose["position"].toArray();
    position[2] = position[2].toDouble() + 0.5;
    pose["position"] = position;
    top["pose"] = pose;
    bodies[3] = top;
    scene["bodies"] = bodies;
    const QString file = dir.filePath("lifted.json"), out = dir.filePath("placement.json");
    QFile f(file);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write(QJsonDocument(scene).toJson());
    f.close();
    const QString said =
        ": " + file + ": the scene does not stand on its own (top cannot be balanced); nothing can be placed on it\n";
    Run r = runPoise({"plan", file, "--object", "scenes/objects/cube.json", "--out", out});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.endsWith("poise plan" + said), qPrintable(r.err));
    QVERIFY(!QFileInfo::exists(out));
    r = runPoise({"dataset", "--scenes", file, "--object", "scenes/objects/cube.json", "--per-scene", "2", "--out",
                  dir.filePath("data")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.endsWith("poise dataset" + said), qPrintable(r.err));
  }

  void datasetIsByteIdenticalWhateverTheSharding() {
    QTemporaryDir dir;
    const QString whole = dir.filePath("whole"), a = dir.filePath("a"), b = dir.filePath("b"),
                  merged = dir.filePath("m");
    Run r = runPoise(kDatasetArgs + QStringList{"--out", whole});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains("dataset complete: " + whole + "/manifest.json"), qPrintable(r.err));
    QCOMPARE(runPoise(kDatasetArgs + QStringList{"--out", a, "--shard", "0/2"}).code, 0);
    r = runPoise(kDatasetArgs + QStringList{"--out", b, "--shard", "1/2"});
    QCOMPARE(r.code, 0);
    QVERIFY(r.err.contains("dataset not complete yet"));
    QVERIFY(!QFile::exists(b + "/manifest.json"));  // a part alone is no dataset
    r = runPoise({"dataset", "merge", "--out", merged, a, b});
    QCOMPARE(r.code, 0);
    const auto expected = datasetContents(whole);
    QVERIFY(expected.contains("placements.csv") && expected.contains("placements.jsonl") &&
            expected.contains("object.ply") && expected.contains("scenes/table/cloud.ply"));
    QCOMPARE(datasetContents(merged), expected);
    // same seed again: identical; csv header and size as documented
    const QString again = dir.filePath("again");
    QCOMPARE(runPoise(kDatasetArgs + QStringList{"--out", again}).code, 0);
    QCOMPARE(datasetContents(again), expected);
    const QList<QByteArray> csv = expected["placements.csv"].split('\n');
    QCOMPARE(csv.front(),
             QByteArray("scene,index,x,y,z,qx,qy,qz,qw,r00,r10,r20,r01,r11,r21,iterations,attempts,support"));
    QCOMPARE(csv.size(), 1 + 120 + 1);  // header, 2 x 60 rows, final newline
    const QJsonObject manifest = json(fileBytes(whole + "/manifest.json"));
    QCOMPARE(manifest["format"].toString(), QString("poise-dataset"));
    QCOMPARE(manifest["counts"].toObject()["placements"].toInt(), 120);
    QVERIFY(!manifest["git_revision"].toString().isEmpty());
    QVERIFY(manifest["timing"].toObject().contains("last_run_s"));
  }

  void resumeRedoesOnlyWhatIsMissing() {
    QTemporaryDir dir;
    const QString out = dir.filePath("d");
    QCOMPARE(runPoise(kDatasetArgs + QStringList{"--out", out}).code, 0);
    const auto before = datasetContents(out);
    // a lost unit and a temporary of an interrupted write
    QVERIFY(QFile::remove(out + "/units/table-0001.jsonl"));
    QFile stale(out + "/units/table-0001.jsonl.tmp-999-0");
    QVERIFY(stale.open(QIODevice::WriteOnly));
    stale.write("{\"scene\": \"tab");
    stale.close();
    const Run r = runPoise(kDatasetArgs + QStringList{"--out", out});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.startsWith("dataset: 1 units done now, 5 already present, of 6"), qPrintable(r.err));
    QVERIFY(!QFile::exists(out + "/units/table-0001.jsonl.tmp-999-0"));
    QCOMPARE(datasetContents(out), before);
  }

  // SIGKILL (no handler runs) at seeded random moments of four runs, then one run to the end: the folder
  // holds the same bytes as an uninterrupted run's, and no lock is left behind
  void killedAtRandomMomentsThenFinishedIsIdentical() {
    QTemporaryDir dir;
    const QString whole = dir.filePath("whole"), out = dir.filePath("killed");
    const QStringList args = kDatasetArgs + QStringList{"--threads", "1"};
    QElapsedTimer clock;
    clock.start();
    QCOMPARE(runPoise(args + QStringList{"--out", whole}).code, 0);
    const int wholeMs = static_cast<int>(clock.elapsed());
    QRandomGenerator rng(7);
    for (int k = 0; k < 4; ++k) {
      QProcess p;
      p.setWorkingDirectory(POISE_SOURCE_DIR);
      p.start(qEnvironmentVariable("POISE_BINARY"), QStringList{"--no-gui"} + args + QStringList{"--out", out});
      QVERIFY(p.waitForStarted());
      QThread::msleep(rng.bounded(wholeMs));
      p.kill();
      QVERIFY(p.waitForFinished(-1));
    }
    const Run r = runPoise(args + QStringList{"--out", out});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(datasetContents(out), datasetContents(whole));
    QVERIFY(!QFile::exists(out + "/.lock"));
    QVERIFY(QDir(out + "/units").entryList({"*.tmp-*"}, QDir::Files).isEmpty());
  }

  // a second run into a folder that a run is writing is refused, naming the holder (not interleaved)
  void aFolderBeingWrittenIsRefused() {
    QTemporaryDir dir;
    const QString out = dir.filePath("d");
    // long enough to outlast the second run's start (it is stopped below)
    QStringList args = kDatasetArgs + QStringList{"--threads", "1", "--out", out};
    args[args.indexOf("--per-scene") + 1] = "100000";
    QProcess first;
    first.setWorkingDirectory(POISE_SOURCE_DIR);
    first.start(qEnvironmentVariable("POISE_BINARY"), QStringList{"--no-gui"} + args);
    QVERIFY(first.waitForStarted());
    while (!QFile::exists(out + "/.lock") && first.state() == QProcess::Running) QThread::usleep(500);
    QVERIFY2(QFile::exists(out + "/.lock"), "the first run ended before its lock was seen");
    const Run second = runPoise(args);
    QCOMPARE(second.code, 2);
    const QRegularExpression message("^" + QRegularExpression::escape(out) +
                                     ": is being written by another run \\(pid " + QString::number(first.processId()) +
                                     " on \\S+, started \\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\dZ\\); wait for "
                                     "it to finish or choose another --out folder\n$");
    QVERIFY2(message.match(second.err).hasMatch(), qPrintable(second.err));
    // Ctrl-C: the first run stops cleanly and releases the folder
    ::kill(static_cast<pid_t>(first.processId()), SIGINT);
    QVERIFY(first.waitForFinished(-1));
    QCOMPARE(first.exitCode(), 1);
    QVERIFY(!QFile::exists(out + "/.lock"));
  }

  void datasetErrors() {
    QTemporaryDir dir;
    const QString out = dir.filePath("d");
    QCOMPARE(runPoise(kDatasetArgs + QStringList{"--out", out}).code, 0);
    Run r = runPoise({"dataset", "--scenes", "scenes/table.json", "--object", "scenes/objects/cube.json", "--per-scene",
                      "10", "--out", out});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, out +
                        ": holds a dataset made with other parameters (they differ in: scenes, per_scene, seed, "
                        "unit_size); use another --out folder or delete this one\n");
    r = runPoise(kDatasetArgs + QStringList{"--out", dir.filePath("x"), "--shard", "2/2"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise dataset: --shard: expected i/N with 0 <= i < N (e.g. 0/4), got \"2/2\"\n"));
    r = runPoise({"dataset", "--scenes", "scenes/tabel.json", "--object", "scenes/objects/cube.json", "--out",
                  dir.filePath("y")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("scenes/tabel.json: cannot read: No such file or directory. Check the path.\n"));
    r = runPoise({"plan", "scenes/table.json", "--object", "scenes/table.json", "--out", dir.filePath("p.json")});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.startsWith("scenes/table.json: is a poise-scene file, expected an object file"));
    QVERIFY(!QFile::exists(dir.filePath("p.json")));
    // a corrupted dataset: a truncated unit file, then a manifest that is not an object; each names the file
    QFile unit(out + "/units/table-0001.jsonl");
    QVERIFY(unit.open(QIODevice::ReadWrite));
    QVERIFY(unit.resize(100));
    unit.close();
    r = runPoise(kDatasetArgs + QStringList{"--out", out});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, out +
                        "/units/table-0001.jsonl: line 1 is not a placement record (not valid JSON: truncated?): the "
                        "file is corrupt. Delete it and run the same command again to remake it.\n");
    QFile manifest(out + "/manifest.json");
    QVERIFY(manifest.open(QIODevice::WriteOnly | QIODevice::Truncate));
    manifest.write("[]");
    manifest.close();
    if (!POISE_HAVE_ML) return;  // the manifest's reader below is train's
    r = runPoise({"train", "--data", out, "--epochs", "1", "--out", dir.filePath("m.pt")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, out +
                        "/manifest.json: is not a dataset manifest (a JSON object with \"format\": \"poise-dataset\" "
                        "and \"version\"); remake the dataset with `poise --no-gui dataset`\n");
  }
};

QTEST_GUILESS_MAIN(TestCliPlanner)
#include "test_cli_planner.moc"
