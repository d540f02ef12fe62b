// Layering rules: core/ includes no Qt or VTK header, torch only inside core/ml/, and MuJoCo's headers only
// in core/sim/src/simulate.cpp (everything else sees Poise's types); within core/, each subsystem folder of
// core/src/ includes the public headers of its own subsystem and of lower ones only. And no function of the
// product (core, app, widgets, benchmarks, fuzz) is longer than 80 lines.
#include <QDirIterator>
#include <QMap>
#include <QRegularExpression>
#include <QtTest>
#include <functional>

// an #include of a Qt header (QString, QtCore/...) or a VTK header (vtkActor.h, QVTK...)
static const QRegularExpression& qtOrVtkInclude() {
  static const QRegularExpression re(
      "^\\s*#\\s*include\\s*[<\"]\\s*(Q[A-Za-z0-9_]*(\\.h)?|Qt[A-Za-z0-9_]*/[^>\"]*|vtk[A-Za-z0-9_]*\\.h|QVTK[^>\"]*)"
      "\\s*[>\"]");
  return re;
}

// the core's subsystems, lowest first (core/src/<subsystem>/; the decoupled engine is statics/decoupled/)
static const QStringList kSubsystems = {"base", "geometry", "scene", "cloud", "statics", "placement"};

// the subsystem of each public header of core/include/poise/: a new header must be placed here
// each public header's subsystem, read from the layout: core/include/poise/<subsystem>/<header>.h (and the
// generated poise/version.h, base)
static const QMap<QString, QString>& headerSubsystems() {
  static const QMap<QString, QString> map = [] {
    QMap<QString, QString> m{{"version.h", "base"}};
    const QString root = QStringLiteral(POISE_SOURCE_DIR "/core/include/poise");
    for (const QString& sub : QDir(root).entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
      for (const QString& h : QDir(root + "/" + sub).entryList({"*.h"}, QDir::Files)) m[sub + "/" + h] = sub;
    }
    return m;
  }();
  return map;
}

// may a file of subsystem `from` include a header of subsystem `to`?
static bool mayInclude(const QString& from, const QString& to) {
  return kSubsystems.contains(from) && kSubsystems.contains(to) && kSubsystems.indexOf(to) <= kSubsystems.indexOf(from);
}

// a function's lines in a source file: first (its signature's first line) to last (its closing brace), 1-based
struct FunctionSpan {
  int first = 0, last = 0;
  QString signature;
  int lines() const { return last - first + 1; }
};

// the functions of C++ source `text` that are not inside another function (member functions defined in a
// class body included; lambdas count as part of their function). Strings, characters and // comments are
// masked first; a '{' opens a function when the code before it ends like a signature: a parameter list,
// qualifiers, a trailing return type or a constructor's initialisers, and is no if/for/while/switch/catch
static std::vector<FunctionSpan> functionSpans(QString text) {
  // raw strings become "" followed by the newlines they held, so that line numbers stay
  static const QRegularExpression raw("R\"(\\w*)\\((?s:.*?)\\)\\1\"");
  for (auto m = raw.match(text); m.hasMatch(); m = raw.match(text, m.capturedStart() + 2)) {
    text.replace(m.capturedStart(), m.capturedLength(), "\"\"" + QString(m.captured(0).count('\n'), '\n'));
  }
  static const QRegularExpression strings("\"(\\\\.|[^\"\\\\])*\""), chars("'(\\\\.|[^'\\\\])'"), comment("//.*$");
  static const QRegularExpression signatureEnd(
      "\\)\\s*(const)?\\s*(override)?\\s*(noexcept)?\\s*(final)?\\s*(->\\s*[\\w:<>,\\s*&]+)?\\s*(:[^;]*)?$");
  static const QRegularExpression control(
      "(^|[^\\w])(if|for|while|switch|catch)\\s*\\(.*\\)\\s*$|^\\s*(\\}?\\s*else|do|try)\\b");
  static const QRegularExpression lambda(
      "\\[[^\\]]*\\]\\s*(\\([^)]*\\))?[^)]*$|\\[[^\\]]*\\]\\s*\\([^)]*\\)\\s*(mutable)?\\s*(->\\s*[\\w:<>]+)?\\s*$");
  const QStringList lines = text.split('\n');
  std::vector<FunctionSpan> spans;
  std::vector<bool> open;  // per open brace: does it open a function?
  int functionsOpen = 0;
  QString previous;  // the last non-empty line of code
  FunctionSpan current;
  for (int i = 0; i < lines.size(); ++i) {
    QString code = lines[i];
    code.replace(chars, QStringLiteral("''")).replace(strings, QStringLiteral("\"\"")).remove(comment);
    for (int c = 0; c < code.size(); ++c) {
      if (code[c] == '{') {
        const QString head = (previous + ' ' + code.left(c)).trimmed();
        const bool isFunction = functionsOpen == 0 && signatureEnd.match(head).hasMatch() &&
                                !control.match(head).hasMatch() && !control.match(code.left(c)).hasMatch() &&
                                !lambda.match(head).hasMatch();
        open.push_back(isFunction);
        if (isFunction) {
          ++functionsOpen;
          int first = i;  // back over the signature's earlier lines
          while (first > 0) {
            const QString above = lines[first - 1].trimmed();
            const QString aboveCode = QString(above).remove(comment).trimmed();
            if (above.isEmpty() || above.startsWith("//") || above.startsWith('#') || above.startsWith("template") ||
                aboveCode.endsWith(';') || aboveCode.endsWith('{') || aboveCode.endsWith('}')) {
              break;
            }
            --first;
          }
          current = {first + 1, 0, lines[first].trimmed()};
        }
      } else if (code[c] == '}' && !open.empty()) {
        if (open.back()) {
          --functionsOpen;
          current.last = i + 1;
          spans.push_back(current);
        }
        open.pop_back();
      }
    }
    if (!code.trimmed().isEmpty()) previous = code.trimmed();
  }
  return spans;
}

// "path:line: text" for every line under `root` (files matching `filters`, recursively) that `bad` says is
// one; `files` counts the files read
static QStringList offendingLines(const QString& root, const QStringList& filters, int& files,
                                  const std::function<bool(const QString& path, const QString& text)>& bad) {
  QStringList offenders;
  QDirIterator it(root, filters, QDir::Files, QDirIterator::Subdirectories);
  while (it.hasNext()) {
    const QString path = it.next();
    ++files;
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly)) {
      offenders << path + ": unreadable";
      continue;
    }
    int line = 0;
    for (const QByteArray& raw : f.readAll().split('\n')) {
      ++line;
      const QString text = QString::fromUtf8(raw);
      if (bad(path, text)) offenders << QString("%1:%2: %3").arg(path).arg(line).arg(text.trimmed());
    }
  }
  return offenders;
}

static constexpr int kMaxFunctionLines = 80;

class TestArchitecture : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void coreHasNoQtVtkOrTorch() {
    const QString core = QStringLiteral(POISE_SOURCE_DIR "/core");
    QVERIFY(QDir(core).exists());
    const QRegularExpression torch("^\\s*#\\s*include\\s*[<\"]\\s*(torch|ATen|c10|caffe2)/");
    const QRegularExpression mujoco("^\\s*#\\s*include\\s*[<\"]\\s*mujoco/");
    int files = 0;
    const QStringList offenders =
        offendingLines(core, {"*.h", "*.hpp", "*.cpp", "*.cc", "*.cxx", "*.inl"}, files,
                       [&](const QString& path, const QString& text) {
                         return qtOrVtkInclude().match(text).hasMatch() ||
                                (!path.contains("/core/ml/") && torch.match(text).hasMatch()) ||
                                (!path.endsWith("/core/sim/src/simulate.cpp") && mujoco.match(text).hasMatch());
                       });
    QVERIFY2(files > 10, "expected the core sources to be scanned");
    QVERIFY2(offenders.isEmpty(), qPrintable("forbidden includes in core/:\n" + offenders.join('\n')));
  }

  // the commands hold no Qt: app/cli (poise_cli, poise_commands) includes no Qt or VTK header
  void theCommandsHoldNoQt() {
    int files = 0;
    const QStringList offenders =
        offendingLines(QStringLiteral(POISE_SOURCE_DIR "/app/cli"), {"*.h", "*.cpp", "*.in"}, files,
                       [](const QString&, const QString& text) { return qtOrVtkInclude().match(text).hasMatch(); });
    QVERIFY2(files > 20, "expected the commands' sources to be scanned");
    QVERIFY2(offenders.isEmpty(), qPrintable("Qt in the commands (app/cli):\n" + offenders.join('\n')));
  }

  void coreSubsystemsIncludeOnlyLowerOnes() {
    const QString core = QStringLiteral(POISE_SOURCE_DIR "/core");
    const QRegularExpression poiseInclude("^\\s*#\\s*include\\s*\"poise/((?:[a-z]+/)?[A-Za-z0-9_]+\\.h)\"");
    QStringList offenders;
    // every public header lies in a subsystem's folder, and every folder is a subsystem
    for (const QString& h : QDir(core + "/include/poise").entryList({"*.h"}, QDir::Files)) {
      offenders << "core/include/poise/" + h + ": in no subsystem folder (" + kSubsystems.join(", ") + ")";
    }
    for (const QString& sub : QDir(core + "/include/poise").entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
      if (!kSubsystems.contains(sub)) offenders << "core/include/poise/" + sub + "/: not a subsystem";
    }
    QStringList headers = headerSubsystems().keys();
    headers.removeAll("version.h");
    QVERIFY2(headers.size() > 20, "expected the public headers to be found");
    int files = 0;
    auto scan = [&](const QString& path, const QString& subsystem) {
      ++files;
      QFile f(path);
      if (!f.open(QIODevice::ReadOnly)) {
        offenders << path + ": unreadable";
        return;
      }
      int line = 0;
      for (const QByteArray& raw : f.readAll().split('\n')) {
        ++line;
        const auto m = poiseInclude.match(QString::fromUtf8(raw));
        if (!m.hasMatch()) continue;
        const QString to = headerSubsystems().value(m.captured(1));
        if (!mayInclude(subsystem, to)) {
          offenders << QString("%1:%2: %3 (%4) includes %5 (%6)")
                           .arg(path)
                           .arg(line)
                           .arg(QFileInfo(path).fileName(), subsystem, m.captured(1), to.isEmpty() ? "unplaced" : to);
        }
      }
    };
    for (const QString& h : headers) scan(core + "/include/poise/" + h, headerSubsystems().value(h));
    QDirIterator it(core + "/src", {"*.h", "*.cpp"}, QDir::Files, QDirIterator::Subdirectories);
    while (it.hasNext()) {
      const QString path = it.next();
      const QString subsystem = QDir(core + "/src").relativeFilePath(path).section('/', 0, 0);
      if (!kSubsystems.contains(subsystem))
        offenders << path + ": not in a subsystem folder (" + kSubsystems.join(", ") + ")";
      else
        scan(path, subsystem);
    }
    QVERIFY2(files > 40, "expected the core's headers and sources to be scanned");
    QVERIFY2(offenders.isEmpty(), qPrintable("subsystem order broken in core/:\n" + offenders.join('\n')));
  }

  void noFunctionIsLongerThan80Lines() {
    QStringList offenders;
    int files = 0, functions = 0;
    for (const char* root : {"core", "app", "widgets", "benchmarks", "fuzz"}) {
      QDirIterator it(QStringLiteral(POISE_SOURCE_DIR "/") + root, {"*.h", "*.cpp"}, QDir::Files,
                      QDirIterator::Subdirectories);
      while (it.hasNext()) {
        const QString path = it.next();
        QFile f(path);
        QVERIFY(f.open(QIODevice::ReadOnly));
        ++files;
        for (const FunctionSpan& span : functionSpans(QString::fromUtf8(f.readAll()))) {
          ++functions;
          if (span.lines() > kMaxFunctionLines) {
            offenders << QString("%1:%2: %3 lines: %4").arg(path).arg(span.first).arg(span.lines()).arg(span.signature);
          }
        }
      }
    }
    QVERIFY2(files > 150 && functions > 1000,
             qPrintable(QString("expected the product's sources to be scanned (%1 files, "
                                "%2 functions)")
                            .arg(files)
                            .arg(functions)));
    QVERIFY2(
        offenders.isEmpty(),
        qPrintable(QString("functions longer than %1 lines (split them along their steps):\n").arg(kMaxFunctionLines) +
                   offenders.join('\n')));
  }

  void functionSpansFindWhatTheyShould() {
    QString body;
    for (int i = 0; i < 81; ++i) body += "  x += " + QString::number(i) + ";\n";
    const QString source =
        "namespace n {\n"
        "struct S {\n"
        "  int inClass(int a,\n"
        "              int b) const {\n"
        "    if (a) {\n"
        "      return [&](int c) { return c + b; }(a);\n"
        "    }\n"
        "    const char* s = \"}{\";\n"
        "    return b;  // }\n"
        "  }\n"
        "};\n"
        "}  // namespace n\n"
        "S::S() : x_(0) {\n" +
        body + "}\n";
    const std::vector<FunctionSpan> spans = functionSpans(source);
    QCOMPARE(spans.size(), std::size_t(2));
    QCOMPARE(spans[0].first, 3);  // the signature's first line
    QCOMPARE(spans[0].last, 10);
    QCOMPARE(spans[0].signature, QString("int inClass(int a,"));
    QCOMPARE(spans[1].first, 13);
    QCOMPARE(spans[1].lines(), 83);  // over the limit: it would be reported
    QVERIFY(spans[1].lines() > kMaxFunctionLines);
  }

  void patternsCatchWhatTheyShould() {
    QVERIFY(mayInclude("placement", "statics"));
    QVERIFY(mayInclude("scene", "scene"));
    QVERIFY(!mayInclude("geometry", "statics"));
    QVERIFY(!mayInclude("statics", "placement"));
    QVERIFY(!mayInclude("statics", ""));
    // the rule itself must be able to fail
    const QRegularExpression& qtOrVtk = qtOrVtkInclude();
    QVERIFY(qtOrVtk.match("#include <QString>").hasMatch());
    QVERIFY(qtOrVtk.match("#include <QtCore/QObject>").hasMatch());
    QVERIFY(qtOrVtk.match("  #  include \"vtkActor.h\"").hasMatch());
    QVERIFY(!qtOrVtk.match("#include <Eigen/Core>").hasMatch());
    QVERIFY(!qtOrVtk.match("#include \"poise/geometry/geometry.h\"").hasMatch());
  }
};

QTEST_GUILESS_MAIN(TestArchitecture)
#include "test_architecture.moc"
