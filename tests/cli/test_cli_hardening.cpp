// The third hardening round's findings, each reproduced through the real binary as a hostile user would:
// the exact message and exit code, and every input and pre-existing output byte-identical afterwards.
// (The model's findings — train's outputs, the model header, sample's trace — are in test_cli_ml.)
#include <sys/stat.h>
#include <unistd.h>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QtTest>

#include <cmath>

#include "cli_runner.h"
#include "test_support.h"

using namespace poise::test;

namespace {

QString tableWithName(const QString& name) {
  QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
  scene["name"] = name;
  return QString::fromUtf8(QJsonDocument(scene).toJson());
}

void write(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly)) qFatal("cannot write %s", qPrintable(path));
  f.write(bytes);
}

// every file under `dir` (relative path -> bytes)
QMap<QString, QByteArray> contents(const QString& dir) {
  QMap<QString, QByteArray> out;
  QDirIterator it(dir, QDir::Files | QDir::Hidden | QDir::System, QDirIterator::Subdirectories);
  while (it.hasNext()) {
    const QString p = it.next();
    out[QDir(dir).relativeFilePath(p)] = fileBytes(p);
  }
  return out;
}

const QStringList kSmallDataset = {"--per-scene",    "2",   "--unit-size",     "5",
                                   "--scene-points", "128", "--object-points", "128"};

}  // namespace

class TestCliHardening : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void initTestCase() { QVERIFY2(QFile::exists(qEnvironmentVariable("POISE_BINARY")), "POISE_BINARY not set"); }

  // 1. a scene's name never reaches outside a dataset folder: such a name is an error of the scene file,
  // and any other name is made a safe file name (the manifest and placements keep the name itself)
  void aSceneNameStaysInsideTheDataset() {
    QTemporaryDir dir;
    QVERIFY(QDir(dir.path()).mkpath("A"));
    for (const QString& name :
         {QString("../.."), QString("../../escaped"), QString(".."), QString("a\\b"), QString("tab\there")}) {
      write(dir.filePath("A/scene.json"), tableWithName(name).toUtf8());
      const QMap<QString, QByteArray> before = contents(dir.path());
      Run r = runPoise({"scene", "validate", "A/scene.json"}, dir.path());
      QCOMPARE(r.code, 2);
      const QString quoted =
          QString::fromUtf8(QJsonDocument(QJsonArray{name}).toJson(QJsonDocument::Compact)).mid(1).chopped(1);
      QCOMPARE(
          lines(r.err).value(0),
          "A/scene.json: /name: " + quoted +
              ": a scene's name may not be \".\" or \"..\" nor hold \"/\", \"\\\" or control characters (it labels "
              "the scene's files in a dataset); give a plain name such as \"kitchen-table\"");
      r = runPoise(QStringList{"dataset", "--scenes", "A/scene.json", "--out", "A/ds"} + kSmallDataset, dir.path());
      QCOMPARE(r.code, 2);
      QVERIFY2(r.err.startsWith("A/scene.json: /name: " + quoted), qPrintable(r.err));
      QCOMPARE(contents(dir.path()), before);  // nothing written, the input unchanged
    }
    // a name with a comma, a space and a non-ASCII letter: its files are named safely, its rows quoted
    write(dir.filePath("A/scene.json"), tableWithName(QString::fromUtf8("Küche, v2")).toUtf8());
    const Run r =
        runPoise(QStringList{"dataset", "--scenes", "A/scene.json", "--out", "A/ds"} + kSmallDataset, dir.path());
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(QDir(dir.filePath("A/ds/scenes")).entryList(QDir::Dirs | QDir::NoDotAndDotDot), QStringList{"K__che__v2"});
    QCOMPARE(QDir(dir.filePath("A/ds/units")).entryList({"*.jsonl"}), QStringList{"K__che__v2-0000.jsonl"});
    const QJsonObject manifest = QJsonDocument::fromJson(fileBytes(dir.filePath("A/ds/manifest.json"))).object();
    const QJsonObject scene = manifest["scenes"].toArray()[0].toObject();
    QCOMPARE(scene["name"].toString(), QString::fromUtf8("Küche, v2"));
    QCOMPARE(scene["cloud"].toString(), QString("scenes/K__che__v2/cloud.ply"));
    const QList<QByteArray> csv = fileBytes(dir.filePath("A/ds/placements.csv")).split('\n');
    QVERIFY2(csv.value(1).startsWith("\"Küche, v2\",0,"), csv.value(1).constData());
    QCOMPARE(QDir(dir.filePath("A")).entryList(QDir::AllEntries | QDir::NoDotAndDotDot),
             (QStringList{"ds", "scene.json"}));
  }

  // 3. export writes no file onto a mesh the scene reads: refused before any file is written
  void exportNeverReplacesAnInputMesh() {
    QTemporaryDir dir;
    QVERIFY(QDir(dir.path()).mkpath("meshes"));
    QVERIFY(QFile::copy(sourcePath("scenes/meshes/bracket.obj").c_str(), dir.filePath("meshes/bracket.obj")));
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QJsonObject bracket{{"name", "bracket"},
                        {"shape", QJsonObject{{"type", "mesh"}, {"file", "meshes/bracket.obj"}}},
                        {"pose", QJsonObject{{"position", QJsonArray{8, 8, 0}}}},
                        {"mass", 1}};
    bodies.append(bracket);
    scene["bodies"] = bodies;
    write(dir.filePath("s.json"), QJsonDocument(scene).toJson());
    // export writes the body's two convex parts into s_meshes/ ...
    Run r = runPoise({"export", "s.json", "--out", "s.xml"}, dir.path());
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(QDir(dir.filePath("s_meshes")).entryList(QDir::Files),
             (QStringList{"bracket_part1.stl", "bracket_part2.stl"}));
    // ... and a body of one mesh there, s_meshes/bracket.stl, is what export would write for it: refused
    QVERIFY(QFile::copy(dir.filePath("s_meshes/bracket_part1.stl"), dir.filePath("s_meshes/bracket.stl")));
    bodies[4] = QJsonObject{{"name", "bracket"},
                            {"shape", QJsonObject{{"type", "mesh"}, {"file", "s_meshes/bracket.stl"}}},
                            {"pose", QJsonObject{{"position", QJsonArray{8, 8, 0}}}},
                            {"mass", 1}};
    scene["bodies"] = bodies;
    write(dir.filePath("s.json"), QJsonDocument(scene).toJson());
    QVERIFY(QFile::remove(dir.filePath("s.xml")));
    const QMap<QString, QByteArray> before = contents(dir.path());
    r = runPoise({"export", "s.json", "--out", "s.xml"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("s_meshes/bracket.stl: cannot write: it is an input of this command; writing it would "
                            "replace that input. Choose another output path.\n"));
    QCOMPARE(contents(dir.path()), before);
  }

  // 4. exit 1 writes nothing: simulate's report of a placement that moves is on stdout only
  void aSimulationThatMovesWritesNoFile() {
    QTemporaryDir dir;
    write(dir.filePath("o.json"), "old\n");
    const Run r = runPoise({"simulate", "table", "--placement", "2.1,0,2.93,0,0,0,1", "--seconds", "0.5", "--out",
                            dir.filePath("o.json")});
    QCOMPARE(r.code, 1);
    QCOMPARE(QJsonDocument::fromJson(r.out.toUtf8()).object()["verdict"].toString(), QString("moved"));
    QCOMPARE(lines(r.err).value(0),
             "simulate: the report is on stdout, " + dir.filePath("o.json") + " was not written");
    QCOMPARE(fileBytes(dir.filePath("o.json")), QByteArray("old\n"));
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"o.json"});
  }

  // a sample output whose "best" is negative names the file (it was read out of the candidates' bounds)
  void aPlacementFileWithANegativeBestIsAnError() {
    QTemporaryDir dir;
    write(dir.filePath("p.json"), R"({"candidates": [{"pose": [0, 0, 2.93, 0, 0, 0, 1]}], "best": -1})");
    const Run r = runPoise({"simulate", "table", "--placement", "p.json", "--seconds", "0.1"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("p.json: --placement: \"best\": -1 is no candidate's index\n"));
  }

  // 5. a quaternion near the largest double is normalised exactly, on the command line and in a file
  void hugeQuaternionsAreNormalisedExactly() {
    const double x = 4.66e307, w = 1.7387e308, n = std::hypot(x / w, 1.0);
    Run r = runPoise({"validate", "table", "--pose", "0,0,2.93,4.66e307,0,0,1.7387e308", "--robustness-points", "0"});
    const QJsonObject huge = QJsonDocument::fromJson(r.out.toUtf8()).object();
    const QJsonArray q = huge["pose"].toObject()["quaternion"].toArray();
    QCOMPARE(q.size(), 4);
    QVERIFY2(std::abs(q[0].toDouble() - x / w / n) < 1e-12 && q[1].toDouble() == 0 && q[2].toDouble() == 0 &&
                 std::abs(q[3].toDouble() - 1 / n) < 1e-12,
             qPrintable(r.out));
    // the same verdict as the unit quaternion gives (a cube turned 30° about x does not rest on the top)
    const Run unit = runPoise({"validate", "table", "--pose",
                               QString("0,0,2.93,%1,0,0,%2").arg(x / w / n, 0, 'g', 17).arg(1 / n, 0, 'g', 17),
                               "--robustness-points", "0"});
    QCOMPARE(r.code, unit.code);
    QCOMPARE(huge["valid"].toBool(), QJsonDocument::fromJson(unit.out.toUtf8()).object()["valid"].toBool());
    QCOMPARE(huge["valid"].toBool(), false);
    // far below 1, not zero: named by its norm
    r = runPoise({"validate", "table", "--pose", "0,0,2.93,1e-7,0,0,0"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err,
             QString("poise validate: --pose: the quaternion (qx, qy, qz, qw) has norm 1e-07, too near zero to be "
                     "a rotation; give a unit quaternion (identity is 0,0,0,1)\n"));
    r = runPoise({"validate", "table", "--pose", "0,0,2.93,0,0,0,0"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise validate: --pose: the quaternion (qx, qy, qz, qw) is zero, no rotation; identity is "
                            "0,0,0,1\n"));
    // in a scene file: a warning with the exact unit quaternion
    QTemporaryDir dir;
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QJsonObject top = bodies[3].toObject();
    QJsonObject pose = top["pose"].toObject();
    pose["quaternion"] = QJsonArray{0, 0, 1.7e308, 1.7e308};
    top["pose"] = pose;
    bodies[3] = top;
    scene["bodies"] = bodies;
    write(dir.filePath("s.json"), QJsonDocument(scene).toJson());
    r = runPoise({"scene", "validate", "s.json"}, dir.path());
    QCOMPARE(r.code, 0);
    QCOMPARE(r.err, QString("s.json: /bodies/3/pose/quaternion: warning: quaternion has norm above 1.8e308; normalised "
                            "to [0.0, 0.0, 0.7071067811865475, 0.7071067811865475]\n"));
  }

  // 7. a body of a few milligrams is judged by its own weight: floating is never stable, nor tipping
  void tinyMassesAreJudgedByTheirOwnWeight() {
    QTemporaryDir dir;
    // the Table with its top of `mass` kg moved by (dx, 0, dz)
    const auto verdict = [&](double mass, double dx, double dz) {
      QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
      QJsonArray bodies = scene["bodies"].toArray();
      QJsonObject top = bodies[3].toObject();
      top["mass"] = mass;
      QJsonObject pose = top["pose"].toObject();
      QJsonArray position = pose["position"].toArray();
      position[0] = position[0].toDouble() + dx;
      position[2] = position[2].toDouble() + dz;
      pose["position"] = position;
      top["pose"] = pose;
      bodies[3] = top;
      scene["bodies"] = bodies;
      write(dir.filePath("moved.json"), QJsonDocument(scene).toJson());
      const Run r = runPoise({"stability", "moved.json"}, dir.path());
      if (r.code != 0) qFatal("stability failed: %s", qPrintable(r.err));  // exit 0: the test ran
      return QJsonDocument::fromJson(r.out.toUtf8()).object();
    };
    for (const double mass : {1e-8, 1e-6, 1e-3}) {
      const QJsonObject floating = verdict(mass, 0, 0.7);  // 0.7 m above the legs
      QCOMPARE(floating["stable"].toBool(), false);
      QCOMPARE(floating["unstable_body"].toString(), QString("top"));
    }
    // shifted 2.9 m, the top rests on the right leg's end only, its centre of mass 2 m past it
    for (const double mass : {1e-6, 1.0}) {
      const QJsonObject tipping = verdict(mass, 2.9, 0);
      QCOMPARE(tipping["stable"].toBool(), false);
      QCOMPARE(tipping["unstable_body"].toString(), QString("top"));
    }
    // and at rest, light or not, it stands, balanced to its own weight
    for (const double mass : {1e-6, 1.0}) {
      const QJsonObject resting = verdict(mass, 0, 0);
      QCOMPARE(resting["stable"].toBool(), true);
      QVERIFY2(resting["residual"].toDouble() <= 1e-6, qPrintable(QString::number(resting["residual"].toDouble())));
    }
  }

  // 8, 9. serve answers a pipe, a descriptor or a huge file as a scene with an error, and goes on
  void serveRefusesPipesAndHugeFiles() {
    QTemporaryDir dir;
    QVERIFY(::mkfifo(dir.filePath("fifo.json").toLocal8Bit().constData(), 0600) == 0);
    {
      QFile sparse(dir.filePath("huge.json"));
      QVERIFY(sparse.open(QIODevice::WriteOnly));
      QVERIFY(sparse.resize(2200000000LL));  // a sparse file: 2.2 GB that take no disk
    }
    const QString requests =
        "{\"id\":1,\"command\":\"robustness\",\"scene\":\"fifo.json\",\"point\":[0,0,2.93],\"direction\":[0,0,-1]}\n"
        "{\"id\":2,\"command\":\"robustness\",\"scene\":\"/proc/self/fd/"
        "0\",\"point\":[0,0,2.93],\"direction\":[0,0,-1]}\n"
        "{\"id\":3,\"command\":\"robustness\",\"scene\":\"huge.json\",\"point\":[0,0,2.93],\"direction\":[0,0,-1]}\n"
        "{\"id\":4,\"command\":\"ping\"}\n";
    QProcess p;
    p.setWorkingDirectory(dir.path());
    p.start(qEnvironmentVariable("POISE_BINARY"), {"--no-gui", "serve"});
    QVERIFY(p.waitForStarted());
    p.write(requests.toUtf8());
    p.closeWriteChannel();
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitCode(), 0);
    const QList<QByteArray> answers = p.readAllStandardOutput().trimmed().split('\n');
    QCOMPARE(answers.size(), 4);
    const auto error = [&](int i) { return QJsonDocument::fromJson(answers[i]).object()["error"].toString(); };
    QCOMPARE(error(0), QString("fifo.json: cannot read: it is a pipe, not a regular file (reading it could wait for "
                               "ever). Give the path of a file."));
    QCOMPARE(error(1), QString("/proc/self/fd/0: cannot read: it is a pipe, not a regular file (reading it could wait "
                               "for ever). Give the path of a file."));
    QCOMPARE(error(2), QString("huge.json: cannot read: it is 2.2 GB, above the limit of 64 MiB for a scene or object "
                               "file; pass --raise-limits to allow up to 6.2 GiB"));
    QCOMPARE(QJsonDocument::fromJson(answers[3]).object()["pong"].toBool(), true);
  }

  // 11. --out as a broken link or a loop of links is refused and left; a replaced file keeps its mode
  void linksAndModesOfOutputs() {
    QTemporaryDir dir;
    QVERIFY(QFile::link(dir.filePath("missing/c.ply"), dir.filePath("broken.ply")));
    QVERIFY(QFile::link(dir.filePath("loop-b.ply"), dir.filePath("loop-a.ply")));
    QVERIFY(QFile::link(dir.filePath("loop-a.ply"), dir.filePath("loop-b.ply")));
    Run r = runPoise({"cloud", "table", "--points", "16", "--out", dir.filePath("broken.ply")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err,
             dir.filePath("broken.ply") + ": cannot write: it is a symbolic link to " + dir.filePath("missing/c.ply") +
                 ", which does not exist; an output follows a link only to an existing file. Give the file's own "
                 "path.\n");
    QVERIFY(QFileInfo(dir.filePath("broken.ply")).isSymLink());
    r = runPoise({"cloud", "table", "--points", "16", "--out", dir.filePath("loop-a.ply")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, dir.filePath("loop-a.ply") + ": cannot write: it is a loop of symbolic links. Give a file path.\n");
    QVERIFY(QFileInfo(dir.filePath("loop-a.ply")).isSymLink());
    // a loop as a scene's short name is named as one, not as a missing shipped scene
    QVERIFY(QFile::link("loop", dir.filePath("loop")));
    r = runPoise({"scene", "info", "loop"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("loop: cannot read: it is a loop of symbolic links. Give the file's own path.\n"));
    // a link to an existing file: the target is written, the link stays, the target's mode is kept
    write(dir.filePath("private.ply"), "old\n");
    QVERIFY(::chmod(dir.filePath("private.ply").toLocal8Bit().constData(), 0600) == 0);
    QVERIFY(QFile::link(dir.filePath("private.ply"), dir.filePath("link.ply")));
    r = runPoise({"cloud", "table", "--points", "16", "--out", dir.filePath("link.ply")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(QFileInfo(dir.filePath("link.ply")).isSymLink());
    QVERIFY(fileBytes(dir.filePath("private.ply")).startsWith("ply"));
    struct stat st {};
    QVERIFY(::stat(dir.filePath("private.ply").toLocal8Bit().constData(), &st) == 0);
    QCOMPARE(st.st_mode & 07777, mode_t(0600));
  }

  // 12. an OBJ vertex holds decimal numbers only: hexadecimal floats and decimal commas are refused
  void objNumbersAreDecimalOnly() {
    QTemporaryDir dir;
    const QByteArray cube = fileBytes(sourcePath("scenes/meshes/bracket.obj").c_str());
    const auto objectOf = [&](const QString& mesh) {
      const QJsonObject object{
          {"format", "poise-object"},
          {"version", 1},
          {"object",
           QJsonObject{{"name", "o"}, {"shape", QJsonObject{{"type", "mesh"}, {"file", mesh}}}, {"mass", 1}}}};
      write(dir.filePath("o.json"), QJsonDocument(object).toJson());
      return dir.filePath("o.json");
    };
    const int at = cube.indexOf("\nv ") + 1;
    const int end = cube.indexOf('\n', at);
    const QList<QByteArray> coords = cube.mid(at + 2, end - at - 2).simplified().split(' ');
    for (const auto& [name, value] : {std::pair<QString, QByteArray>{"hex", "0x1p3"}, {"comma", "1,5"}}) {
      QByteArray bad = cube;
      bad.replace(at, end - at, "v " + value + " " + coords.value(1) + " " + coords.value(2));
      write(dir.filePath(name + ".obj"), bad);
      const int line = cube.left(at).count('\n') + 1;
      const Run r = runPoise({"scene", "validate", objectOf(name + ".obj")});
      QCOMPARE(r.code, 2);
      QVERIFY2(r.err.contains("mesh file \"" + dir.filePath(name + ".obj") + "\" is not a readable OBJ file: line " +
                              QString::number(line) + ": vertex coordinate \"" + value +
                              "\" is not a decimal number (such as -0.25 or 1.5e-3)"),
               qPrintable(r.err));
    }
  }

  // 13. an option given twice is a usage error, not "the last one wins"
  void aRepeatedOptionIsAnError() {
    const Run r = runPoise({"plan", "table", "--seed", "1", "--seed", "2", "--out", "/nonexistent/p.json"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise plan: option --seed given twice (\"1\", then \"2\"); give it once\n"));
  }

  // 14. a read-only dataset folder is named as such (the capabilities that bypass permissions are dropped)
  void aReadOnlyDatasetFolderIsNamedAsSuch() {
    QTemporaryDir dir;
    QVERIFY(QDir(dir.path()).mkdir("ro"));
    QVERIFY(QFile::setPermissions(dir.filePath("ro"), QFile::ReadOwner | QFile::ExeOwner));
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.setChildProcessModifier(dropFilePermissionCapabilities);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            QStringList{"--no-gui", "dataset", "--scenes", "table", "--out", dir.filePath("ro")} + kSmallDataset);
    QVERIFY(p.waitForFinished(-1));
    QVERIFY(QFile::setPermissions(dir.filePath("ro"), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner));
    QCOMPARE(p.exitCode(), 2);
    QCOMPARE(QString::fromUtf8(p.readAllStandardError()),
             dir.filePath("ro") +
                 ": cannot write in the dataset folder (Permission denied): it exists but is not "
                 "writable. Make it writable or choose another --out\n");
    QCOMPARE(QDir(dir.filePath("ro")).entryList(QDir::AllEntries | QDir::NoDotAndDotDot), QStringList());
  }

  // 14. a scene file of NUL bytes, small or 1.5 GB (sparse), is named for what it is
  void zeroFilesAreNamed() {
    QTemporaryDir dir;
    write(dir.filePath("zeros.json"), QByteArray(4096, '\0'));
    Run r = runPoise({"scene", "validate", "zeros.json"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(lines(r.err).value(0),
             QString("zeros.json: is not a JSON text: it holds a NUL byte at byte 1 (a binary or "
                     "damaged file?)"));
    {
      QFile sparse(dir.filePath("zeros15.json"));
      QVERIFY(sparse.open(QIODevice::WriteOnly));
      QVERIFY(sparse.resize(1500000000LL));
    }
    r = runPoise({"scene", "validate", "zeros15.json"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(lines(r.err).value(0), QString("zeros15.json: cannot read: it is 1.5 GB, above the limit of 64 MiB for a "
                                            "scene or object file; pass --raise-limits to allow up to 6.2 GiB"));
  }
};

QTEST_GUILESS_MAIN(TestCliHardening)
#include "test_cli_hardening.moc"
