// The headless front-end as a user runs it: the real poise binary, real files, exit codes and messages.
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QtTest>

#include <csignal>
#include <map>

#include "cli_runner.h"
#include "test_support.h"

using poise::test::sourcePath;
using poise::test::writeText;
using namespace poise::test;

class TestCli : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void initTestCase() { QVERIFY2(QFile::exists(qEnvironmentVariable("POISE_BINARY")), "POISE_BINARY not set"); }

  void validateShippedFiles() {
    const Run r = runPoise({"scene", "validate", "scenes/table.json", "scenes/cantilever.json", "scenes/balance.json",
                            "scenes/shelf.json", "scenes/bracket_stand.json", "scenes/objects/cube.json"});
    QCOMPARE(r.code, 0);
    QCOMPARE(r.err, QString());
    QCOMPARE(lines(r.out),
             (QStringList{"scenes/table.json: valid (poise-scene, 4 bodies, 0 errors, 0 warnings)",
                          "scenes/cantilever.json: valid (poise-scene, 4 bodies, 0 errors, 0 warnings)",
                          "scenes/balance.json: valid (poise-scene, 6 bodies, 0 errors, 0 warnings)",
                          "scenes/shelf.json: valid (poise-scene, 4 bodies, 0 errors, 0 warnings)",
                          "scenes/bracket_stand.json: valid (poise-scene, 3 bodies, 0 errors, 0 warnings)",
                          "scenes/objects/cube.json: valid (poise-object, 1 body, 0 errors, 0 warnings)"}));
  }

  void validateMalformedListsEveryProblem() {
    QTemporaryDir dir;
    const std::string path = writeText(dir, "table.json", R"({"format": "poise-scene", "version": 1,
  "settings": {"penetration_tolerance": 0},
  "bodies": [
    {"name": "ground", "shape": {"type": "box", "size": [20, 20, 1]}, "pose": {"position": [0, 0, -0.5]}, "fixed": true},
    {"name": "leg", "shape": {"type": "box", "size": [0.6, 2.4, 2.0]}, "pose": {"position": [0, 0, 1]}, "mass": 1},
    {"name": "top", "shape": {"type": "box", "size": [6, 3, 0.3]}, "pose": {"position": [0, 0, 2.15], "quaternion": [0, 0, 0, 0]}, "mass": -1},
    {"name": "leg", "shape": {"type": "mesh", "file": "nope.stl"}, "pose": {"position": [1, 0]}, "density": 500, "colour": "red"}
  ]})");
    const Run r = runPoise({"scene", "validate", "table.json"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(lines(r.err),
             (QStringList{
                 "table.json: /settings/penetration_tolerance: must be > 0 m, got 0 (interpenetration deeper than this "
                 "is a collision)",
                 "table.json: /bodies/2/pose/quaternion: quaternion has norm 0 (near zero) and is no rotation; give a "
                 "unit quaternion [x, y, z, w], e.g. [0, 0, 0, 1]",
                 "table.json: /bodies/2/mass: must be > 0 kg, got -1",
                 "table.json: /bodies/3/name: duplicate body name \"leg\" (also at /bodies/1/name); body names must "
                 "be unique",
                 "table.json: /bodies/3/colour: unknown key \"colour\"; known keys here: name, shape, pose, mass, "
                 "density, material, fixed, color. Remove it or fix its spelling.",
                 "table.json: /bodies/3/shape/file: cannot read mesh file \"nope.stl\": No such file or directory. "
                 "Check the path (relative paths start at the scene file's folder).",
                 "table.json: /bodies/3/pose/position: must be an array of 3 numbers (x, y, z in m), got [1,0]"}));
    QCOMPARE(lines(r.out), QStringList{"table.json: invalid (poise-scene, 7 errors, 0 warnings)"});
  }

  void wrongFileName() {
    const Run r = runPoise({"scene", "validate", "scenes/tabel.json"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("scenes/tabel.json: cannot read: No such file or directory. Check the path.\n"));
    const Run info = runPoise({"scene", "info", "scenes/tabel.json"});
    QCOMPARE(info.code, 2);
    QCOMPARE(info.err, QString("scenes/tabel.json: cannot read: No such file or directory. Check the path.\n"));
    QCOMPARE(info.out, QString());
  }

  void infoReportsMassAndGeometry() {
    const Run r = runPoise({"scene", "info", "scenes/cantilever.json"});
    QCOMPARE(r.code, 0);
    const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(j["total_mass"].toDouble(), 4.0);  // pier 1 + beam 1 + counterweight 2; the ground is fixed
    const QJsonArray bodies = j["bodies"].toArray();
    QCOMPARE(bodies.size(), 4);
    QCOMPARE(bodies[0].toObject()["name"].toString(), QString("ground"));
    QVERIFY(bodies[0].toObject()["mass"].isNull());
    const QJsonObject beam = bodies[2].toObject();
    QCOMPARE(beam["name"].toString(), QString("beam"));
    QCOMPARE(beam["mass"].toDouble(), 1.0);
    QVERIFY(std::abs(beam["volume"].toDouble() - 7.2) < 1e-12);
    QCOMPARE(beam["center_of_mass"].toArray(), (QJsonArray{2.5, 0.0, 2.15}));
    QCOMPARE(beam["bounding_box"].toObject()["min"].toArray(), (QJsonArray{-1.5, -1.5, 2.0}));
    QVERIFY(std::abs(beam["bounding_box"].toObject()["max"].toArray()[2].toDouble() - 2.3) < 1e-12);
    // the mesh body: mass from density 500 kg/m^3 × 0.57 m^3
    const Run m = runPoise({"scene", "info", "scenes/bracket_stand.json"});
    QCOMPARE(m.code, 0);
    const QJsonObject bracket = QJsonDocument::fromJson(m.out.toUtf8()).object()["bodies"].toArray()[2].toObject();
    QVERIFY(std::abs(bracket["mass"].toDouble() - 285.0) < 1e-3);
  }

  void varyIsSeededAndValid() {
    QTemporaryDir dir;
    const QString a = dir.filePath("a.json"), b = dir.filePath("b.json"), c = dir.filePath("c.json");
    QCOMPARE(runPoise({"scene", "vary", "scenes/balance.json", "--seed", "5", "--out", a}).code, 0);
    QCOMPARE(runPoise({"scene", "vary", "scenes/balance.json", "--seed", "5", "--out", b}).code, 0);
    QCOMPARE(runPoise({"scene", "vary", "scenes/balance.json", "--seed", "6", "--out", c}).code, 0);
    QVERIFY(!fileBytes(a).isEmpty());
    QCOMPARE(fileBytes(a), fileBytes(b));
    QVERIFY(fileBytes(a) != fileBytes(c));
    QCOMPARE(runPoise({"scene", "validate", a}).code, 0);
    // the mesh scene's paths still resolve from the new folder
    const QString m = dir.filePath("m.json");
    QCOMPARE(runPoise({"scene", "vary", "scenes/bracket_stand.json", "--seed", "1", "--out", m}).code, 0);
    const Run v = runPoise({"scene", "validate", m});
    QCOMPARE(v.code, 0);
    const Run missing = runPoise({"scene", "vary", "scenes/balance.json", "--out", a});
    QCOMPARE(missing.code, 2);
    QCOMPARE(missing.err, QString("poise scene vary: missing --seed S\n"));
  }

  void cloudWritesPlyAndPcd() {
    QTemporaryDir dir;
    const QString ply = dir.filePath("t.ply");
    const Run r = runPoise({"cloud", "scenes/table.json", "--points", "300", "--seed", "2", "--out", ply});
    QCOMPARE(r.code, 0);
    QVERIFY(r.err.startsWith("wrote 300 points to " + ply));
    const QByteArray bytes = fileBytes(ply);
    QVERIFY(bytes.startsWith("ply\nformat binary_little_endian 1.0\n"));
    QVERIFY(bytes.contains("element vertex 300\n"));
    const QString again = dir.filePath("again.ply");
    QCOMPARE(runPoise({"cloud", "scenes/table.json", "--points", "300", "--seed", "2", "--out", again}).code, 0);
    QCOMPARE(fileBytes(again), bytes);
    const QString pcd = dir.filePath("t.pcd");
    QCOMPARE(runPoise({"cloud", "scenes/objects/cube.json", "--ascii", "--out", pcd}).code, 0);
    QVERIFY(fileBytes(pcd).contains("POINTS 1024\nDATA ascii\n"));
  }

  void cloudUsageErrors() {
    QTemporaryDir dir;
    Run r = runPoise({"cloud", "scenes/table.json", "--points", "many", "--out", dir.filePath("x.ply")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, QString("poise cloud: --points: expected an integer, got \"many\"\n"));
    r = runPoise({"cloud", "scenes/table.json", "--out", dir.filePath("x.txt")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, dir.filePath("x.txt") + ": unknown point cloud extension \".txt\"; use .ply or .pcd\n");
    QVERIFY(QDir(dir.path()).entryList(QDir::Files).isEmpty());  // nothing half-written
    r = runPoise({"cloud", "scenes/table.json"});
    QCOMPARE(r.code, 2);
    QVERIFY(r.err.startsWith("poise cloud: missing --out FILE\n"));
  }

  // an output that exists and is not a regular file is refused and left alone (a rename would replace a
  // device, a pipe or a folder by a file); a symbolic link's target is written, the link stays; an output
  // that names an input of the command is refused and the input stays intact
  void outputsNeverReplaceDevicesOrInputs() {
    QTemporaryDir dir;
    const QString pipe = dir.filePath("pipe"), folder = dir.filePath("folder"), device = dir.filePath("full");
    QCOMPARE(::mkfifo(pipe.toLocal8Bit().constData(), 0644), 0);
    QVERIFY(QDir(dir.path()).mkdir("folder"));
    // a character device like /dev/full (1, 7), made here, never the machine's own; needs CAP_MKNOD
    const bool haveDevice = ::mknod(device.toLocal8Bit().constData(), S_IFCHR | 0644, makedev(1, 7)) == 0;
    const QStringList plan{"plan", "scenes/table.json", "--object", "scenes/objects/cube.json", "--seed", "1", "--out"};
    struct Case {
      QString path, kind;
    };
    std::vector<Case> cases{{pipe, "a pipe"}, {folder, "a folder"}};
    if (haveDevice) cases.push_back({device, "a device"});
    for (const auto& c : cases) {
      const Run r = runPoise(plan + QStringList{c.path});
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err, c.path + ": cannot write: it is " + c.kind +
                          "; outputs are written to regular files only. Give a file path.\n");
    }
    struct stat st {};
    QVERIFY(::lstat(pipe.toLocal8Bit().constData(), &st) == 0 && S_ISFIFO(st.st_mode));
    QVERIFY(::lstat(folder.toLocal8Bit().constData(), &st) == 0 && S_ISDIR(st.st_mode));
    if (haveDevice) QVERIFY(::lstat(device.toLocal8Bit().constData(), &st) == 0 && S_ISCHR(st.st_mode));
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files | QDir::System | QDir::Hidden).size(), haveDevice ? 2 : 1);

    // a link: the target gets the output, the link stays a link
    writeText(dir, "target.json", "{}");
    QVERIFY(QFile::link(dir.filePath("target.json"), dir.filePath("link.json")));
    QCOMPARE(runPoise(plan + QStringList{dir.filePath("link.json")}).code, 0);
    QVERIFY(QFileInfo(dir.filePath("link.json")).isSymLink());
    QVERIFY(QJsonDocument::fromJson(fileBytes(dir.filePath("target.json"))).object()["success"].toBool());

    // --out onto an input: the scene of `plan`, the model of `sample`, however the path is spelt
    const QString scene = dir.filePath("scene.json");
    QVERIFY(QFile::copy(sourcePath("scenes/table.json").c_str(), scene));
    const QByteArray before = fileBytes(scene);
    Run r = runPoise({"plan", scene, "--object", "scenes/objects/cube.json", "--out", dir.path() + "/./scene.json"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, "poise plan: --out " + dir.path() + "/./scene.json: is also the input " + scene +
                        " of this command; writing it would replace that input. Choose another output path.\n");
    QCOMPARE(fileBytes(scene), before);
    if (POISE_HAVE_ML) {  // the model of `sample`
      const QString model = dir.filePath("m.pt");
      QVERIFY(QFile::copy(sourcePath("models/all.pt").c_str(), model));
      r = runPoise({"sample", "scenes/table.json", "--object", "scenes/objects/cube.json", "--model", model, "--count",
                    "1", "--out", model});
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err, "poise sample: --out " + model + ": is also --model " + model +
                          " of this command; writing it would replace that input. Choose another output path.\n");
      QCOMPARE(QFileInfo(model).size(), QFileInfo(sourcePath("models/all.pt").c_str()).size());
      // two outputs of one command on one file: one would overwrite the other
      r = runPoise({"sample", "scenes/table.json", "--object", "scenes/objects/cube.json", "--model", model, "--count",
                    "1", "--trace", dir.filePath("t.json"), "--out", dir.path() + "/./t.json"});
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err, "poise sample: --trace " + dir.filePath("t.json") +
                          ": is also the --out file; one would overwrite the other. Choose another path.\n");
      QVERIFY(!QFile::exists(dir.filePath("t.json")));
    }
  }

  // hostile but readable input: a value nested 100,000 deep (quoting it in the message overflowed the
  // stack), a null, a folder given as the file; each an exit-2 message naming the file and field
  // a write interrupted by Ctrl-C (here a 100 MB cloud) leaves no temporary and the old file as it was;
  // a temporary of a process killed outright (SIGKILL: no handler runs) is removed by the next write there
  void interruptedWritesLeaveNoTemporaries() {
    QTemporaryDir dir;
    const QString out = dir.filePath("c.ply");
    writeText(dir, "c.ply", "old\n");
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start(qEnvironmentVariable("POISE_BINARY"),
            {"--no-gui", "cloud", "scenes/table.json", "--points", "2000000", "--out", out});
    QVERIFY(p.waitForStarted());
    const auto temporaries = [&] { return QDir(dir.path()).entryList({"c.ply.tmp-*"}, QDir::Files); };
    bool seen = false;
    while (!seen && p.state() == QProcess::Running) {
      seen = !temporaries().isEmpty();
      if (!seen) QThread::usleep(500);
    }
    QVERIFY2(seen, "the cloud was written before its temporary was seen");
    ::kill(static_cast<pid_t>(p.processId()), SIGINT);
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitStatus(), QProcess::CrashExit);
    QCOMPARE(p.exitCode(), SIGINT);
    QCOMPARE(temporaries(), QStringList());
    QCOMPARE(fileBytes(out), QByteArray("old\n"));
    // stale: a finished process's temporary goes, a running one's (this test's) stays
    QProcess finished;
    finished.start("sleep", {"0.1"});
    QVERIFY(finished.waitForStarted());
    const qint64 gone = finished.processId();
    QVERIFY(finished.waitForFinished(-1));
    const QString stale = "c.ply.tmp-" + QString::number(gone) + "-0",
                  live = "c.ply.tmp-" + QString::number(::getpid()) + "-0";
    writeText(dir, stale.toStdString(), "partial");
    writeText(dir, live.toStdString(), "partial");
    const Run r = runPoise({"cloud", "scenes/table.json", "--points", "10", "--out", out});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QCOMPARE(temporaries(), QStringList{live});
  }

  // past a file-size limit (as on a full disk) the write fails with a message, the old file kept
  void aWriteThatDoesNotFitKeepsTheOldFile() {
    QTemporaryDir dir;
    const QString out = dir.filePath("c.ply");
    writeText(dir, "c.ply", "old\n");
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.setChildProcessModifier([] {
      const rlimit limit{64 * 1024, 64 * 1024};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    });
    p.start(qEnvironmentVariable("POISE_BINARY"),
            {"--no-gui", "cloud", "scenes/table.json", "--points", "100000", "--out", out});
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 2);
    QCOMPARE(QString::fromUtf8(p.readAllStandardError()), out + ": cannot write: File too large\n");
    QCOMPARE(fileBytes(out), QByteArray("old\n"));
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"c.ply"});
  }

  // --out into a folder the user cannot write: the error names the folder, the old file stays. As root
  // the child gives up the capabilities that bypass file permissions (CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH)
  // from its bounding set, so the folder's mode applies to it as to anyone
  // the front end runs the core's commands itself and hands the rest to poise-full beside it: a copy of it
  // alone in a folder still answers --version and scene validate, and names poise-full for the others
  void theFrontEndRunsTheCoreCommandsAlone() {
    QTemporaryDir dir;
    const QString alone = dir.filePath("poise");
    QVERIFY(QFile::copy(qEnvironmentVariable("POISE_BINARY"), alone));
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.start(alone, {"--version"});
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitCode(), 0);
    QCOMPARE(QString::fromUtf8(p.readAllStandardOutput()), runPoise({"--version"}).out);
    p.start(alone, {"--no-gui", "scene", "validate", "scenes/table.json"});
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitCode(), 0);
    QCOMPARE(QString::fromUtf8(p.readAllStandardOutput()).trimmed(),
             QString("scenes/table.json: valid (poise-scene, 4 bodies, 0 errors, 0 warnings)"));
    p.start(alone, {"--no-gui", "sample", "--help"});
    QVERIFY(p.waitForFinished(-1));
    QCOMPARE(p.exitCode(), 2);
    QCOMPARE(QString::fromUtf8(p.readAllStandardError()).trimmed(),
             "poise: cannot start " + dir.filePath("poise-full") +
                 " (the workbench and the train, sample, evaluate, reproduce, model and chart commands live there): "
                 "No such file or directory");
    // beside poise-full, the same command is poise-full's
    const Run help = runPoise({"sample", "--help"});
    if (POISE_HAVE_ML) {
      QCOMPARE(help.code, 0);
      QVERIFY2(help.out.startsWith("usage: poise --no-gui sample"), qPrintable(help.out));
    } else {
      QCOMPARE(help.code, 2);
      QCOMPARE(help.err, QString("poise sample: this build has no diffusion model (it was configured with "
                                 "-DPOISE_BUILD_ML=OFF); train, sample, evaluate, reproduce and model need a build "
                                 "configured with -DPOISE_BUILD_ML=ON\n"));
      QVERIFY(!runPoise({"--help"}).out.contains("\n  sample "));  // not listed where it cannot run
    }
  }

  // chart: a line chart of CSV columns, e.g. a training log; the PNG's header carries the size asked for
  void chartDrawsCsvColumns() {
    QTemporaryDir dir;
    writeText(dir, "log.csv", "epoch,loss,lr\n1,0.5,0.001\n2,0.3,\n3,0.25,0.0005\n");
    Run r = runPoise({"chart", "log.csv", "--x", "epoch", "--y", "loss,lr", "--width", "640", "--height", "400",
                      "--out", "loss.png"},
                     dir.path());
    QCOMPARE(r.code, 0);
    QCOMPARE(r.err.trimmed(), QString("chart: 2 line(s), 5 points; wrote loss.png"));
    const QByteArray png = fileBytes(dir.filePath("loss.png"));
    QVERIFY(png.startsWith("\x89PNG\r\n"));
    const auto be32 = [&](int at) {
      return (quint32(quint8(png[at])) << 24) | (quint32(quint8(png[at + 1])) << 16) |
             (quint32(quint8(png[at + 2])) << 8) | quint32(quint8(png[at + 3]));
    };
    QCOMPARE(be32(16), quint32(640));
    QCOMPARE(be32(20), quint32(400));
    QVERIFY(png.size() > 5000);  // lines and axes drawn, not an empty canvas
    // a column that is not there names the file's columns; a cell that is no number names line and column
    r = runPoise({"chart", "log.csv", "--y", "los", "--out", "x.png"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(),
             QString("poise chart: --y: log.csv has no column \"los\" (its columns: epoch, loss, lr)"));
    writeText(dir, "bad.csv", "epoch,loss\n1,0.5\n2,nan\n");
    r = runPoise({"chart", "bad.csv", "--out", "x.png"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(),
             QString("bad.csv: line 3, column \"loss\": \"nan\" is not a finite number (leave the cell "
                     "empty for a missing value)"));
    writeText(dir, "short.csv", "epoch,loss\n1\n");
    r = runPoise({"chart", "short.csv", "--out", "x.png"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("short.csv: line 2: 1 values, the header names 2 columns"));
    r = runPoise({"chart", "missing.csv", "--out", "x.png"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("missing.csv: cannot open the file (does it exist?)"));
    r = runPoise({"chart", "log.csv", "--out", "x.jpg"}, dir.path());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err.trimmed(), QString("poise chart: --out x.jpg: expected a .png file name"));
    QVERIFY(!QFile::exists(dir.filePath("x.png")));
  }

  void aReadOnlyFolderKeepsTheOldFile() {
    QTemporaryDir dir;
    QVERIFY(QDir(dir.path()).mkdir("ro"));
    const QString out = dir.filePath("ro/out.json");
    writeText(dir, "ro/out.json", "old\n");
    QVERIFY(QFile::setPermissions(dir.filePath("ro"), QFile::ReadOwner | QFile::ExeOwner));
    QProcess p;
    p.setWorkingDirectory(POISE_SOURCE_DIR);
    p.setChildProcessModifier(dropFilePermissionCapabilities);
    p.start(qEnvironmentVariable("POISE_BINARY"), {"--no-gui", "plan", "scenes/table.json", "--object",
                                                   "scenes/objects/cube.json", "--seed", "1", "--out", out});
    QVERIFY(p.waitForFinished(-1));
    QVERIFY(QFile::setPermissions(dir.filePath("ro"), QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner));
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(QString::fromUtf8(p.readAllStandardError()),
             out + ": cannot write: cannot create a file in " + dir.filePath("ro") +
                 " (Permission denied). Check that the folder exists and is writable.\n");
    QCOMPARE(p.exitCode(), 2);
    QCOMPARE(fileBytes(out), QByteArray("old\n"));
    QCOMPARE(QDir(dir.filePath("ro")).entryList(QDir::Files), QStringList{"out.json"});
  }

  // each input limit is an exit-2 message naming what and how to raise it; --raise-limits lifts it
  void inputLimitsAreErrorsAndCanBeRaised() {
    QTemporaryDir dir;
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
    QJsonArray bodies{scene["bodies"].toArray()[0]};  // the ground, then 1,000 free cubes in a grid on it
    for (int i = 0; i < 1000; ++i) {
      bodies.append(
          QJsonObject{{"name", "b" + QString::number(i)},
                      {"shape", QJsonObject{{"type", "box"}, {"size", QJsonArray{0.1, 0.1, 0.1}}}},
                      {"pose", QJsonObject{{"position", QJsonArray{-9 + 0.5 * (i % 36), -9 + 0.5 * (i / 36), 0.05}},
                                           {"quaternion", QJsonArray{0, 0, 0, 1}}}},
                      {"mass", 1}});
    }
    scene["bodies"] = bodies;
    const QString many =
        QString::fromStdString(writeText(dir, "many.json", QJsonDocument(scene).toJson().toStdString()));
    Run r = runPoise({"stability", many});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, many +
                        ": /bodies: 1001 bodies is above the limit of 1000 bodies; pass --raise-limits to allow up "
                        "to 100000\n");
    r = runPoise({"stability", many, "--raise-limits"});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(r.out.contains("\"stable\": true"));
    // a mesh of 1,000,002 vertices: 333,334 separate triangles (the importer drops unused vertices)
    std::string obj;
    obj.reserve(30000000);
    for (int i = 0; i < 1000002; ++i) obj += "v " + std::to_string(i % 1000) + " " + std::to_string(i / 1000) + " 0\n";
    for (int t = 0; t < 333334; ++t) {
      obj +=
          "f " + std::to_string(3 * t + 1) + " " + std::to_string(3 * t + 2) + " " + std::to_string(3 * t + 3) + "\n";
    }
    writeText(dir, "big.obj", obj);
    const std::string meshScene =
        R"({"format": "poise-scene", "version": 1, "bodies": [{"name": "big", "shape": {"type": "mesh", "file": "big.obj"}, )"
        R"("pose": {"position": [0, 0, 0], "quaternion": [0, 0, 0, 1]}, "mass": 1}]})";
    const QString mesh = QString::fromStdString(writeText(dir, "mesh.json", meshScene));
    r = runPoise({"scene", "validate", "--quiet", mesh});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, mesh + ": /bodies/0/shape/file: mesh file \"" + dir.filePath("big.obj") +
                        "\": 1000002 vertices is above the limit of 1000000 vertices; pass --raise-limits to allow up "
                        "to 100000000 (or simplify the mesh: contacts use its convex hull)\n");
    // option sizes: candidates, field points, cloud points, planner cloud points
    const QString cube = "scenes/objects/cube.json", out = dir.filePath("x.json");
    std::vector<std::pair<QStringList, QString>> options{
        {{"robustness", "scenes/table.json", "--points", "1000001", "--out", dir.filePath("f.ply")},
         "poise robustness: --points: 1000001 points is above the limit of 1000000 points; pass --raise-limits to "
         "allow up to 100000000\n"},
        {{"cloud", "scenes/table.json", "--points", "10000001", "--out", dir.filePath("c.ply")},
         "poise cloud: --points: 10000001 points is above the limit of 10000000 points; pass --raise-limits to allow "
         "up to 1000000000\n"},
        {{"plan", "scenes/table.json", "--object", cube, "--scene-points", "100001", "--out", out},
         "poise plan: --scene-points: 100001 points is above the limit of 100000 points; pass --raise-limits to allow "
         "up to 10000000\n"}};
    if (POISE_HAVE_ML) {
      options.push_back({{"sample", "scenes/table.json", "--object", cube, "--model", "models/all.pt", "--count",
                          "1001", "--out", out},
                         "poise sample: --count: 1001 candidates is above the limit of 1000 candidates; pass "
                         "--raise-limits to allow up to 100000\n"});
    }
    for (const auto& [args, message] : options) {
      r = runPoise(args);
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err, message);
    }
    QCOMPARE(QDir(dir.path()).entryList({"*.ply", "x.json"}, QDir::Files), QStringList());
  }

  void hostileFilesGiveMessagesNotCrashes() {
    QTemporaryDir dir;
    // 100,000 deep: refused by the nesting limit, even when the limits are raised
    int depth = 100000;
    std::string scene = fileBytes(sourcePath("scenes/table.json").c_str()).toStdString();
    const std::string mass = "\"mass\": 1";
    QVERIFY(scene.find(mass) != std::string::npos);
    const std::string plain = scene;
    scene.replace(scene.find(mass), mass.size(), "\"mass\": " + std::string(depth, '[') + std::string(depth, ']'));
    const QString deep = QString::fromStdString(writeText(dir, "deep.json", scene));
    Run r = runPoise({"scene", "validate", "--quiet", deep});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, deep +
                        ": invalid file: nested more than 64 levels deep (the limit; the format needs 5); pass "
                        "--raise-limits to allow up to 256\n");
    r = runPoise({"stability", deep, "--raise-limits"});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, deep + ": invalid file: nested more than 256 levels deep (the limit; the format needs 5)\n");
    // 200 deep, under the raised limit: the message quotes the value in bounded form
    depth = 200;
    scene = plain;
    scene.replace(scene.find(mass), mass.size(), "\"mass\": " + std::string(depth, '[') + std::string(depth, ']'));
    const QString deep200 = QString::fromStdString(writeText(dir, "deep200.json", scene));
    const QString message =
        deep200 + ": /bodies/1/mass: must be a number in kg, got an array [[[[[[[[[[[[[[[[[...]]]]]]]]]]]]]]]]]";
    r = runPoise({"--raise-limits", "stability", deep200});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(message), qPrintable(r.err.left(300)));
    std::string object = fileBytes(sourcePath("scenes/objects/cube.json").c_str()).toStdString();
    const std::string name = "\"name\": \"cube\"";
    QVERIFY(object.find(name) != std::string::npos);
    object.replace(
        object.find(name), name.size(), "\"name\": " + [&] {
          std::string v;
          for (int i = 0; i < depth; ++i) v += "{\"a\":";
          return v + "1" + std::string(depth, '}');
        }());
    const QString deepObject = QString::fromStdString(writeText(dir, "deep-object.json", object));
    r = runPoise(
        {"validate", "scenes/table.json", "--object", deepObject, "--pose", "0,0,2.93,0,0,0,1", "--raise-limits"});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(deepObject + ": /object/name: must be a string, got an object {\"a\":{\"a\":"),
             qPrintable(r.err.left(300)));
    // null is "got null", not "got null null"
    std::string nullMass = fileBytes(sourcePath("scenes/table.json").c_str()).toStdString();
    nullMass.replace(nullMass.find(mass), mass.size(), "\"mass\": null");
    const QString nulled = QString::fromStdString(writeText(dir, "null.json", nullMass));
    r = runPoise({"scene", "validate", nulled});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(nulled + ": /bodies/1/mass: must be a number in kg, got null\n"), qPrintable(r.err));
    // a folder as the scene, and an output in a folder that does not exist
    QVERIFY(QDir(dir.path()).mkdir("folder"));
    r = runPoise({"stability", dir.filePath("folder")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, dir.filePath("folder") + ": cannot read: it is a folder, not a file. Give the file inside it.\n");
    r = runPoise(
        {"plan", "scenes/table.json", "--object", "scenes/objects/cube.json", "--out", dir.filePath("no/x.json")});
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, dir.filePath("no/x.json") + ": cannot write: cannot create a file in " + dir.filePath("no") +
                        " (No such file or directory). Check that the folder exists and is writable.\n");
  }

  // huge finite components are normalised by scaling first: [0, 0, 1e200, 1e200] is the unit quaternion
  // [0, 0, √½, √½] (its squared norm overflowed, and it had become [0, 0, 0, 0], treated as no rotation)
  void hugeComponentsNormaliseWithoutOverflow() {
    QTemporaryDir dir;
    std::string scene = fileBytes(sourcePath("scenes/table.json").c_str()).toStdString();
    const std::string top = "\"name\": \"top\"";
    const auto at = scene.find("\"quaternion\"", scene.find(top));
    QVERIFY(scene.find(top) != std::string::npos && at != std::string::npos);
    scene.replace(at, scene.find(']', at) + 1 - at, "\"quaternion\": [0, 0, 1e200, 1e200]");  // a quarter turn about z
    const QString file = QString::fromStdString(writeText(dir, "big.json", scene));
    Run r = runPoise({"scene", "validate", file});
    QCOMPARE(r.code, 0);
    QVERIFY2(r.err.contains(file + ": /bodies/3/pose/quaternion: warning: quaternion has norm 1.414213562373095e+200; "
                                   "normalised to [0.0, 0.0, 0.7071067811865475, 0.7071067811865475]"),
             qPrintable(r.err));
    // validate --pose: 1e200,0,0,3e200 turns the cube by 2 atan(1/3) = 36.9° about x, as 1,0,0,3 does
    auto verdict = [](const QString& q) {
      const Run v = runPoise({"validate", "scenes/table.json", "--object", "scenes/objects/cube.json", "--pose",
                              "0.3,0,2.93," + q, "--robustness-points", "0"});
      QJsonObject o = QJsonDocument::fromJson(v.out.toUtf8()).object();
      o.remove("time_ms");
      return o;
    };
    const QJsonObject huge = verdict("1e200,0,0,3e200");
    QCOMPARE(huge, verdict("1,0,0,3"));
    QCOMPARE(huge["pose"].toObject()["quaternion"].toArray()[0].toDouble(), 1 / std::sqrt(10.0));
    QCOMPARE(huge["valid"].toBool(), false);
    QCOMPARE(huge["reasons"].toArray()[0].toString(), QString("penetrates top by 0.2519 m (tolerance 0.005 m)"));
    QCOMPARE(verdict("0,0,0,1")["valid"].toBool(), true);
    // robustness --direction 1e308,1e308,0 is the direction (1, 1, 0)/√2
    r = runPoise({"robustness", "scenes/table.json", "--point", "3.0,1.418,2.104", "--direction", "1e308,1e308,0"});
    QCOMPARE(r.code, 0);
    const QJsonObject j = QJsonDocument::fromJson(r.out.toUtf8()).object();
    QCOMPARE(j["direction"].toArray()[0].toDouble(), std::sqrt(0.5));
    QCOMPARE(j["direction"].toArray()[1].toDouble(), std::sqrt(0.5));
    QVERIFY(j["robustness"].toDouble() > 0 && std::isfinite(j["robustness"].toDouble()));
  }

  // a NaN or infinite vertex in a mesh is an error naming the file and the vertex (a NaN was dropped
  // silently: the bracket's mass went from 285 to 425 kg; an infinite one read "degenerate")
  // a closed mesh that is not convex warns by how much its hull (the contact shape) is larger and how to
  // give parts; a file of several meshes is the body's parts, and parts that overlap are an error
  void nonConvexMeshesWarnAndMeshesArePartsThatMayNotOverlap() {
    QTemporaryDir dir;
    QVERIFY(QDir(dir.path()).mkdir("meshes"));
    QVERIFY(QFile::copy(sourcePath("scenes/bracket_stand.json").c_str(), dir.filePath("bracket_stand.json")));
    // the bracket as one L-shaped mesh: its hull adds the 0.7 x 0.9 / 2 m² triangle over 1 m, 0.315 m³ to 0.57 m³
    std::string single;
    for (const char* v : {"0 -0.5 0", "1 -0.5 0", "1 -0.5 0.3", "0.3 -0.5 0.3", "0.3 -0.5 1.2", "0 -0.5 1.2", "0 0.5 0",
                          "1 0.5 0", "1 0.5 0.3", "0.3 0.5 0.3", "0.3 0.5 1.2", "0 0.5 1.2"})
      single += std::string("v ") + v + "\n";
    for (const char* f :
         {"4 5 6", "12 11 10", "4 6 1",  "7 12 10", "4 1 2",  "8 7 10",  "4 2 3",  "9 8 10",  "1 8 2", "1 7 8",
          "2 9 3", "2 8 9",    "3 10 4", "3 9 10",  "4 11 5", "4 10 11", "5 12 6", "5 11 12", "6 7 1", "6 12 7"})
      single += std::string("f ") + f + "\n";
    writeText(dir, "meshes/bracket.obj", single);
    Run r = runPoise({"scene", "validate", "bracket_stand.json"}, dir.path());
    QCOMPARE(r.code, 0);
    QVERIFY2(
        r.err.contains("bracket_stand.json: /bodies/2/shape/file: warning: mesh \"meshes/bracket.obj\" is not "
                       "convex: contacts use its convex hull, 55.3 % larger than the mesh; to keep its shape, give "
                       "the body a \"compound\" shape of convex parts or a mesh file with one mesh per convex part"),
        qPrintable(r.err));
    // the shipped file: two meshes, two parts, no warning
    r = runPoise({"scene", "info", sourcePath("scenes/bracket_stand.json").c_str()});
    QCOMPARE(r.code, 0);
    QCOMPARE(QJsonDocument::fromJson(r.out.toUtf8()).object()["bodies"].toArray()[2].toObject()["parts"].toInt(), 2);
    // two meshes 0.1 m into each other
    writeText(dir, "meshes/bracket.obj",
              "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n"
              "o b\nv 0 0 0.9\nv 1 0 0.9\nv 0 1 0.9\nv 0 0 1.9\nf 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n");
    r = runPoise({"scene", "validate", "bracket_stand.json"}, dir.path());
    QCOMPARE(r.code, 2);
    // (named by the scene, as the geometry's errors are: compound overlaps the same)
    QVERIFY2(r.err.contains("bracket_stand: /bodies/2/shape/file: mesh file \"meshes/bracket.obj\" holds 2 meshes, "
                            "the body's convex parts: bracket: parts 0 and 1 overlap by "),
             qPrintable(r.err));
  }

  void nonFiniteMeshVerticesAreErrors() {
    for (const QString value : {"nan", "inf"}) {
      QTemporaryDir dir;
      QVERIFY(QDir(dir.path()).mkdir("meshes"));
      QVERIFY(QFile::copy(sourcePath("scenes/bracket_stand.json").c_str(), dir.filePath("bracket_stand.json")));
      std::string obj = fileBytes(sourcePath("scenes/meshes/bracket.obj").c_str()).toStdString();
      const std::string vertex = "\nv 1 -0.5 0\n";
      QVERIFY(obj.find(vertex) != std::string::npos);
      obj.replace(obj.find(vertex), vertex.size(), "\nv " + value.toStdString() + " -0.5 0\n");
      writeText(dir, "meshes/bracket.obj", obj);
      const Run r = runPoise({"scene", "validate", "bracket_stand.json"}, dir.path());
      QCOMPARE(r.code, 2);
      QVERIFY2(
          r.err.contains("bracket_stand.json: /bodies/2/shape/file: mesh file \"meshes/bracket.obj\" has a vertex (" +
                         value + ", -0.5, 0) that is not three finite numbers; fix the file (coordinates in m)"),
          qPrintable(r.err));
    }
  }

  // mesh files the mesh fuzzer (fuzz/fuzz_mesh.cpp) found aborting or hanging the importer: exit 2 naming the file
  void fuzzedMeshesAreInputErrors() {
    QTemporaryDir dir;
    // the fuzzer's input: its first byte picks the format (5: OFF), the rest is the file
    const QByteArray off = fileBytes(sourcePath("tests/data/fuzz/mesh-off-abort.bin").c_str()).mid(1);
    QVERIFY(off.startsWith("OFF\n"));
    writeText(dir, "abort.off", off.toStdString());
    writeText(dir, "cut.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
    // a face count of 8e96 (assimp allocated for it: 15 GB)
    const QByteArray oom = fileBytes(sourcePath("tests/data/fuzz/mesh-off-oom.bin").c_str()).mid(1);
    writeText(dir, "oom.off", oom.toStdString());
    writeText(dir, "huge.ply",
              "ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\nproperty float x\n"
              "property float y\nproperty float z\nend_header\n");
    // "propertyend_header": assimp read it forever (first byte 2: PLY)
    writeText(dir, "hang.ply", fileBytes(sourcePath("tests/data/fuzz/mesh-ply-hang.bin").c_str()).mid(1).toStdString());
    // a vertex line with five numbers and a face line starting "]": assimp's triangulation aborted on what it
    // read; Poise triangulates, and the four vertices read are flat
    writeText(dir, "faces.ply",
              fileBytes(sourcePath("tests/data/fuzz/mesh-ply-triangulate-abort.bin").c_str()).mid(1).toStdString());
    // "plY": assimp's magic word is case-blind; its header reader never returned
    writeText(dir, "case.ply",
              fileBytes(sourcePath("tests/data/fuzz/mesh-ply-uppercase-hang.bin").c_str()).mid(1).toStdString());
    // one line as long as the file: assimp's OBJ reader ran atoi past its line buffer (no NUL after it)
    writeText(dir, "line.obj",
              fileBytes(sourcePath("tests/data/fuzz/mesh-obj-one-line.bin").c_str()).mid(1).toStdString());
    // a line beyond 1 MiB would overrun assimp's cache in a file larger than it
    writeText(dir, "long.obj", "v 0 0 0\nf " + std::string(1 << 20, '1') + "\n");
    for (const QString file :
         {"abort.off", "cut.ply", "oom.off", "huge.ply", "hang.ply", "faces.ply", "case.ply", "line.obj", "long.obj"}) {
      const std::string scene =
          "{\"format\": \"poise-scene\", \"version\": 1, \"bodies\": [{\"name\": \"m\", "
          "\"shape\": {\"type\": \"mesh\", \"file\": \"" +
          file.toStdString() + "\"}, \"pose\": {\"position\": [0, 0, 0], \"quaternion\": [0, 0, 0, 1]}, \"mass\": 1}]}";
      writeText(dir, "mesh.json", scene);
      const Run r = runPoise({"scene", "validate", "--quiet", "mesh.json"}, dir.path());
      QCOMPARE(r.code, 2);
      const std::map<QString, QString> messages{
          {"abort.off", "cannot import mesh file \"abort.off\": "},
          {"cut.ply", "mesh file \"cut.ply\" is not a readable PLY file: no end_header line in its first 4096 bytes\n"},
          {"oom.off",
           "mesh file \"oom.off\" is not a readable OFF file: its header announces 8.089e+96 faces, more than "
           "its " +
               QString::number(oom.size()) + " bytes can hold\n"},
          {"hang.ply",
           "mesh file \"hang.ply\" is not a readable PLY file: header line 3 (\"eleint8ment int8ex 4\") is not a "
           "PLY header line\n"},
          {"faces.ply", "mesh file \"faces.ply\" is degenerate: its 4 vertices span no volume (flat or collinear)\n"},
          {"case.ply",
           "mesh file \"case.ply\" is not a readable PLY file: header line 1 (\"plY\") is not a PLY header line\n"},
          {"line.obj", "cannot import mesh file \"line.obj\": OBJ: vertex index out of range. Supported: OBJ, "},
          {"long.obj", "mesh file \"long.obj\" is not a readable OBJ file: line 2 is longer than 1 MiB\n"},
          {"huge.ply",
           "mesh file \"huge.ply\" is not a readable PLY file: its header announces 3e+09 \"vertex\" elements, "
           "more than its 124 bytes can hold\n"}};
      const QString expected = "mesh.json: /bodies/0/shape/file: " + messages.at(file);
      QVERIFY2(r.err.startsWith(expected), qPrintable(r.err));
    }
  }

  // physical inputs beyond Poise's limits (docs/scene-format.md) are errors naming the field: a 1e308 kg
  // body, 1e308 m/s² gravity and a 1e308 m box had passed validation
  void physicalInputsAreBounded() {
    QTemporaryDir dir;
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QJsonObject leg = bodies[1].toObject(), top = bodies[3].toObject();
    leg["mass"] = 1e308;
    QJsonObject shape = top["shape"].toObject();
    shape["size"] = QJsonArray{6, 1e308, 0.3};
    top["shape"] = shape;
    bodies[1] = leg;
    bodies[3] = top;
    scene["bodies"] = bodies;
    QJsonObject settings = scene["settings"].toObject();
    settings["gravity"] = QJsonArray{0, 0, -1e308};
    scene["settings"] = settings;
    const QString file =
        QString::fromStdString(writeText(dir, "huge.json", QJsonDocument(scene).toJson().toStdString()));
    const Run r = runPoise({"stability", file});
    QCOMPARE(r.code, 2);
    const QString limit = " in magnitude, got %1 (Poise's limit for this field; check the units)\n";
    QVERIFY2(r.err.contains(file + ": /settings/gravity/2: must be at most 1000 m/s^2" + limit.arg("-1e+308")),
             qPrintable(r.err));
    QVERIFY2(r.err.contains(file + ": /bodies/1/mass: must be at most 1000000000 kg" + limit.arg("1e+308")),
             qPrintable(r.err));
    QVERIFY2(r.err.contains(file + ": /bodies/3/shape/size/1: must be at most 10000 m" + limit.arg("1e+308")),
             qPrintable(r.err));
    QVERIFY2(!r.err.contains("missing \"mass\""), qPrintable(r.err));  // one error per field, no follow-ups
  }

  // one rule for an interpenetrating scene: every command that loads it refuses it with the same message
  // (plan, sample, dataset and scene validate had accepted it; stability, robustness and validate had not)
  void interpenetratingScenesAreRefusedEverywhere() {
    QTemporaryDir dir;
    QJsonObject scene = QJsonDocument::fromJson(fileBytes(sourcePath("scenes/table.json").c_str())).object();
    QJsonArray bodies = scene["bodies"].toArray();
    QJsonObject top = bodies[3].toObject(), pose = top["pose"].toObject();
    pose["position"] = QJsonArray{0, 0, 2.0};  // 15 cm down into both legs
    top["pose"] = pose;
    bodies[3] = top;
    scene["bodies"] = bodies;
    const QString file =
        QString::fromStdString(writeText(dir, "sunk.json", QJsonDocument(scene).toJson().toStdString()));
    const QString message = file +
                            ": bodies \"leg_left\" and \"top\" interpenetrate by 0.15 m (penetration_tolerance "
                            "0.005 m); move them apart\n" +
                            file +
                            ": bodies \"leg_right\" and \"top\" interpenetrate by 0.15 m (penetration_tolerance "
                            "0.005 m); move them apart\n";
    const QString cube = "scenes/objects/cube.json";
    std::vector<QStringList> commands{
        {"scene", "validate", "--quiet", file},
        {"stability", file},
        {"plan", file, "--object", cube, "--out", dir.filePath("p.json")},
        {"dataset", "--scenes", file, "--object", cube, "--per-scene", "2", "--out", dir.filePath("d")}};
    if (POISE_HAVE_ML)
      commands.push_back(
          {"sample", file, "--object", cube, "--model", "models/all.pt", "--out", dir.filePath("s.json")});
    for (const auto& c : commands) {
      const Run r = runPoise(c);
      QCOMPARE(r.code, 2);
      QCOMPARE(r.err, message);
    }
    QCOMPARE(QDir(dir.path()).entryList(QDir::AllEntries | QDir::NoDotAndDotDot), QStringList{"sunk.json"});
  }

  void helpVersionAndUnknownCommands() {
    for (const QStringList& cmd : {QStringList{"scene", "validate"}, QStringList{"scene", "info"},
                                   QStringList{"scene", "vary"}, QStringList{"cloud"}}) {
      const Run r = runPoise(cmd + QStringList{"--help"});
      QCOMPARE(r.code, 0);
      QVERIFY2(r.out.startsWith("usage: poise --no-gui " + cmd.join(' ')), qPrintable(r.out));
      QVERIFY(r.out.contains("--help"));
    }
    const Run v = runPoise({"--version"});
    QCOMPARE(v.code, 0);
    QVERIFY(v.out.startsWith("poise 0.1.0 ("));
    const Run u = runPoise({"scene", "explode", "x.json"});
    QCOMPARE(u.code, 2);
    QVERIFY(u.err.startsWith("poise: unknown command \"scene explode\"\n"));
    const Run none = runPoise({});
    QCOMPARE(none.code, 2);
    QVERIFY(none.err.contains("commands:"));
    const Run help = runPoise({"--help"});
    QCOMPARE(help.code, 0);
    QVERIFY(help.out.contains("scene validate"));
  }
};

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
