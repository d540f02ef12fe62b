// The installed-tool side of the CLI, on the real binary: short names of the shipped files, the data
// folder's lookup rule (variable, installed layout, source tree), and the manual page and bash completion
// generated from the option tables.
#include <cmath>

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>
#include <QtTest>

#include "cli/cli_runner.h"

using namespace poise::test;

namespace {

Run runIn(const QString& program, const QStringList& args, const QString& workDir,
          const QProcessEnvironment& env = QProcessEnvironment::systemEnvironment()) {
  QProcess p;
  p.setWorkingDirectory(workDir);
  p.setProcessEnvironment(env);
  p.start(program, args);
  if (!p.waitForFinished(-1)) return {};
  return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, QString::fromUtf8(p.readAllStandardOutput()),
          QString::fromUtf8(p.readAllStandardError())};
}

QProcessEnvironment withoutDataVariable() {
  QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
  env.remove("POISE_DATA_DIR");
  return env;
}

const QString kSource = QStringLiteral(POISE_SOURCE_DIR);

}  // namespace

class TestCliInstall : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() { QVERIFY2(QFile::exists(qEnvironmentVariable("POISE_BINARY")), "POISE_BINARY not set"); }

  // from a folder with nothing in it, short names are the shipped scene, object and model of the source tree
  void shortNamesResolveToTheShippedFiles() {
    QTemporaryDir dir;
    const QString poise = qEnvironmentVariable("POISE_BINARY");
    Run r = runIn(poise, {"--no-gui", "scene", "info", "cantilever"}, dir.path(), withoutDataVariable());
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("\"counterweight\""), qPrintable(r.out));
    r = runIn(poise, {"--no-gui", "scene", "validate", "table", "cube"}, dir.path(), withoutDataVariable());
    QCOMPARE(r.code, 0);
    QCOMPARE(r.out, QString("table: valid (poise-scene, 4 bodies, 0 errors, 0 warnings)\n"
                            "cube: valid (poise-object, 1 body, 0 errors, 0 warnings)\n"));
    // the object defaults to the shipped cube: on the Table's top at its centre it is valid
    const QString top = QString::number(2.3 + std::cbrt(2.0) / 2, 'g', 17);
    r = runIn(poise, {"--no-gui", "validate", "table", "--pose", "0,0," + top + ",0,0,0,1"}, dir.path(),
              withoutDataVariable());
    QVERIFY2(r.code == 0, qPrintable(r.err + r.out));
    QVERIFY2(r.out.contains("\"valid\": true"), qPrintable(r.out));
    // a name with a dot or a slash is a file name: the file's own error
    r = runIn(poise, {"--no-gui", "scene", "info", "table.json"}, dir.path(), withoutDataVariable());
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.startsWith("table.json: "), qPrintable(r.err));
    QVERIFY2(!r.err.contains("shipped"), qPrintable(r.err));
  }

  void unknownShortNamesListTheShippedOnes() {
    QTemporaryDir dir;
    const QString poise = qEnvironmentVariable("POISE_BINARY");
    Run r = runIn(poise, {"--no-gui", "plan", "tabel", "--out", "p.json"}, dir.path(), withoutDataVariable());
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err,
             "tabel: no such file, and no shipped scene of that name in " + kSource +
                 "/scenes (shipped: balance, bracket_stand, cantilever, cradle, shelf, table; POISE_DATA_DIR chooses "
                 "another data folder)\n");
    QVERIFY(!QFile::exists(dir.filePath("p.json")));
    r = runIn(poise, {"--no-gui", "scene", "info", "cub"}, dir.path(), withoutDataVariable());
    QCOMPARE(r.code, 2);
    QCOMPARE(
        r.err,
        "cub: no such file, and no shipped scene or object of that name in " + kSource + "/scenes or " + kSource +
            "/scenes/objects (shipped: balance, bracket, bracket_stand, cantilever, cradle, cube, plate, shelf, table; "
            "POISE_DATA_DIR chooses another data folder)\n");
  }

  // POISE_DATA_DIR replaces the data folder: its names resolve, the source tree's do not
  void dataVariableChoosesTheFolder() {
    QTemporaryDir data, work;
    QVERIFY(QDir().mkpath(data.filePath("scenes/objects")));
    QVERIFY(QFile::copy(kSource + "/scenes/balance.json", data.filePath("scenes/mine.json")));
    QProcessEnvironment env = withoutDataVariable();
    env.insert("POISE_DATA_DIR", data.path());
    const QString poise = qEnvironmentVariable("POISE_BINARY");
    Run r = runIn(poise, {"--no-gui", "scene", "info", "mine"}, work.path(), env);
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("\"upper_slab\""), qPrintable(r.out));
    r = runIn(poise, {"--no-gui", "stability", "table"}, work.path(), env);
    QCOMPARE(r.code, 2);
    QCOMPARE(r.err, "table: no such file, and no shipped scene of that name in " + data.path() +
                        "/scenes (shipped: mine; POISE_DATA_DIR chooses another data folder)\n");
  }

  // an executable in <prefix>/bin finds <prefix>/share/poise before the source tree it was built from
  void installedLayoutIsFoundBesideTheExecutable() {
    QTemporaryDir prefix, work;
    QVERIFY(QDir().mkpath(prefix.filePath("bin")));
    QVERIFY(QDir().mkpath(prefix.filePath("share/poise/scenes/objects")));
    const QString poise = prefix.filePath("bin/poise");
    QVERIFY(QFile::copy(qEnvironmentVariable("POISE_BINARY"), poise));
    QVERIFY(QFile::setPermissions(poise, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner));
    QVERIFY(QFile::copy(kSource + "/scenes/shelf.json", prefix.filePath("share/poise/scenes/installed.json")));
    Run r = runIn(poise, {"--no-gui", "scene", "info", "installed"}, work.path(), withoutDataVariable());
    QCOMPARE(r.code, 0);
    QVERIFY2(r.out.contains("\"side_left\""), qPrintable(r.out));
    r = runIn(poise, {"--no-gui", "scene", "info", "table"}, work.path(), withoutDataVariable());
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains("of that name in " + QDir(prefix.path()).canonicalPath() + "/share/poise/scenes or"),
             qPrintable(r.err));
  }

  // the page documents every command of the overview and every option of every command's --help, and
  // groff reads it without a warning
  void manualDocumentsEveryCommandAndOption() {
    QTemporaryDir dir;
    const QString page = dir.filePath("poise.1");
    const Run r = runPoise({"manual", "--out", page});
    QCOMPARE(r.code, 0);
    const QString text = QString::fromUtf8(fileBytes(page));
    QVERIFY(text.startsWith(".TH POISE 1 "));
    const Run overview = runPoise({"--help"});
    int commands = 0;
    for (const QString& line : lines(overview.out)) {
      static const QRegularExpression command("^  ([a-z-]+(?: [a-z]+)?)\\s{2,}");
      const auto m = command.match(line);
      if (!m.hasMatch()) continue;
      ++commands;
      const QString words = m.captured(1);
      QVERIFY2(text.contains(".SS \"" + QString(words).replace("-", "\\-") + "\""), qPrintable(words));
      const Run help = runPoise(words.split(' ') + QStringList{"--help"});
      QCOMPARE(help.code, 0);
      for (const QString& h : lines(help.out)) {
        static const QRegularExpression option("^  --([a-z0-9-]+)");
        const auto o = option.match(h);
        if (!o.hasMatch() || o.captured(1) == "help") continue;
        QVERIFY2(text.contains(".B \\-\\-" + o.captured(1).replace("-", "\\-")),
                 qPrintable(words + " --" + o.captured(1)));
      }
    }
    QCOMPARE(commands, POISE_HAVE_ML ? 23 : 17);  // without the model: no train, sample, evaluate, reproduce, model ×2
    QVERIFY(text.contains(".SS \"dataset merge\""));
    QProcess groff;
    groff.start("groff", {"-man", "-k", "-Tutf8", "-ww", "-z", page});
    QVERIFY(groff.waitForFinished(-1));
    QCOMPARE(groff.exitCode(), 0);
    QCOMPARE(QString::fromUtf8(groff.readAllStandardError()), QString());
  }

  // the completion script, loaded in a real bash, completes commands, options, fixed values and names
  void completionCompletesCommandsOptionsAndValues() {
    QTemporaryDir dir;
    const QString script = dir.filePath("poise.bash");
    QCOMPARE(runPoise({"completion", "bash", "--out", script}).code, 0);
    QCOMPARE(runPoise({"completion", "zsh"}).err,
             QString("poise completion: \"zsh\": the only shell is bash (`poise --no-gui completion bash`)\n"));
    QString cases =
        "source '" + script +
        "'\n"
        "t() { COMP_WORDS=(\"$@\"); COMP_CWORD=$((${#COMP_WORDS[@]} - 1)); _poise; echo \"${COMPREPLY[*]}\"; }\n"
        "t poise --no-gui sa\n"
        "t poise --no-gui scene v\n";
    if (POISE_HAVE_ML) {
      cases +=
          "t poise --no-gui sample table --guid\n"
          "t poise --no-gui sample table --device ''\n"
          "t poise --no-gui evaluate table --preset ''\n"
          "t poise --no-gui sample table --set load_\n"
          "t poise --no-gui sample table --model ''\n";
    }
    cases +=
        "t poise --no-gui plan table --object c\n"
        "t poise --no-gui plan ca\n"
        "t poise --no-gui dataset m\n"
        "t poise --no-gui dataset --sc\n"
        "t poise --no-gui dataset --object c\n"
        "t poise --ver\n";
    QProcess bash;
    bash.setWorkingDirectory(dir.path());  // no files there to complete but the script itself
    bash.start("bash", {"--norc", "--noprofile", "-c", cases});
    QVERIFY(bash.waitForFinished(-1));
    QCOMPARE(QString::fromUtf8(bash.readAllStandardError()), QString());
    QString expected = POISE_HAVE_ML ? "sample\n" : "\n";  // a build without the model has no sample
    expected += "validate vary\n";
    if (POISE_HAVE_ML) {
      expected +=
          "--guidance --guidance-every\n"
          "cpu cuda\n"
          "poise paper\n"
          "load_step= load_margin=\n"
          "all balance-out bracket-table-out cantilever-out plate-table-out shelf-out table-out poise.bash\n";  // names,
                                                                                                                // then
                                                                                                                // files
    }
    QCOMPARE(QString::fromUtf8(bash.readAllStandardOutput()),
             expected + QString("cube\n"
                                "cantilever\n"
                                "merge\n"
                                "--scenes --scene-points\n"
                                "cube\n"  // an option's value, not the merge subcommand
                                "--version\n"));
  }
};

QTEST_GUILESS_MAIN(TestCliInstall)
#include "test_cli_install.moc"
